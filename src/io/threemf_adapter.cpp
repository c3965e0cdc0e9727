// lib3mf adapter: the only file that includes lib3mf's headers (Debian's lib3mf 1.8.1, its
// plain C interface).
//
// Every handle lib3mf returns is owned by a `Handle` from the moment the call returns, so
// each error path releases what was made so far. Colours are base materials (core
// specification) rather than colour groups (materials extension), so that readers without
// the extension still see them. lib3mf would give every object, build item and the build a
// random UUID (production extension); they are derived from the content instead, so one
// input always gives the same bytes, like every other mechfab output.
//
// One object for the whole mechanism: the parts must print where they are, pre-assembled,
// and slicers place every 3MF object on the bed by itself. PrusaSlicer 2.5 drops each
// object to z = 0, and it reads a components object as its components' objects, each
// placed by itself; only the parts (volumes) of one object keep their relative placement.
// So all parts go into one mesh, each with its own base material on its triangles, and
// PrusaSlicer's part table (Metadata/Slic3r_PE_model.config, triangle ranges and names)
// makes them named parts of that one object in PrusaSlicer.
//
// Reading: lib3mf 1.8.1 never closes the zip entries it opens while reading a package
// (upstream lib3mf issue #180, fixed in 2.x), a few hundred bytes per read. In sanitizer
// builds that one call runs with LeakSanitizer disabled, so the tests still catch every
// handle this file would fail to release; a suppression file cannot do it, as the leaked
// blocks' stacks end in libzip, which mechfab also uses directly.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Model/COM/NMR_DLLInterfaces.h>
#include <fmt/format.h>

#if defined(__SANITIZE_ADDRESS__)
#define MECHFAB_LEAK_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MECHFAB_LEAK_SANITIZER 1
#endif
#endif
#ifdef MECHFAB_LEAK_SANITIZER
#include <sanitizer/lsan_interface.h>
#endif

#include "mechfab/mesh_io.hpp"

