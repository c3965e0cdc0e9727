// Mesh files: binary STL bytes parsed back, 3MF packages read back through lib3mf and
// sliced by a real slicer (PrusaSlicer), and output sets that write into subfolders.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "mechfab_support/test_support.hpp"
#include "mechfab/mesh_io.hpp"
#include "mechfab/pipeline.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;

// Axis-aligned box [lo, lo + size], 12 triangles counter-clockwise seen from outside.
Mesh box(Vec3 lo, Vec3 size) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back({lo.x + ((i & 1) ? size.x : 0.0), lo.y + ((i & 2) ? size.y : 0.0),
                          lo.z + ((i & 4) ? size.z : 0.0)});
  // Each face as a quad a b c d, counter-clockwise from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

Mesh tetrahedron() {
  return Mesh{{{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}};
}

// An independent little-endian reader of the STL bytes.
struct StlFacet {
  std::array<float, 3> normal;
  std::array<std::array<float, 3>, 3> corners;
  std::uint16_t attribute = 0;
};

std::uint32_t u32_at(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s.at(at + static_cast<std::size_t>(i)));
  return v;
}
float f32_at(const std::string& s, std::size_t at) { return std::bit_cast<float>(u32_at(s, at)); }

std::vector<StlFacet> facets_of(const std::string& stl) {
  std::vector<StlFacet> out(u32_at(stl, 80));
  for (std::size_t f = 0; f < out.size(); ++f) {
    const std::size_t base = 84 + 50 * f;
    for (std::size_t k = 0; k < 3; ++k) out[f].normal[k] = f32_at(stl, base + 4 * k);
    for (std::size_t c = 0; c < 3; ++c)
      for (std::size_t k = 0; k < 3; ++k) out[f].corners[c][k] = f32_at(stl, base + 12 + 12 * c + 4 * k);
    out[f].attribute = static_cast<std::uint16_t>(static_cast<unsigned char>(stl.at(base + 48)) |
                                                  (static_cast<unsigned char>(stl.at(base + 49)) << 8));
  }
  return out;
}

TEST(Stl, UnitCubeHasOutwardUnitNormalsAndExactFloats) {
  // Off the origin and at coordinates that are not exact floats, so conversion is visible.
  const Vec3 lo{10.1, -20.3, 0.7};
  const Mesh cube = box(lo, {1.0, 1.0, 1.0});
  ASSERT_EQ(cube.triangles.size(), 12u);
  const std::string stl = stl_binary(cube, "mechfab test cube");
  ASSERT_EQ(stl.size(), 84u + 50u * 12u);
  EXPECT_EQ(std::string(stl.data(), 17), "mechfab test cube");
  for (std::size_t i = 17; i < 80; ++i) EXPECT_EQ(stl[i], '\0') << "header padding at " << i;
  EXPECT_EQ(u32_at(stl, 80), 12u);

  const Vec3 centre{lo.x + 0.5, lo.y + 0.5, lo.z + 0.5};
  const std::vector<StlFacet> facets = facets_of(stl);
  for (std::size_t f = 0; f < facets.size(); ++f) {
    const StlFacet& s = facets[f];
    const std::array<double, 3> n{s.normal[0], s.normal[1], s.normal[2]};
    EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0, 1e-6) << "facet " << f;
    // A cube face normal is one axis; it must point from the centre towards the face.
    double mid[3] = {0, 0, 0};
    for (const auto& c : s.corners)
      for (std::size_t k = 0; k < 3; ++k) mid[k] += static_cast<double>(c[k]) / 3.0;
    const double outward = n[0] * (mid[0] - centre.x) + n[1] * (mid[1] - centre.y) + n[2] * (mid[2] - centre.z);
    EXPECT_NEAR(outward, 0.5, 1e-5) << "facet " << f << " normal points inward or off-axis";
    for (std::size_t c = 0; c < 3; ++c) {
      const Vec3& v = cube.vertices[static_cast<std::size_t>(cube.triangles[f][c])];
      EXPECT_EQ(s.corners[c][0], static_cast<float>(v.x)) << "facet " << f << " corner " << c;
      EXPECT_EQ(s.corners[c][1], static_cast<float>(v.y)) << "facet " << f << " corner " << c;
      EXPECT_EQ(s.corners[c][2], static_cast<float>(v.z)) << "facet " << f << " corner " << c;
    }
    EXPECT_EQ(s.attribute, 0u);
  }
}

