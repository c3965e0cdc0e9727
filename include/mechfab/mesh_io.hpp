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
  std::string name;  ///< UTF-8; becomes the 3MF part (and material) name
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

/// A .3mf package in memory that prints the objects pre-assembled, each where it is. Unit
/// millimetre; the objects are the parts of one mesh object named `assembly_name`:
///  - its mesh holds every object's vertices and triangles, in order, none shared between
///    objects; the build has one item, it, with the identity transform;
///  - each object's colour is a base material named after the object (core specification:
///    `basematerials` / `displaycolor`, RGBA rounded to 8 bits), set on each of its
///    triangles; the mesh object's own (default) material is the first object's;
///  - PrusaSlicer's part table (`Metadata/Slic3r_PE_model.config`) gives each object's
///    triangle range and name, so PrusaSlicer shows them as named parts of one object.
/// Why one object: slicers place every 3MF object on the bed by itself (PrusaSlicer 2.5 drops
/// each to z = 0, and reads a components object as its components' objects, each placed by
/// itself), which would pull apart parts stacked as assembled. With no objects the package
/// has no object and an empty build.
/// The package's UUIDs are derived from its content (objects and assembly name), so equal
/// input gives equal bytes.
/// Errors (Internal, naming the object): a name (object's or assembly's) that is not UTF-8
/// text XML can hold, a mesh without triangles (lib3mf needs geometry), a triangle index
/// outside the vertices, a triangle using a vertex twice, a coordinate that is not a finite
/// float within 10^9 mm (lib3mf's limit); a failing lib3mf call is an Internal error naming
/// the call.
[[nodiscard]] Result<std::string> threemf_bytes(const std::vector<MeshObject>& objects,
                                                std::string_view assembly_name = "mechanism");

/// A .3mf package that prints each object by itself, where it lies (a kit's plate): unit
/// millimetre, one mesh object per object, named, with its colour as its base material,
/// and one build item each with the identity transform (the meshes are placed already).
/// UUIDs from the content, as `threemf_bytes`; the same errors.
[[nodiscard]] Result<std::string> threemf_objects_bytes(const std::vector<MeshObject>& objects);

/// One part of a mesh object, from PrusaSlicer's part table.
struct ThreeMfPartInfo {
  std::string name;
  Color color{0.0, 0.0, 0.0, 0.0};  ///< the base material all its triangles have; (0,0,0,0) when they differ
  std::size_t first_triangle = 0;
  std::size_t triangles = 0;
};

/// What `read_threemf_info` finds about one mesh object of a 3MF package.
struct ThreeMfObjectInfo {
  std::string name;
  Color color{0.0, 0.0, 0.0, 0.0};  ///< its default base material or colour; (0,0,0,0) when it has none
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::vector<ThreeMfPartInfo> parts;  ///< in table order; empty when the package has no part table for it
};

/// Reads a 3MF package back (for tests): its mesh objects in file order (components
/// objects are skipped) with their parts, from the part table as `threemf_bytes` writes it
/// (found through mechfab's relationship; PrusaSlicer's own files are read without parts). Errors: BadInput when lib3mf cannot read the bytes
/// as 3MF or the part table does not fit, Internal for any other failing lib3mf call.
/// Note: Debian's lib3mf 1.8.1 leaks a few hundred bytes per read (the zip entries it opens,
/// upstream lib3mf issue #180, fixed in 2.x); sanitizer builds ignore exactly that leak.
[[nodiscard]] Result<std::vector<ThreeMfObjectInfo>> read_threemf_info(std::string_view bytes);

/// One build item of a 3MF package.
struct ThreeMfBuildItem {
  std::string object;        ///< the name of the object it places
  bool transformed = false;  ///< whether its transform differs from the identity
};

/// Reads a 3MF package's build items back, in file order (for tests). Errors as
/// `read_threemf_info`.
[[nodiscard]] Result<std::vector<ThreeMfBuildItem>> read_threemf_build(std::string_view bytes);

}  // namespace mechfab