namespace mechfab {
namespace {

struct Release {
  void operator()(NMR::PLib3MFBase* p) const { NMR::lib3mf_release(p); }
};
using Handle = std::unique_ptr<NMR::PLib3MFBase, Release>;

std::string for_object(std::string_view object) {
  return object.empty() ? std::string() : fmt::format(" for object '{}'", object);
}

// The message names the call, the object it was for, and lib3mf's own explanation.
std::unexpected<Error> failure(std::string_view call, LIB3MFRESULT rc, NMR::PLib3MFBase* on, std::string_view object,
                               ErrorCode code = ErrorCode::Internal) {
  std::string why;
  DWORD error = 0;
  LPCSTR message = nullptr;
  if (on && NMR::lib3mf_getlasterror(on, &error, &message) == LIB3MF_OK && message && *message)
    why = fmt::format(": {} (lib3mf error {})", message, error);
  return make_error(code, fmt::format("{} failed{}{} (code {:#x})", call, for_object(object), why,
                                      static_cast<std::uint32_t>(rc)));
}

Result<void> check(LIB3MFRESULT rc, std::string_view call, NMR::PLib3MFBase* on, std::string_view object = {}) {
  if (rc != LIB3MF_OK) return failure(call, rc, on, object);
  return {};
}

// Calls `make(&raw)` for a function that returns a new handle through its last argument.
template <class Make>
Result<Handle> make_handle(std::string_view call, NMR::PLib3MFBase* on, std::string_view object, Make make) {
  NMR::PLib3MFBase* raw = nullptr;
  const LIB3MFRESULT rc = make(&raw);
  Handle handle(raw);  // owned before anything can return
  if (rc != LIB3MF_OK) return failure(call, rc, on, object);
  if (!handle) return make_error(ErrorCode::Internal, fmt::format("{} returned no object{}", call, for_object(object)));
  return handle;
}

// --- content-derived UUIDs ---------------------------------------------------------------

constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ull;
constexpr std::uint64_t kFnvPrime = 0x100000001b3ull;

void hash_bytes(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * kFnvPrime;
}

void hash_string(std::uint64_t& h, std::string_view s) {  // length first, so "ab"+"c" differs from "a"+"bc"
  const std::uint64_t n = s.size();
  hash_bytes(h, &n, sizeof n);
  hash_bytes(h, s.data(), s.size());
}

std::uint64_t content_hash(const std::vector<MeshObject>& objects, std::string_view assembly_name) {
  std::uint64_t h = kFnvOffset;
  hash_string(h, assembly_name);
  for (const MeshObject& o : objects) {
    hash_string(h, o.name);
    hash_bytes(h, o.color.data(), sizeof(double) * o.color.size());
    hash_bytes(h, o.mesh.vertices.data(), sizeof(Vec3) * o.mesh.vertices.size());
    hash_bytes(h, o.mesh.triangles.data(), sizeof(std::array<int, 3>) * o.mesh.triangles.size());
  }
  return h;
}

std::uint64_t mix(std::uint64_t z) {  // splitmix64's finaliser
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

enum class UuidRole : std::uint64_t { Build = 1, Object = 2, Item = 3 };

// RFC 4122 layout with the version-4 and variant bits set; the other 122 bits come from
// the content hash, the role and the index, so they differ between files and entries.
std::string uuid(std::uint64_t content, UuidRole role, std::size_t index) {
  std::uint64_t hi = mix(content ^ mix((static_cast<std::uint64_t>(role) << 56) ^ index));
  std::uint64_t lo = mix(hi ^ 0x9e3779b97f4a7c15ull);
  hi = (hi & ~0xF000ull) | 0x4000ull;
  lo = (lo & 0x3FFFFFFFFFFFFFFFull) | 0x8000000000000000ull;
  return fmt::format("{:08x}-{:04x}-{:04x}-{:04x}-{:012x}", hi >> 32, (hi >> 16) & 0xFFFF, hi & 0xFFFF, lo >> 48,
                     lo & 0xFFFFFFFFFFFFull);
}

// --- writing -----------------------------------------------------------------------------

// PrusaSlicer finds its part table by this name; lib3mf needs a relationship for every
// attachment, and no specification defines one for this file, so it is mechfab's own.
constexpr const char* kPrusaModelConfig = "/Metadata/Slic3r_PE_model.config";
constexpr const char* kPrusaModelConfigRelationship = "https://mechfab.invalid/3mf/slic3r-pe-model-config";

// lib3mf refuses a coordinate beyond this (NMR_MESH_MAXCOORDINATE, 10^9 mm).
constexpr float kMaxCoordinate = 1.0e9f;

BYTE channel(double c) {
  if (!(c > 0.0)) return 0;  // also NaN
  if (c >= 1.0) return 255;
  return static_cast<BYTE>(std::lround(c * 255.0));
}

// Every part's mesh, one after the other; part i owns triangles [first[i], first[i + 1]).
struct Geometry3mf {
  std::vector<NMR::MODELMESHVERTEX> vertices;
  std::vector<NMR::MODELMESHTRIANGLE> triangles;
  std::vector<std::size_t> first;
};

// Whether `s` is UTF-8 of characters XML 1.0 can hold (lib3mf 1.8.1 writes any bytes as
// they are, which would make the package unreadable).
bool xml_text(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned lead = byte(i);
    std::size_t n = 0;
    char32_t c = 0;
    if (lead < 0x80) {
      n = 1, c = lead;
    } else if ((lead & 0xE0) == 0xC0) {
      n = 2, c = lead & 0x1F;
    } else if ((lead & 0xF0) == 0xE0) {
      n = 3, c = lead & 0x0F;
    } else if ((lead & 0xF8) == 0xF0) {
      n = 4, c = lead & 0x07;
    } else {
      return false;
    }
    if (s.size() - i < n) return false;
    for (std::size_t k = 1; k < n; ++k) {
      if ((byte(i + k) & 0xC0) != 0x80) return false;
      c = (c << 6) | (byte(i + k) & 0x3F);
    }
    static constexpr char32_t kShortest[] = {0, 0, 0x80, 0x800, 0x10000};
    if (c < kShortest[n]) return false;  // overlong
    const bool allowed = c == 0x9 || c == 0xA || c == 0xD || (c >= 0x20 && c <= 0xD7FF) ||
                         (c >= 0xE000 && c <= 0xFFFD) || (c >= 0x10000 && c <= 0x10FFFF);
    if (!allowed) return false;
    i += n;
  }
  return true;
}

// `s` for an error message: bytes that are not printable ASCII as \xNN.
std::string printable(std::string_view s) {
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7F && c != '\\')
      out += ch;
    else
      out += fmt::format("\\x{:02x}", c);
  }
  return out;
}

Result<void> check_name(std::string_view name, std::string_view what) {
  if (xml_text(name)) return {};
  return make_error(ErrorCode::Internal,
                    fmt::format("cannot write {} '{}' to 3MF: its name is not UTF-8 text that XML can hold", what,
                                printable(name)));
}

// lib3mf 1.8.1 writes a mesh without triangles and an out-of-range index without complaint
// (a file no slicer accepts), and refuses a triangle using a vertex twice or a coordinate
// beyond 10^9 mm for the whole mesh; so each part is checked here, where it can be named.
Result<void> append(Geometry3mf& g, const MeshObject& o) {
  const Mesh& m = o.mesh;
  auto bad = [&](std::string why) {
    return make_error(ErrorCode::Internal, fmt::format("cannot write object '{}' to 3MF: {}", o.name, why));
  };
  if (m.triangles.empty()) return bad("its mesh has no triangles");
  constexpr std::size_t kMax = std::numeric_limits<DWORD>::max();
  const std::size_t base = g.vertices.size();
  if (m.vertices.size() > kMax - base || m.triangles.size() > kMax - g.triangles.size())
    return bad("the meshes are too large for lib3mf");
  g.first.push_back(g.triangles.size());
  g.vertices.reserve(base + m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Vec3& v = m.vertices[i];
    NMR::MODELMESHVERTEX out{};
    out.m_fPosition[0] = static_cast<float>(v.x);
    out.m_fPosition[1] = static_cast<float>(v.y);
    out.m_fPosition[2] = static_cast<float>(v.z);
    for (const float f : out.m_fPosition)
      if (!std::isfinite(f) || std::fabs(f) > kMaxCoordinate)
        return bad(fmt::format("vertex {} is not a finite float within 1e9 mm ({}, {}, {})", i, v.x, v.y, v.z));
    g.vertices.push_back(out);
  }
  g.triangles.reserve(g.triangles.size() + m.triangles.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const std::array<int, 3>& t = m.triangles[i];
    NMR::MODELMESHTRIANGLE out{};
    for (std::size_t k = 0; k < 3; ++k) {
      if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= m.vertices.size())
        return bad(fmt::format("triangle {} uses vertex {} of {}", i, t[k], m.vertices.size()));
      out.m_nIndices[k] = static_cast<DWORD>(base + static_cast<std::size_t>(t[k]));
    }
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
      return bad(fmt::format("triangle {} uses a vertex twice ({}, {}, {})", i, t[0], t[1], t[2]));
    g.triangles.push_back(out);
  }
  return {};
}