TEST(Stl, HeaderIsCutAtEightyBytesAndNeverReadsAsAscii) {
  const Mesh t = tetrahedron();
  const std::string long_header(200, 'h');
  const std::string a = stl_binary(t, long_header);
  EXPECT_EQ(a.size(), 84u + 50u * 4u);
  EXPECT_EQ(a.substr(0, 80), std::string(80, 'h'));
  const std::string b = stl_binary(t, "solid gear");
  EXPECT_EQ(std::string(b.data()), "binary solid gear") << "an ASCII-looking header is disarmed";
  EXPECT_EQ(b.substr(80), a.substr(80)) << "the header does not change the body";
}

TEST(Stl, DegenerateTriangleGetsZeroNormal) {
  const Mesh sliver{{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, {{0, 1, 2}}};
  const auto facets = facets_of(stl_binary(sliver, ""));
  ASSERT_EQ(facets.size(), 1u);
  EXPECT_EQ(facets[0].normal, (std::array<float, 3>{0.0f, 0.0f, 0.0f}));
}

TEST(Stl, ObjectsGoIntoOneFileInOrder) {
  const std::vector<MeshObject> objects = {{"cube", {1, 0, 0, 1}, box({0, 0, 0}, {2, 2, 2})},
                                           {"tetra", {0, 1, 0, 1}, tetrahedron()}};
  const std::string stl = stl_binary(objects, "two");
  ASSERT_EQ(stl.size(), 84u + 50u * 16u);
  const auto facets = facets_of(stl);
  ASSERT_EQ(facets.size(), 16u);
  EXPECT_EQ(stl.substr(84, 50 * 12), stl_binary(objects[0].mesh, "").substr(84));
  EXPECT_EQ(stl.substr(84 + 50 * 12), stl_binary(objects[1].mesh, "").substr(84));
}

TEST(ThreeMf, ObjectsArePartsOfOneObjectWithNamesColoursAndCounts) {
  const std::vector<MeshObject> objects = {
      {"gear A & <B> \"'", {0.8, 0.2, 0.1, 1.0}, box({5, 5, 0}, {3, 4, 2})},
      {"bras \xc3\xa9tir\xc3\xa9", {0.05, 0.5, 0.9, 0.4}, tetrahedron()},
  };
  auto bytes = threemf_bytes(objects);
  ASSERT_TRUE(bytes.has_value()) << to_string(bytes.error());
  EXPECT_EQ(bytes->substr(0, 2), "PK") << "a 3MF package is a zip archive";

  auto info = read_threemf_info(*bytes);
  ASSERT_TRUE(info.has_value()) << to_string(info.error());
  ASSERT_EQ(info->size(), 1u) << "one object, so that slicers keep the parts where they are";
  const ThreeMfObjectInfo& mechanism = info->front();
  EXPECT_EQ(mechanism.name, "mechanism");
  EXPECT_EQ(mechanism.vertices, 8u + 4u);
  EXPECT_EQ(mechanism.triangles, 12u + 4u);
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_NEAR(mechanism.color[k], objects[0].color[k], 1.0 / 255.0) << "default material: the first part's";
  ASSERT_EQ(mechanism.parts.size(), 2u);
  std::size_t first = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    const ThreeMfPartInfo& part = mechanism.parts[i];
    EXPECT_EQ(part.name, objects[i].name);
    EXPECT_EQ(part.first_triangle, first);
    EXPECT_EQ(part.triangles, objects[i].mesh.triangles.size());
    first += part.triangles;
    for (std::size_t k = 0; k < 4; ++k)
      EXPECT_NEAR(part.color[k], objects[i].color[k], 1.0 / 255.0) << part.name << " channel " << k;
  }

  auto again = threemf_bytes(objects);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(*again, *bytes) << "equal input gives equal bytes (no random UUIDs)";
  std::vector<MeshObject> moved = objects;
  moved[1].mesh.vertices[3].z = 11.0;
  auto other = threemf_bytes(moved);
  ASSERT_TRUE(other.has_value());
  EXPECT_NE(*other, *bytes);
}

