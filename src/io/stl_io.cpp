// Binary STL, written by hand: the format is 50 bytes per triangle and needs no library.
//
// Bytes are emitted one by one in little-endian order rather than by copying structs, so
// the output does not depend on the host's byte order or struct padding.
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>

#include "mechfab/mesh_io.hpp"

namespace mechfab {
namespace {

constexpr std::size_t kHeaderBytes = 80;
constexpr std::size_t kFacetBytes = 50;

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}

void put_f32(std::string& out, double v) { put_u32(out, std::bit_cast<std::uint32_t>(static_cast<float>(v))); }

void put_vec(std::string& out, const Vec3& v) {
  put_f32(out, v.x);
  put_f32(out, v.y);
  put_f32(out, v.z);
}

// Computed in double from the double vertices, so thin triangles keep a sane direction
// even where their float32 corners would nearly coincide.
Vec3 unit_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u{b.x - a.x, b.y - a.y, b.z - a.z};
  const Vec3 v{c.x - a.x, c.y - a.y, c.z - a.z};
  const Vec3 n{u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
  const double len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  if (!(len > 0.0) || !std::isfinite(len)) return {};
  return {n.x / len, n.y / len, n.z / len};
}

std::string header(std::string_view text) {
  std::string h;
  std::size_t lead = 0;
  while (lead < text.size() && std::isspace(static_cast<unsigned char>(text[lead]))) ++lead;
  std::string first5;
  for (std::size_t i = lead; i < text.size() && first5.size() < 5; ++i)
    first5.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(text[i]))));
  if (first5 == "solid") h = "binary ";
  h.append(text.substr(0, kHeaderBytes));
  h.resize(kHeaderBytes, '\0');
  return h;
}

void put_facets(std::string& out, const Mesh& mesh) {
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices.at(static_cast<std::size_t>(t[0]));
    const Vec3& b = mesh.vertices.at(static_cast<std::size_t>(t[1]));
    const Vec3& c = mesh.vertices.at(static_cast<std::size_t>(t[2]));
    put_vec(out, unit_normal(a, b, c));
    put_vec(out, a);
    put_vec(out, b);
    put_vec(out, c);
    out.push_back('\0');  // attribute byte count: unused
    out.push_back('\0');
  }
}

std::string stl_of(const std::vector<const Mesh*>& meshes, std::string_view header_text) {
  std::size_t count = 0;
  for (const Mesh* m : meshes) count += m->triangles.size();
  std::string out = header(header_text);
  out.reserve(kHeaderBytes + 4 + kFacetBytes * count);
  put_u32(out, static_cast<std::uint32_t>(count));
  for (const Mesh* m : meshes) put_facets(out, *m);
  return out;
}

}  // namespace

std::string stl_binary(const Mesh& mesh, std::string_view header_text) { return stl_of({&mesh}, header_text); }

std::string stl_binary(const std::vector<MeshObject>& objects, std::string_view header_text) {
  std::vector<const Mesh*> meshes;
  meshes.reserve(objects.size());
  for (const MeshObject& o : objects) meshes.push_back(&o.mesh);
  return stl_of(meshes, header_text);
}

}  // namespace mechfab