// The characters XML does not allow as they are in an attribute value.
std::string xml_escaped(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      case '\n': out += "&#10;"; break;
      case '\r': out += "&#13;"; break;
      case '\t': out += "&#9;"; break;
      default: out += c;
    }
  }
  return out;
}

// PrusaSlicer's part table: one volume per part, its triangle range (last inclusive) and name.
std::string prusa_model_config(DWORD object_id, std::string_view assembly_name, const std::vector<MeshObject>& objects,
                               const Geometry3mf& g) {
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n";
  xml += fmt::format(" <object id=\"{}\" instances_count=\"1\">\n", object_id);
  xml += fmt::format("  <metadata type=\"object\" key=\"name\" value=\"{}\"/>\n", xml_escaped(assembly_name));
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::size_t end = i + 1 < g.first.size() ? g.first[i + 1] : g.triangles.size();
    xml += fmt::format("  <volume firstid=\"{}\" lastid=\"{}\">\n", g.first[i], end - 1);
    xml += fmt::format("   <metadata type=\"volume\" key=\"name\" value=\"{}\"/>\n", xml_escaped(objects[i].name));
    xml += "  </volume>\n";
  }
  xml += " </object>\n</config>\n";
  return xml;
}

// The base material group: one material per part, named after it, in its colour.
Result<std::vector<DWORD>> add_materials(NMR::PLib3MFBase* materials, const std::vector<MeshObject>& objects) {
  std::vector<DWORD> indices;
  indices.reserve(objects.size());
  for (const MeshObject& o : objects) {
    DWORD material = 0;
    const Color& c = o.color;
    if (auto r = check(NMR::lib3mf_basematerial_addmaterialutf8(materials, o.name.c_str(), channel(c[0]),
                                                                channel(c[1]), channel(c[2]), &material),
                       "lib3mf_basematerial_addmaterialutf8", materials, o.name);
        !r)
      return std::unexpected(r.error());
    if (auto r = check(NMR::lib3mf_basematerial_setdisplaycolorrgba(materials, material, channel(c[0]), channel(c[1]),
                                                                    channel(c[2]), channel(c[3])),
                       "lib3mf_basematerial_setdisplaycolorrgba", materials, o.name);
        !r)
      return std::unexpected(r.error());
    indices.push_back(material);
  }
  return indices;
}

// A mesh object (the k-th of the package, for its UUID) with its name, geometry and
// default material.
Result<Handle> add_mesh_object(NMR::PLib3MFBase* model, const std::string& name, Geometry3mf& g, std::uint64_t content,
                               std::size_t k, DWORD materials_id, DWORD material) {
  auto mesh = make_handle("lib3mf_model_addmeshobject", model, name,
                          [&](NMR::PLib3MFBase** out) { return NMR::lib3mf_model_addmeshobject(model, out); });
  if (!mesh) return std::unexpected(mesh.error());
  NMR::PLib3MFBase* m = mesh->get();
  if (auto r = check(NMR::lib3mf_object_setuuidutf8(m, uuid(content, UuidRole::Object, k).c_str()),
                     "lib3mf_object_setuuidutf8", m, name);
      !r)
    return std::unexpected(r.error());
  if (auto r = check(NMR::lib3mf_object_setnameutf8(m, name.c_str()), "lib3mf_object_setnameutf8", m, name); !r)
    return std::unexpected(r.error());
  if (auto r = check(NMR::lib3mf_meshobject_setgeometry(m, g.vertices.data(), static_cast<DWORD>(g.vertices.size()),
                                                        g.triangles.data(), static_cast<DWORD>(g.triangles.size())),
                     "lib3mf_meshobject_setgeometry", m, name);
      !r)
    return std::unexpected(r.error());
  auto fallback = make_handle("lib3mf_object_createdefaultpropertyhandler", m, name, [&](NMR::PLib3MFBase** out) {
    return NMR::lib3mf_object_createdefaultpropertyhandler(m, out);
  });
  if (!fallback) return std::unexpected(fallback.error());
  if (auto r = check(NMR::lib3mf_defaultpropertyhandler_setbasematerial(fallback->get(), materials_id, material),
                     "lib3mf_defaultpropertyhandler_setbasematerial", fallback->get(), name);
      !r)
    return std::unexpected(r.error());
  return mesh;
}

// A build item for `object` (the k-th, for its UUID), with no transform: the identity, the
// meshes being placed already.
Result<void> add_build_item(NMR::PLib3MFBase* model, NMR::PLib3MFBase* object, const std::string& name,
                            std::uint64_t content, std::size_t k) {
  auto item = make_handle("lib3mf_model_addbuilditem", model, name, [&](NMR::PLib3MFBase** out) {
    return NMR::lib3mf_model_addbuilditem(model, object, nullptr, out);
  });
  if (!item) return std::unexpected(item.error());
  return check(NMR::lib3mf_builditem_setuuidutf8(item->get(), uuid(content, UuidRole::Item, k).c_str()),
               "lib3mf_builditem_setuuidutf8", item->get(), name);
}