TEST(ThreeMf, TheBuildIsOneUntransformedItem) {
  const std::vector<MeshObject> objects = {
      {"base", {0.5, 0.5, 0.5, 1.0}, box({0, 0, 0}, {10, 10, 10})},
      {"arm", {0.9, 0.1, 0.1, 1.0}, box({0, 0, 30}, {10, 10, 10})},
      {"pin", {0.1, 0.9, 0.1, 1.0}, tetrahedron()},
  };
  auto bytes = threemf_bytes(objects, "four-bar");
  ASSERT_TRUE(bytes.has_value()) << to_string(bytes.error());
  auto build = read_threemf_build(*bytes);
  ASSERT_TRUE(build.has_value()) << to_string(build.error());
  ASSERT_EQ(build->size(), 1u) << "a slicer would lay each build item on the bed by itself";
  EXPECT_EQ(build->front().object, "four-bar");
  EXPECT_FALSE(build->front().transformed) << "the parts stay where they were placed";

  auto info = read_threemf_info(*bytes);
  ASSERT_TRUE(info.has_value()) << to_string(info.error());
  ASSERT_EQ(info->size(), 1u);
  EXPECT_EQ(info->front().name, "four-bar");
  ASSERT_EQ(info->front().parts.size(), objects.size());
  for (std::size_t i = 0; i < objects.size(); ++i) EXPECT_EQ(info->front().parts[i].name, objects[i].name);

  auto default_name = threemf_bytes(objects);
  ASSERT_TRUE(default_name.has_value());
  EXPECT_NE(*default_name, *bytes) << "the assembly name is part of the content";
}

TEST(ThreeMf, NoObjectsIsAnEmptyBuild) {
  auto bytes = threemf_bytes({});
  ASSERT_TRUE(bytes.has_value()) << to_string(bytes.error());
  auto build = read_threemf_build(*bytes);
  ASSERT_TRUE(build.has_value()) << to_string(build.error());
  EXPECT_TRUE(build->empty());
  auto info = read_threemf_info(*bytes);
  ASSERT_TRUE(info.has_value()) << to_string(info.error());
  EXPECT_TRUE(info->empty());
}

