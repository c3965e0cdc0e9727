#pragma once
/// Mesh files for printing: binary STL (no dependency, `src/io/stl_io.cpp`) and 3MF (lib3mf,
/// `src/io/threemf_adapter.cpp`, the only file that includes lib3mf's headers).
///
/// Meshes are in millimetres, already placed as assembled; triangles are counter-clockwise
/// seen from outside (see `Mesh`).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "mechfab/error.hpp"
#include "mechfab/geometry.hpp"
#include "mechfab/scene.hpp"

namespace mechfab {

/// One printable object: a named, coloured mesh in millimetres, placed as assembled.
struct MeshObject {
  std::string name;  ///< UTF-8; becomes the 3MF object (and material) name
  Color color{1.0, 1.0, 1.0, 1.0};
  Mesh mesh;
};

/// Binary STL bytes: an 80-byte header (`header_text` truncated or zero-padded), the facet
/// count, then per triangle its unit normal (from the vertex order; (0, 0, 0) for a
/// degenerate triangle), its three vertices and a zero attribute word, all float32 little
/// endian: 84 + 50 · triangles bytes. A header starting with "solid" (which makes some
/// readers take the file for ASCII STL) is written with "binary " in front.
/// Precondition: every triangle index is a vertex of the mesh (std::out_of_range if not).
[[nodiscard]] std::string stl_binary(const Mesh& mesh, std::string_view header_text);

/// All objects' triangles in one binary STL (names and colours are not kept).
[[nodiscard]] std::string stl_binary(const std::vector<MeshObject>& objects, std::string_view header_text);

/// A .3mf package in memory: unit millimetre, one mesh object per entry in order, named, its
/// colour as a base material (core specification: `basematerials` / `displaycolor`, RGBA
/// rounded to 8 bits), and one build item per object with the identity transform. The
/// package's UUIDs are derived from its content, so equal input gives equal bytes.
/// Errors (Internal, naming the object): a mesh without triangles (lib3mf needs geometry), a
/// triangle index outside the vertices, a coordinate that is not a finite float; a failing
/// lib3mf call is an Internal error naming the call.
[[nodiscard]] Result<std::string> threemf_bytes(const std::vector<MeshObject>& objects);

/// What `read_threemf_info` finds about one mesh object of a 3MF package.
struct ThreeMfObjectInfo {
  std::string name;
  Color color{0.0, 0.0, 0.0, 0.0};  ///< its default base material or colour; (0,0,0,0) when it has none
  std::size_t vertices = 0;
  std::size_t triangles = 0;
};

/// Reads a 3MF package back (for tests): its mesh objects in file order (components
/// objects are skipped). Errors: BadInput when lib3mf cannot read the bytes as 3MF,
/// Internal for any other failing lib3mf call.
/// Note: Debian's lib3mf 1.8.1 leaks a few hundred bytes per read (the zip entries it opens,
/// upstream lib3mf issue #180, fixed in 2.x); sanitizer builds ignore exactly that leak.
[[nodiscard]] Result<std::vector<ThreeMfObjectInfo>> read_threemf_info(std::string_view bytes);

}  // namespace mechfab