// The one mesh object: every part's triangles with its part's material; the object's
// default material (which the specification asks for when triangles have one) is the
// first part's. Returns the object's resource id.
Result<DWORD> add_mechanism(NMR::PLib3MFBase* model, DWORD materials_id, const std::vector<DWORD>& materials,
                            Geometry3mf& g, const std::string& name, std::uint64_t content) {
  auto mesh = add_mesh_object(model, name, g, content, 0, materials_id, materials[0]);
  if (!mesh) return std::unexpected(mesh.error());
  NMR::PLib3MFBase* m = mesh->get();

  std::vector<NMR::ModelResourceID> groups(g.triangles.size(), materials_id);
  std::vector<DWORD> indices(g.triangles.size());
  for (std::size_t part = 0; part < g.first.size(); ++part) {
    const std::size_t end = part + 1 < g.first.size() ? g.first[part + 1] : g.triangles.size();
    std::fill(indices.begin() + static_cast<std::ptrdiff_t>(g.first[part]),
              indices.begin() + static_cast<std::ptrdiff_t>(end), materials[part]);
  }
  auto property = make_handle("lib3mf_meshobject_createpropertyhandler", m, name, [&](NMR::PLib3MFBase** out) {
    return NMR::lib3mf_meshobject_createpropertyhandler(m, out);
  });
  if (!property) return std::unexpected(property.error());
  if (auto r = check(NMR::lib3mf_propertyhandler_setbasematerialarray(property->get(), groups.data(), indices.data()),
                     "lib3mf_propertyhandler_setbasematerialarray", property->get(), name);
      !r)
    return std::unexpected(r.error());

  if (auto r = add_build_item(model, m, name, content, 0); !r) return std::unexpected(r.error());

  DWORD id = 0;
  if (auto r = check(NMR::lib3mf_resource_getresourceid(m, &id), "lib3mf_resource_getresourceid", m, name); !r)
    return std::unexpected(r.error());
  return id;
}

// An XML part of the package; lib3mf 1.8.1 has no content type for it unless told.
Result<void> add_attachment(NMR::PLib3MFBase* model, const char* path, const char* relationship, std::string text) {
  const char* extension = std::strrchr(path, '.') + 1;
  if (auto r = check(NMR::lib3mf_model_addcustomcontenttypeutf8(model, extension, "application/xml"),
                     "lib3mf_model_addcustomcontenttypeutf8", model);
      !r)
    return r;
  auto attachment = make_handle("lib3mf_model_addattachmentutf8", model, {}, [&](NMR::PLib3MFBase** out) {
    // lib3mf 1.8.1 takes both strings as non-const but does not write to them.
    return NMR::lib3mf_model_addattachmentutf8(model, const_cast<char*>(path), const_cast<char*>(relationship), out);
  });
  if (!attachment) return std::unexpected(attachment.error());
  return check(NMR::lib3mf_attachment_readfrombuffer(attachment->get(), reinterpret_cast<BYTE*>(text.data()),
                                                     text.size()),
               "lib3mf_attachment_readfrombuffer", attachment->get());
}

// --- reading -----------------------------------------------------------------------------

Result<std::string> object_name(NMR::PLib3MFBase* object) {
  ULONG needed = 0;
  if (auto r = check(NMR::lib3mf_object_getnameutf8(object, nullptr, 0, &needed), "lib3mf_object_getnameutf8", object);
      !r)
    return std::unexpected(r.error());
  std::string name(static_cast<std::size_t>(needed) + 1, '\0');  // room for the terminator
  ULONG written = 0;
  if (auto r = check(NMR::lib3mf_object_getnameutf8(object, name.data(), needed + 1, &written),
                     "lib3mf_object_getnameutf8", object);
      !r)
    return std::unexpected(r.error());
  name.resize(std::min<std::size_t>(written, needed));
  return name;
}

Color from_bytes(BYTE r, BYTE g, BYTE b, BYTE a) {
  return {r / 255.0, g / 255.0, b / 255.0, a / 255.0};
}

Result<Color> material_color(NMR::PLib3MFBase* model, DWORD group, DWORD index, std::string_view name) {
  auto materials = make_handle("lib3mf_model_getbasematerialbyid", model, name, [&](NMR::PLib3MFBase** out) {
    return NMR::lib3mf_model_getbasematerialbyid(model, group, out);
  });
  if (!materials) return std::unexpected(materials.error());
  BYTE r = 0, g = 0, b = 0, a = 0;
  if (auto e = check(NMR::lib3mf_basematerial_getdisplaycolor(materials->get(), index, &r, &g, &b, &a),
                     "lib3mf_basematerial_getdisplaycolor", materials->get(), name);
      !e)
    return std::unexpected(e.error());
  return from_bytes(r, g, b, a);
}