TEST(ThreeMf, MeshesThatCannotBeWrittenAreErrorsNamingTheObject) {
  const std::vector<MeshObject> empty = {{"good", {1, 1, 1, 1}, tetrahedron()}, {"hollow", {1, 1, 1, 1}, Mesh{}}};
  auto r = threemf_bytes(empty);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::Internal);
  EXPECT_NE(r.error().message.find("'hollow'"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("no triangles"), std::string::npos) << r.error().message;

  Mesh bad_index = tetrahedron();
  bad_index.triangles[2][1] = 4;
  r = threemf_bytes({{"pin", {1, 1, 1, 1}, bad_index}});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("'pin'"), std::string::npos) << r.error().message;

  // lib3mf would refuse the whole mesh for this one triangle; the part is named instead.
  const Mesh sliver{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 1}}};
  r = threemf_bytes({{"good", {1, 1, 1, 1}, tetrahedron()}, {"sliver", {1, 1, 1, 1}, sliver}});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::Internal);
  EXPECT_NE(r.error().message.find("'sliver'"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("uses a vertex twice"), std::string::npos) << r.error().message;

  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), 2.0e9}) {
    Mesh far = tetrahedron();
    far.vertices[1].x = bad;
    r = threemf_bytes({{"far", {1, 1, 1, 1}, far}});
    ASSERT_FALSE(r.has_value()) << bad;
    EXPECT_NE(r.error().message.find("'far'"), std::string::npos) << r.error().message;
  }

  // lib3mf 1.8.1 would write these bytes as they are, into XML no reader accepts.
  for (const std::string& bad : {std::string("bad \xff name"), std::string("over\xc0\xaflong"),
                                std::string("bell\x07"), std::string("cut \xe2\x82")}) {
    r = threemf_bytes({{"good", {1, 1, 1, 1}, tetrahedron()}, {bad, {1, 1, 1, 1}, tetrahedron()}});
    ASSERT_FALSE(r.has_value()) << bad;
    EXPECT_EQ(r.error().code, ErrorCode::Internal);
    EXPECT_NE(r.error().message.find("not UTF-8 text"), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.find(bad), std::string::npos) << "the message itself stays UTF-8";
    r = threemf_bytes({{"good", {1, 1, 1, 1}, tetrahedron()}}, bad);
    ASSERT_FALSE(r.has_value()) << "assembly name " << bad;
    EXPECT_NE(r.error().message.find("assembly"), std::string::npos) << r.error().message;
  }
  r = threemf_bytes({{"\xe6\xad\xaf\xe8\xbd\xae \xf0\x9f\x94\xa7\ttab", {1, 1, 1, 1}, tetrahedron()}});
  EXPECT_TRUE(r.has_value()) << "any UTF-8 text is a name";
}

TEST(ThreeMf, ReadingSomethingElseIsBadInput) {
  for (const std::string& junk : {std::string(), std::string("PK\x03\x04 not really"), std::string(1000, 'x')}) {
    auto r = read_threemf_info(junk);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, ErrorCode::BadInput);
    EXPECT_NE(r.error().message.find("lib3mf_reader_readfrombuffer"), std::string::npos) << r.error().message;
    auto b = read_threemf_build(junk);
    ASSERT_FALSE(b.has_value());
    EXPECT_EQ(b.error().code, ErrorCode::BadInput);
  }
}

// A fresh folder per test, removed afterwards.
class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("mechfab-mesh-io-") + info->test_suite_name() + "-" +
                                        info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// --- a real slicer ---------------------------------------------------------------------

// A shell word: single quotes, with any single quote inside closed, escaped and reopened.
std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int exit_code(int status) {
  if (status == -1) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

class PrusaSlicer : public TempDir {
 protected:
  struct Run {
    int code = -1;
    std::string output;  // stdout and stderr
  };
  // PrusaSlicer with its own empty configuration folder (not the user's), all output to a file.
  Run slicer(const std::string& args) {
    const fs::path log = dir_ / "slicer.log";
    const std::string cmd = "prusa-slicer --datadir " + shell_quoted((dir_ / "config").string()) + " " + args + " >" +
                            shell_quoted(log.string()) + " 2>&1";
    Run r;
    r.code = exit_code(std::system(cmd.c_str()));
    r.output = test::read_text(log);
    return r;
  }
};

TEST_F(PrusaSlicer, SlicesThePartsAtTheirOwnHeights) {
  ASSERT_EQ(exit_code(std::system("command -v prusa-slicer >/dev/null 2>&1")), 0)
      << "prusa-slicer is required on PATH for this test (scripts/test installs it: MECHFAB_TEST_PACKAGES in "
         "scripts/deps.sh)";

  // Two cubes, the second 20 mm above the first: dropped onto the bed one by one, both
  // would end at z = 10.
  const std::vector<MeshObject> objects = {{"low", {0.8, 0.2, 0.1, 1.0}, box({0, 0, 0}, {10, 10, 10})},
                                           {"high", {0.1, 0.2, 0.8, 1.0}, box({0, 0, 30}, {10, 10, 10})}};
  auto bytes = threemf_bytes(objects);
  ASSERT_TRUE(bytes.has_value()) << to_string(bytes.error());
  const fs::path file = dir_ / "cubes.3mf";
  std::ofstream(file, std::ios::binary).write(bytes->data(), static_cast<std::streamsize>(bytes->size()));
  ASSERT_EQ(fs::file_size(file), bytes->size());

  const Run info = slicer("--info " + shell_quoted(file.string()));
  ASSERT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("manifold = yes"), std::string::npos) << info.output;
  EXPECT_EQ(info.output.find("manifold = no"), std::string::npos) << info.output;
  std::size_t objects_seen = 0;
  for (std::size_t at = info.output.find("manifold = "); at != std::string::npos;
       at = info.output.find("manifold = ", at + 1))
    ++objects_seen;
  EXPECT_EQ(objects_seen, 1u) << "PrusaSlicer sees one object (it places each object by itself):\n" << info.output;

  const fs::path gcode = dir_ / "cubes.gcode";
  const Run slice =
      slicer("--export-gcode " + shell_quoted(file.string()) + " --output " + shell_quoted(gcode.string()));
  ASSERT_EQ(slice.code, 0) << slice.output;
  std::istringstream lines(test::read_text(gcode));
  double top = -1.0;
  std::size_t layers = 0;
  for (std::string line; std::getline(lines, line);)
    if (line.starts_with(";Z:")) {
      top = std::max(top, std::stod(line.substr(3)));
      ++layers;
    }
  ASSERT_GT(layers, 0u) << "no ;Z: layer markers in " << gcode;
  EXPECT_GE(top, 39.0) << "the high cube was moved down: the parts were not sliced as one object";
  EXPECT_LE(top, 40.0 + 1e-6);
}

