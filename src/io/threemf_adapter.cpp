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
// Reading: lib3mf 1.8.1 never closes the zip entries it opens while reading a package
// (upstream lib3mf issue #180, fixed in 2.x), a few hundred bytes per read. In sanitizer
// builds that one call runs with LeakSanitizer disabled, so the tests still catch every
// handle this file would fail to release; a suppression file cannot do it, as the leaked
// blocks' stacks end in libzip, which mechfab also uses directly.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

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

std::uint64_t content_hash(const std::vector<MeshObject>& objects) {
  std::uint64_t h = kFnvOffset;
  for (const MeshObject& o : objects) {
    const std::uint64_t n = o.name.size();
    hash_bytes(h, &n, sizeof n);
    hash_bytes(h, o.name.data(), o.name.size());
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

BYTE channel(double c) {
  if (!(c > 0.0)) return 0;  // also NaN
  if (c >= 1.0) return 255;
  return static_cast<BYTE>(std::lround(c * 255.0));
}

struct Geometry3mf {
  std::vector<NMR::MODELMESHVERTEX> vertices;
  std::vector<NMR::MODELMESHTRIANGLE> triangles;
};

// lib3mf 1.8.1 writes a mesh without triangles and an out-of-range index without complaint
// (a file no slicer accepts), so the mesh is checked here, where the object can be named.
Result<Geometry3mf> to_lib3mf(const MeshObject& o) {
  const Mesh& m = o.mesh;
  auto bad = [&](std::string why) {
    return make_error(ErrorCode::Internal, fmt::format("cannot write object '{}' to 3MF: {}", o.name, why));
  };
  if (m.triangles.empty()) return bad("its mesh has no triangles");
  constexpr std::size_t kMax = std::numeric_limits<DWORD>::max();
  if (m.vertices.size() > kMax || m.triangles.size() > kMax) return bad("its mesh is too large for lib3mf");
  Geometry3mf g;
  g.vertices.reserve(m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Vec3& v = m.vertices[i];
    NMR::MODELMESHVERTEX out{};
    out.m_fPosition[0] = static_cast<float>(v.x);
    out.m_fPosition[1] = static_cast<float>(v.y);
    out.m_fPosition[2] = static_cast<float>(v.z);
    for (const float f : out.m_fPosition)
      if (!std::isfinite(f)) return bad(fmt::format("vertex {} is not a finite float ({}, {}, {})", i, v.x, v.y, v.z));
    g.vertices.push_back(out);
  }
  g.triangles.reserve(m.triangles.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    NMR::MODELMESHTRIANGLE out{};
    for (int k = 0; k < 3; ++k) {
      const int index = m.triangles[i][static_cast<std::size_t>(k)];
      if (index < 0 || static_cast<std::size_t>(index) >= m.vertices.size())
        return bad(fmt::format("triangle {} uses vertex {} of {}", i, index, m.vertices.size()));
      out.m_nIndices[k] = static_cast<DWORD>(index);
    }
    g.triangles.push_back(out);
  }
  return g;
}

Result<void> add_object(NMR::PLib3MFBase* model, NMR::PLib3MFBase* materials, DWORD materials_id,
                        const MeshObject& o, Geometry3mf& g, std::uint64_t content, std::size_t index) {
  const std::string& name = o.name;
  auto mesh = make_handle("lib3mf_model_addmeshobject", model, name,
                          [&](NMR::PLib3MFBase** out) { return NMR::lib3mf_model_addmeshobject(model, out); });
  if (!mesh) return std::unexpected(mesh.error());
  NMR::PLib3MFBase* m = mesh->get();
  if (auto r = check(NMR::lib3mf_object_setuuidutf8(m, uuid(content, UuidRole::Object, index).c_str()),
                     "lib3mf_object_setuuidutf8", m, name);
      !r)
    return r;
  if (auto r = check(NMR::lib3mf_object_setnameutf8(m, name.c_str()), "lib3mf_object_setnameutf8", m, name); !r)
    return r;
  if (auto r = check(NMR::lib3mf_meshobject_setgeometry(m, g.vertices.data(), static_cast<DWORD>(g.vertices.size()),
                                                        g.triangles.data(), static_cast<DWORD>(g.triangles.size())),
                     "lib3mf_meshobject_setgeometry", m, name);
      !r)
    return r;

  DWORD material = 0;
  const Color& c = o.color;
  if (auto r = check(NMR::lib3mf_basematerial_addmaterialutf8(materials, name.c_str(), channel(c[0]), channel(c[1]),
                                                              channel(c[2]), &material),
                     "lib3mf_basematerial_addmaterialutf8", materials, name);
      !r)
    return r;
  if (auto r = check(NMR::lib3mf_basematerial_setdisplaycolorrgba(materials, material, channel(c[0]), channel(c[1]),
                                                                  channel(c[2]), channel(c[3])),
                     "lib3mf_basematerial_setdisplaycolorrgba", materials, name);
      !r)
    return r;
  auto property = make_handle("lib3mf_object_createdefaultpropertyhandler", m, name, [&](NMR::PLib3MFBase** out) {
    return NMR::lib3mf_object_createdefaultpropertyhandler(m, out);
  });
  if (!property) return std::unexpected(property.error());
  if (auto r = check(NMR::lib3mf_defaultpropertyhandler_setbasematerial(property->get(), materials_id, material),
                     "lib3mf_defaultpropertyhandler_setbasematerial", property->get(), name);
      !r)
    return r;

  // No transform: the identity, the meshes being placed already.
  auto item = make_handle("lib3mf_model_addbuilditem", model, name, [&](NMR::PLib3MFBase** out) {
    return NMR::lib3mf_model_addbuilditem(model, m, nullptr, out);
  });
  if (!item) return std::unexpected(item.error());
  return check(NMR::lib3mf_builditem_setuuidutf8(item->get(), uuid(content, UuidRole::Item, index).c_str()),
               "lib3mf_builditem_setuuidutf8", item->get(), name);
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

Result<ThreeMfObjectInfo> object_info(NMR::PLib3MFBase* model, NMR::PLib3MFBase* object) {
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
  return info;
}

}  // namespace

Result<std::string> threemf_bytes(const std::vector<MeshObject>& objects) {
  // Every mesh is checked before lib3mf sees any of them.
  std::vector<Geometry3mf> geometry;
  geometry.reserve(objects.size());
  for (const MeshObject& o : objects) {
    auto g = to_lib3mf(o);
    if (!g) return std::unexpected(g.error());
    geometry.push_back(std::move(*g));
  }
  const std::uint64_t content = content_hash(objects);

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
  if (!objects.empty()) {  // a base material group must not be empty
    auto materials = make_handle("lib3mf_model_addbasematerialgroup", m, {}, [&](NMR::PLib3MFBase** out) {
      return NMR::lib3mf_model_addbasematerialgroup(m, out);
    });
    if (!materials) return std::unexpected(materials.error());
    DWORD materials_id = 0;
    if (auto r = check(NMR::lib3mf_basematerial_getresourceid(materials->get(), &materials_id),
                       "lib3mf_basematerial_getresourceid", materials->get());
        !r)
      return std::unexpected(r.error());
    for (std::size_t i = 0; i < objects.size(); ++i)
      if (auto r = add_object(m, materials->get(), materials_id, objects[i], geometry[i], content, i); !r)
        return std::unexpected(r.error());
  }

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

Result<std::vector<ThreeMfObjectInfo>> read_threemf_info(std::string_view bytes) {
  // lib3mf takes a non-const buffer: give it a copy rather than casting const away.
  std::vector<BYTE> buffer(bytes.begin(), bytes.end());
  auto model = make_handle("lib3mf_createmodel", nullptr, {},
                           [](NMR::PLib3MFBase** out) { return NMR::lib3mf_createmodel(out); });
  if (!model) return std::unexpected(model.error());
  NMR::PLib3MFBase* m = model->get();
  auto reader = make_handle("lib3mf_model_queryreader", m, {},
                            [&](NMR::PLib3MFBase** out) { return NMR::lib3mf_model_queryreader(m, "3mf", out); });
  if (!reader) return std::unexpected(reader.error());
  LIB3MFRESULT rc = LIB3MF_OK;
  {
#ifdef MECHFAB_LEAK_SANITIZER
    const __lsan::ScopedDisabler lib3mf_leaks_here;  // see the top of the file
#endif
    rc = NMR::lib3mf_reader_readfrombuffer(reader->get(), buffer.data(), buffer.size());
  }
  if (rc != LIB3MF_OK) return failure("lib3mf_reader_readfrombuffer", rc, reader->get(), {}, ErrorCode::BadInput);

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
    auto info = object_info(m, object->get());
    if (!info) return std::unexpected(info.error());
    infos.push_back(std::move(*info));
  }
  return infos;
}

}  // namespace mechfab