Result<Color> object_color(NMR::PLib3MFBase* model, NMR::PLib3MFBase* object, std::string_view name) {
  auto property = make_handle("lib3mf_object_createdefaultpropertyhandler", object, name, [&](NMR::PLib3MFBase** out) {
    return NMR::lib3mf_object_createdefaultpropertyhandler(object, out);
  });
  if (!property) return std::unexpected(property.error());
  NMR::PLib3MFBase* p = property->get();
  NMR::eModelPropertyType type = NMR::MODELPROPERTYTYPE_NONE;
  if (auto r = check(NMR::lib3mf_defaultpropertyhandler_getpropertytype(p, &type),
                     "lib3mf_defaultpropertyhandler_getpropertytype", p, name);
      !r)
    return std::unexpected(r.error());
  if (type == NMR::MODELPROPERTYTYPE_COLOR) {
    NMR::MODELMESHCOLOR_SRGB c{};
    if (auto r = check(NMR::lib3mf_defaultpropertyhandler_getcolor(p, 0, &c), "lib3mf_defaultpropertyhandler_getcolor",
                       p, name);
        !r)
      return std::unexpected(r.error());
    return from_bytes(c.m_Red, c.m_Green, c.m_Blue, c.m_Alpha);
  }
  if (type != NMR::MODELPROPERTYTYPE_BASEMATERIALS) return Color{0.0, 0.0, 0.0, 0.0};
  DWORD group = 0, index = 0;
  if (auto r = check(NMR::lib3mf_defaultpropertyhandler_getbasematerial(p, &group, &index),
                     "lib3mf_defaultpropertyhandler_getbasematerial", p, name);
      !r)
    return std::unexpected(r.error());
  return material_color(model, group, index, name);
}

// A package read into a model. The members are released in reverse order: the reader, the
// model, then the bytes lib3mf read from.
struct Loaded {
  std::vector<BYTE> buffer;
  Handle model;
  Handle reader;
};

Result<Loaded> load(std::string_view bytes) {
  Loaded loaded;
  // lib3mf takes a non-const buffer: give it a copy rather than casting const away.
  loaded.buffer.assign(bytes.begin(), bytes.end());
  auto model = make_handle("lib3mf_createmodel", nullptr, {},
                           [](NMR::PLib3MFBase** out) { return NMR::lib3mf_createmodel(out); });
  if (!model) return std::unexpected(model.error());
  loaded.model = std::move(*model);
  NMR::PLib3MFBase* m = loaded.model.get();
  auto reader = make_handle("lib3mf_model_queryreader", m, {},
                            [&](NMR::PLib3MFBase** out) { return NMR::lib3mf_model_queryreader(m, "3mf", out); });
  if (!reader) return std::unexpected(reader.error());
  loaded.reader = std::move(*reader);
  NMR::PLib3MFBase* r = loaded.reader.get();
  if (auto e = check(NMR::lib3mf_reader_addrelationtoreadutf8(r, kPrusaModelConfigRelationship),
                     "lib3mf_reader_addrelationtoreadutf8", r);
      !e)
    return std::unexpected(e.error());
  LIB3MFRESULT rc = LIB3MF_OK;
  {
#ifdef MECHFAB_LEAK_SANITIZER
    const __lsan::ScopedDisabler lib3mf_leaks_here;  // see the top of the file
#endif
    rc = NMR::lib3mf_reader_readfrombuffer(r, loaded.buffer.data(), loaded.buffer.size());
  }
  if (rc != LIB3MF_OK) return failure("lib3mf_reader_readfrombuffer", rc, r, {}, ErrorCode::BadInput);
  return loaded;
}

// The text of the attachment at `path`, or nothing when the package has none.
Result<std::optional<std::string>> attachment_text(NMR::PLib3MFBase* model, std::string_view path) {
  DWORD count = 0;
  if (auto r = check(NMR::lib3mf_model_getattachmentcount(model, &count), "lib3mf_model_getattachmentcount", model); !r)
    return std::unexpected(r.error());
  for (DWORD i = 0; i < count; ++i) {
    auto attachment = make_handle("lib3mf_model_getattachment", model, {}, [&](NMR::PLib3MFBase** out) {
      return NMR::lib3mf_model_getattachment(model, i, out);
    });
    if (!attachment) return std::unexpected(attachment.error());
    NMR::PLib3MFBase* a = attachment->get();
    ULONG needed = 0;
    if (auto r = check(NMR::lib3mf_attachment_getpathutf8(a, nullptr, 0, &needed), "lib3mf_attachment_getpathutf8", a);
        !r)
      return std::unexpected(r.error());
    std::string name(static_cast<std::size_t>(needed) + 1, '\0');
    if (auto r = check(NMR::lib3mf_attachment_getpathutf8(a, name.data(), needed + 1, &needed),
                       "lib3mf_attachment_getpathutf8", a);
        !r)
      return std::unexpected(r.error());
    name.resize(std::strlen(name.c_str()));
    if (name != path) continue;
    ULONG64 size = 0;
    if (auto r = check(NMR::lib3mf_attachment_getstreamsize(a, &size), "lib3mf_attachment_getstreamsize", a); !r)
      return std::unexpected(r.error());
    std::string text(static_cast<std::size_t>(size), '\0');
    if (size > 0)
      if (auto r = check(NMR::lib3mf_attachment_writetobuffer(a, reinterpret_cast<BYTE*>(text.data()), size),
                         "lib3mf_attachment_writetobuffer", a);
          !r)
        return std::unexpected(r.error());
    return std::optional<std::string>(std::move(text));
  }
  return std::optional<std::string>();
}