// --- output sets -----------------------------------------------------------------------

class OutputSets : public TempDir {};

TEST_F(OutputSets, SubfolderFilesAppearOnCommit) {
  const fs::path out = dir_ / "out";
  const std::string stl = stl_binary(tetrahedron(), "x");
  {
    OutputSet set(out);
    ASSERT_TRUE(set.add("parts/x.stl", stl).has_value());
    ASSERT_TRUE(set.add("summary.json", "{}").has_value());
    EXPECT_FALSE(fs::exists(out / "parts" / "x.stl")) << "not before commit";
    ASSERT_TRUE(set.commit().has_value());
  }
  EXPECT_EQ(test::read_text(out / "parts" / "x.stl"), stl);
  EXPECT_EQ(test::read_text(out / "summary.json"), "{}");
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(out)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 2u) << "no temporary file is left";
}

TEST_F(OutputSets, NothingIsLeftWhenNotCommitted) {
  const fs::path out = dir_ / "out";
  {
    OutputSet set(out);
    ASSERT_TRUE(set.add("parts/deep/x.stl", "solid").has_value());
    ASSERT_TRUE(set.add("parts/y.stl", "solid").has_value());
    EXPECT_TRUE(fs::is_directory(out / "parts" / "deep"));
  }
  EXPECT_FALSE(fs::exists(out)) << "the folders the set created are removed too";
}

TEST_F(OutputSets, RollbackKeepsFoldersThatWereThereBefore) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out / "parts");
  std::ofstream(out / "parts" / "mine.txt") << "keep";
  {
    OutputSet set(out);
    ASSERT_TRUE(set.add("parts/x.stl", "a").has_value());
    ASSERT_TRUE(set.add("meshes/y.stl", "b").has_value());
  }
  EXPECT_EQ(test::read_text(out / "parts" / "mine.txt"), "keep");
  EXPECT_FALSE(fs::exists(out / "meshes"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(out)) ++entries;
  EXPECT_EQ(entries, 2u) << "only parts/ and parts/mine.txt";
}

TEST_F(OutputSets, NamesLeavingTheFolderAreRefused) {
  OutputSet set(dir_ / "out");
  for (const std::string name : {"../x.stl", "parts/../../x.stl", "/tmp/x.stl", "", "parts/"})
    EXPECT_FALSE(set.add(name, "a").has_value()) << name;
  EXPECT_FALSE(fs::exists(dir_ / "x.stl"));
}

}  // namespace
}  // namespace mechfab