// --- PrusaSlicer's part table, as `prusa_model_config` writes it -------------------------

// The value of attribute `name` in the tag text `tag`, XML entities resolved.
std::optional<std::string> attribute(std::string_view tag, std::string_view name) {
  const std::string key = fmt::format(" {}=\"", name);
  const std::size_t at = tag.find(key);
  if (at == std::string_view::npos) return std::nullopt;
  const std::size_t begin = at + key.size(), end = tag.find('"', begin);
  if (end == std::string_view::npos) return std::nullopt;
  std::string out;
  for (std::size_t i = begin; i < end; ++i) {
    if (tag[i] != '&') {
      out += tag[i];
      continue;
    }
    const std::size_t semi = tag.find(';', i);
    if (semi == std::string_view::npos || semi > end) return std::nullopt;
    const std::string_view entity = tag.substr(i + 1, semi - i - 1);
    static constexpr std::array<std::pair<std::string_view, char>, 5> kNamed = {
        {{"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}}};
    const auto named = std::find_if(kNamed.begin(), kNamed.end(), [&](const auto& e) { return e.first == entity; });
    if (named != kNamed.end()) {
      out += named->second;
    } else if (entity.size() > 1 && entity[0] == '#' && entity[1] != 'x') {
      unsigned code = 0;
      const auto [p, ec] = std::from_chars(entity.data() + 1, entity.data() + entity.size(), code);
      if (ec != std::errc() || p != entity.data() + entity.size() || code > 0x7F) return std::nullopt;
      out += static_cast<char>(code);
    } else {
      return std::nullopt;
    }
    i = semi;
  }
  return out;
}

std::optional<std::size_t> number(std::string_view tag, std::string_view name) {
  const auto text = attribute(tag, name);
  if (!text) return std::nullopt;
  std::size_t value = 0;
  const auto [p, ec] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (ec != std::errc() || p != text->data() + text->size()) return std::nullopt;
  return value;
}

struct TablePart {
  std::string name;
  std::size_t first = 0, last = 0;
};

// The volumes of object `id` in the table: each `<volume firstid lastid>` and the value of
// its `<metadata type="volume" key="name">`. Only the shape mechfab writes is understood.
Result<std::vector<TablePart>> table_parts(std::string_view xml, DWORD id) {
  auto bad = [](std::string why) {
    return make_error(ErrorCode::BadInput, fmt::format("{}: {}", kPrusaModelConfig + 1, why));
  };
  std::vector<TablePart> parts;
  bool in_object = false;
  for (std::size_t at = xml.find('<'); at != std::string_view::npos; at = xml.find('<', at + 1)) {
    const std::size_t end = xml.find('>', at);
    if (end == std::string_view::npos) return bad("a tag is not closed");
    const std::string_view tag = xml.substr(at, end - at);
    if (tag.starts_with("<object ")) {
      in_object = number(tag, "id") == std::optional<std::size_t>(id);
    } else if (tag.starts_with("</object")) {
      in_object = false;
    } else if (in_object && tag.starts_with("<volume ")) {
      const auto first = number(tag, "firstid"), last = number(tag, "lastid");
      if (!first || !last) return bad("a volume without its triangle range");
      parts.push_back({{}, *first, *last});
    } else if (in_object && tag.starts_with("<metadata ") && !parts.empty() &&
               attribute(tag, "type") == std::optional<std::string>("volume") &&
               attribute(tag, "key") == std::optional<std::string>("name")) {
      const auto value = attribute(tag, "value");
      if (!value) return bad("a volume name that cannot be read");
      parts.back().name = *value;
    }
    at = end;
  }
  return parts;
}

Result<std::vector<ThreeMfPartInfo>> object_parts(NMR::PLib3MFBase* model, NMR::PLib3MFBase* object,
                                                   const std::string& name, std::size_t triangles,
                                                   const std::optional<std::string>& table) {
  std::vector<ThreeMfPartInfo> parts;
  if (!table) return parts;
  DWORD id = 0;
  if (auto r = check(NMR::lib3mf_resource_getresourceid(object, &id), "lib3mf_resource_getresourceid", object, name);
      !r)
    return std::unexpected(r.error());
  auto rows = table_parts(*table, id);
  if (!rows) return std::unexpected(rows.error());
  if (rows->empty()) return parts;
  auto property = make_handle("lib3mf_meshobject_createpropertyhandler", object, name, [&](NMR::PLib3MFBase** out) {
    return NMR::lib3mf_meshobject_createpropertyhandler(object, out);
  });
  if (!property) return std::unexpected(property.error());
  NMR::PLib3MFBase* p = property->get();
  for (const TablePart& row : *rows) {
    if (row.first > row.last || row.last >= triangles)
      return make_error(ErrorCode::BadInput, fmt::format("part '{}' of object '{}' has triangles {}..{} of {}",
                                                         row.name, name, row.first, row.last, triangles));
    ThreeMfPartInfo part{row.name, {0.0, 0.0, 0.0, 0.0}, row.first, row.last - row.first + 1};
    // The part's colour when all its triangles have the same base material.
    std::optional<std::pair<DWORD, DWORD>> shared;
    bool uniform = true;
    for (std::size_t t = row.first; t <= row.last && uniform; ++t) {
      DWORD group = 0, index = 0;
      if (auto r = check(NMR::lib3mf_propertyhandler_getbasematerial(p, static_cast<DWORD>(t), &group, &index),
                         "lib3mf_propertyhandler_getbasematerial", p, name);
          !r)
        return std::unexpected(r.error());
      if (!shared) shared.emplace(group, index);
      uniform = group != 0 && *shared == std::pair<DWORD, DWORD>(group, index);
    }
    if (uniform && shared) {
      auto color = material_color(model, shared->first, shared->second, name);
      if (!color) return std::unexpected(color.error());
      part.color = *color;
    }
    parts.push_back(std::move(part));
  }
  return parts;
}

Result<ThreeMfObjectInfo> object_info(NMR::PLib3MFBase* model, NMR::PLib3MFBase* object,
                                      const std::optional<std::string>& table) {
  ThreeMfObjectInfo info;
  auto name = object_name(object);
  if (!name) return std::unexpected(name.error());
  info.name = std::move(*name);
  DWORD vertices = 0, triangles = 0;
  if (auto r = check(NMR::lib3mf_meshobject_getvertexcount(object, &vertices), "lib3mf_meshobject_getvertexcount",
                     object, info.name);
      !r)
    return std::unexpected(r.error());
  if (auto r = check(NMR::lib3mf_meshobject_gettrianglecount(object, &triangles),
                     "lib3mf_meshobject_gettrianglecount", object, info.name);
      !r)
    return std::unexpected(r.error());
  info.vertices = vertices;
  info.triangles = triangles;
  auto color = object_color(model, object, info.name);
  if (!color) return std::unexpected(color.error());
  info.color = *color;
  auto parts = object_parts(model, object, info.name, info.triangles, table);
  if (!parts) return std::unexpected(parts.error());
  info.parts = std::move(*parts);
  return info;
}

}  // namespace

// The package's bytes, as lib3mf writes them.
Result<std::string> package_bytes(NMR::PLib3MFBase* m) {
  auto writer = make_handle("lib3mf_model_querywriter", m, {},
                            [&](NMR::PLib3MFBase** out) { return NMR::lib3mf_model_querywriter(m, "3mf", out); });
  if (!writer) return std::unexpected(writer.error());
  NMR::PLib3MFBase* w = writer->get();
  ULONG64 size = 0;
  if (auto r = check(NMR::lib3mf_writer_getstreamsize(w, &size), "lib3mf_writer_getstreamsize", w); !r)
    return std::unexpected(r.error());
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (auto r = check(NMR::lib3mf_writer_writetobuffer(w, reinterpret_cast<BYTE*>(bytes.data()), size),
                     "lib3mf_writer_writetobuffer", w);
      !r)
    return std::unexpected(r.error());
  return bytes;
}

// A model in millimetres with its build's UUID.
Result<Handle> new_model(std::uint64_t content) {
  auto model = make_handle("lib3mf_createmodel", nullptr, {},
                           [](NMR::PLib3MFBase** out) { return NMR::lib3mf_createmodel(out); });
  if (!model) return std::unexpected(model.error());
  NMR::PLib3MFBase* m = model->get();
  if (auto r = check(NMR::lib3mf_model_setunit(m, NMR::MODELUNIT_MILLIMETER), "lib3mf_model_setunit", m); !r)
    return std::unexpected(r.error());
  if (auto r = check(NMR::lib3mf_model_setbuilduuidutf8(m, uuid(content, UuidRole::Build, 0).c_str()),
                     "lib3mf_model_setbuilduuidutf8", m);
      !r)
    return std::unexpected(r.error());
  return model;
}

// A base material group with one material per object; its resource id and the materials.
Result<std::pair<Handle, std::pair<DWORD, std::vector<DWORD>>>> new_materials(NMR::PLib3MFBase* m,
                                                                             const std::vector<MeshObject>& objects) {
  auto group = make_handle("lib3mf_model_addbasematerialgroup", m, {}, [&](NMR::PLib3MFBase** out) {
    return NMR::lib3mf_model_addbasematerialgroup(m, out);
  });
  if (!group) return std::unexpected(group.error());
  DWORD group_id = 0;
  if (auto r = check(NMR::lib3mf_basematerial_getresourceid(group->get(), &group_id),
                     "lib3mf_basematerial_getresourceid", group->get());
      !r)
    return std::unexpected(r.error());
  auto materials = add_materials(group->get(), objects);
  if (!materials) return std::unexpected(materials.error());
  return std::pair{std::move(*group), std::pair{group_id, std::move(*materials)}};
}

Result<std::string> threemf_bytes(const std::vector<MeshObject>& objects, std::string_view assembly_name) {
  // Every mesh is checked before lib3mf sees any of them.
  if (auto r = check_name(assembly_name, "assembly"); !r) return std::unexpected(r.error());
  Geometry3mf geometry;
  for (const MeshObject& o : objects) {
    if (auto r = check_name(o.name, "object"); !r) return std::unexpected(r.error());
    if (auto r = append(geometry, o); !r) return std::unexpected(r.error());
  }
  const std::uint64_t content = content_hash(objects, assembly_name);
  const std::string name(assembly_name);
  auto model = new_model(content);
  if (!model) return std::unexpected(model.error());
  NMR::PLib3MFBase* m = model->get();
  if (!objects.empty()) {  // a base material group must not be empty, a mesh object neither
    auto group = new_materials(m, objects);
    if (!group) return std::unexpected(group.error());
    const auto& [group_id, materials] = group->second;
    auto id = add_mechanism(m, group_id, materials, geometry, name, content);
    if (!id) return std::unexpected(id.error());
    if (auto r = add_attachment(m, kPrusaModelConfig, kPrusaModelConfigRelationship,
                                prusa_model_config(*id, assembly_name, objects, geometry));
        !r)
      return std::unexpected(r.error());
  }
  return package_bytes(m);
}

Result<std::string> threemf_objects_bytes(const std::vector<MeshObject>& objects) {
  std::vector<Geometry3mf> geometry(objects.size());
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (auto r = check_name(objects[i].name, "object"); !r) return std::unexpected(r.error());
    if (auto r = append(geometry[i], objects[i]); !r) return std::unexpected(r.error());
  }
  const std::uint64_t content = content_hash(objects, "kit");
  auto model = new_model(content);
  if (!model) return std::unexpected(model.error());
  NMR::PLib3MFBase* m = model->get();
  if (!objects.empty()) {
    auto group = new_materials(m, objects);
    if (!group) return std::unexpected(group.error());
    const auto& [group_id, materials] = group->second;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      auto mesh = add_mesh_object(m, objects[i].name, geometry[i], content, i, group_id, materials[i]);
      if (!mesh) return std::unexpected(mesh.error());
      if (auto r = add_build_item(m, mesh->get(), objects[i].name, content, i); !r) return std::unexpected(r.error());
    }
  }
  return package_bytes(m);
}

Result<std::vector<ThreeMfObjectInfo>> read_threemf_info(std::string_view bytes) {
  auto loaded = load(bytes);
  if (!loaded) return std::unexpected(loaded.error());
  NMR::PLib3MFBase* m = loaded->model.get();
  auto table = attachment_text(m, kPrusaModelConfig);
  if (!table) return std::unexpected(table.error());
  auto objects = make_handle("lib3mf_model_getobjects", m, {},
                             [&](NMR::PLib3MFBase** out) { return NMR::lib3mf_model_getobjects(m, out); });
  if (!objects) return std::unexpected(objects.error());
  NMR::PLib3MFBase* it = objects->get();
  std::vector<ThreeMfObjectInfo> infos;
  for (;;) {
    BOOL has_next = 0;
    if (auto r = check(NMR::lib3mf_resourceiterator_movenext(it, &has_next), "lib3mf_resourceiterator_movenext", it);
        !r)
      return std::unexpected(r.error());
    if (!has_next) break;
    auto object = make_handle("lib3mf_resourceiterator_getcurrent", it, {}, [&](NMR::PLib3MFBase** out) {
      return NMR::lib3mf_resourceiterator_getcurrent(it, out);
    });
    if (!object) return std::unexpected(object.error());
    BOOL is_mesh = 0;
    if (auto r = check(NMR::lib3mf_object_ismeshobject(object->get(), &is_mesh), "lib3mf_object_ismeshobject",
                       object->get());
        !r)
      return std::unexpected(r.error());
    if (!is_mesh) continue;
    auto info = object_info(m, object->get(), *table);
    if (!info) return std::unexpected(info.error());
    infos.push_back(std::move(*info));
  }
  return infos;
}

Result<std::vector<ThreeMfBuildItem>> read_threemf_build(std::string_view bytes) {
  auto loaded = load(bytes);
  if (!loaded) return std::unexpected(loaded.error());
  NMR::PLib3MFBase* m = loaded->model.get();
  auto items = make_handle("lib3mf_model_getbuilditems", m, {},
                           [&](NMR::PLib3MFBase** out) { return NMR::lib3mf_model_getbuilditems(m, out); });
  if (!items) return std::unexpected(items.error());
  NMR::PLib3MFBase* it = items->get();
  std::vector<ThreeMfBuildItem> out;
  for (;;) {
    BOOL has_next = 0;
    if (auto r = check(NMR::lib3mf_builditemiterator_movenext(it, &has_next), "lib3mf_builditemiterator_movenext", it);
        !r)
      return std::unexpected(r.error());
    if (!has_next) break;
    auto item = make_handle("lib3mf_builditemiterator_getcurrent", it, {}, [&](NMR::PLib3MFBase** o) {
      return NMR::lib3mf_builditemiterator_getcurrent(it, o);
    });
    if (!item) return std::unexpected(item.error());
    NMR::PLib3MFBase* b = item->get();
    auto object = make_handle("lib3mf_builditem_getobjectresource", b, {}, [&](NMR::PLib3MFBase** o) {
      return NMR::lib3mf_builditem_getobjectresource(b, o);
    });
    if (!object) return std::unexpected(object.error());
    auto name = object_name(object->get());
    if (!name) return std::unexpected(name.error());
    BOOL transformed = 0;
    if (auto r = check(NMR::lib3mf_builditem_hasobjecttransform(b, &transformed),
                       "lib3mf_builditem_hasobjecttransform", b, *name);
        !r)
      return std::unexpected(r.error());
    out.push_back({std::move(*name), transformed != 0});
  }
  return out;
}

}  // namespace mechfab
