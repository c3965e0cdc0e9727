// Every stage dump reads back (issue 13, item 6): X_from_json(X_to_json(x)) dumps to the same text,
// on the examples' real stage outputs; and `build`'s own files, read back and dumped again,
// are byte-identical to what it wrote.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mechfab_support/built_support.hpp"
#include "mechfab/stage_io.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;

class StageDumps : public ::testing::TestWithParam<const char*> {};

TEST_P(StageDumps, ReadBackAndDumpTheSame) {
  const auto& s = test::example(GetParam());
  const std::string t = trajectory_to_json(s.trajectory);
  auto t2 = trajectory_from_json(t);
  ASSERT_TRUE(t2) << to_string(t2.error());
  EXPECT_EQ(t2->frames.size(), s.trajectory.frames.size());
  EXPECT_EQ(trajectory_to_json(*t2), t);

  const std::string o = observations_to_json(s.observations, s.scene);
  auto o2 = observations_from_json(o);
  ASSERT_TRUE(o2) << to_string(o2.error());
  EXPECT_EQ(o2->contacts, s.observations.contacts);
  EXPECT_EQ(o2->detachments, s.observations.detachments);
  EXPECT_EQ(observations_to_json(*o2, s.scene), o);

  const auto& b = test::built_example(GetParam(), test::Through::Layout);
  const std::string l = layout_to_json(b.layout.orientation, b.layout.layout);
  auto l2 = layout_from_json(l);
  ASSERT_TRUE(l2) << to_string(l2.error());
  EXPECT_EQ(l2->second.intervals, b.layout.layout.intervals);
  EXPECT_EQ(layout_to_json(l2->first, l2->second), l);
}

INSTANTIATE_TEST_SUITE_P(Examples, StageDumps,
                         ::testing::Values("gear-pair.phn", "erase.phn", "detach.phn", "wheel.phn", "four-bars.phn",
                                           "scissor.phn", "frogger.phn"),
                         [](const auto& p) { return test::example_test_name(p.param); });

// The solids: geometry.json and chassis.json read back to the same text, and the meshes made
// again from the slabs are the stages' own, vertex for vertex.
class SolidDumps : public ::testing::TestWithParam<const char*> {};

TEST_P(SolidDumps, ReadBackWithTheirMeshes) {
  const auto& b = test::built_example(GetParam(), test::Through::Chassis);
  const std::string g = geometry_to_json(b.geometry);
  auto g2 = geometry_from_json(g);
  ASSERT_TRUE(g2) << to_string(g2.error());
  EXPECT_EQ(geometry_to_json(*g2), g);
  ASSERT_EQ(g2->parts.size(), b.geometry.parts.size());
  for (std::size_t k = 0; k < b.geometry.parts.size(); ++k) {
    const PartSolid &a = b.geometry.parts[k], &r = g2->parts[k];
    EXPECT_EQ(r.node, a.node);
    EXPECT_EQ(r.slabs.size(), a.slabs.size()) << a.name;
    EXPECT_EQ(r.mesh.vertices, a.mesh.vertices) << a.name;
    EXPECT_EQ(r.mesh.triangles, a.mesh.triangles) << a.name;
    EXPECT_EQ(r.volume_mm3, a.volume_mm3) << a.name;
  }
  EXPECT_EQ(g2->joints.size(), b.geometry.joints.size());
  const std::string c = chassis_to_json(b.chassis);
  auto c2 = chassis_from_json(c);
  ASSERT_TRUE(c2) << to_string(c2.error());
  EXPECT_EQ(chassis_to_json(*c2), c);
  EXPECT_EQ(c2->present, b.chassis.present);
  EXPECT_EQ(c2->density, b.chassis.density);
  EXPECT_EQ(c2->axles.size(), b.chassis.axles.size());
  EXPECT_EQ(c2->mesh.vertices, b.chassis.mesh.vertices);
  EXPECT_EQ(c2->mesh.triangles, b.chassis.mesh.triangles);
}

INSTANTIATE_TEST_SUITE_P(Examples, SolidDumps, ::testing::Values("detach.phn", "wheel.phn"),
                         [](const auto& p) { return test::example_test_name(p.param); });

// What the examples may not hold: a fin, a split, a thickening, a drive, a motor mount,
// a tapered slab and an absent chassis's reason.
TEST(SolidDumps, EveryFieldReadsBack) {
  const Region square{{{0, 0}, {10, 0}, {10, 10}, {0, 10}}};
  const Region smaller{{{1, 1}, {9, 1}, {9, 9}, {1, 9}}};
  PartSolid p;
  p.node = 7;
  p.name = "P7";
  p.color = {0.25, 0.5, 0.75, 1.0};
  p.rest_mm = {12.5, -3.25, 0.125};
  p.lo = 1;
  p.hi = 2;
  p.slabs = {{2.4, 4.4, square, square}, {4.4, 5.4, square, smaller}};
  p.mesh = mesh_stack(p.slabs).value();
  p.volume_mm3 = mesh_volume(p.mesh);
  p.closed_manifold = true;
  p.components = 1;
  p.min_wall_mm = 0.79;
  p.has_fins = true;
  p.fin = smaller;
  p.fin_z0_mm = 3.0;
  p.fin_z1_mm = 3.8;
  p.absorbed_into = 9;
  p.split_by = {{11, 2.4, 4.4, 3, 17, true}};
  p.thickened = {{2.4, 4.4, 0.5, 0.3, 1.75}};
  p.problems = {"a wall thinner than 0.8 mm at z = 2.40..4.40 mm"};
  Geometry g;
  g.parts = {p, PartSolid{}};
  g.parts[1].node = 8;
  g.parts[1].name = "P8";
  g.joints = {{JointKind::LayeredHinge, 7, 8, {1.5, 2.5}, 0.0, 2.4, true}, {JointKind::Background, kChassisNode, 7, {3, 4}, 0, 9, false}};
  Drive d;
  d.part = 7;
  d.kind = DriveKind::Socket;
  d.world_mm = {5, 6};
  d.built = true;
  d.reason = "";
  d.shaft_z0_mm = 0.5;
  d.top_wall_z1_mm = 9.6;
  d.bearing_z1_mm = 13.6;
  d.head_z0_mm = 14.0;
  d.head_z1_mm = 25.5;
  d.head_radius_mm = 4.0;
  d.pin_mm = {1, 2};
  d.pin_radius_mm = 1.0;
  d.socket_depth_mm = 8.0;
  g.drives = {d};
  g.warnings = {"a warning"};
  g.sweeps_ms = 1.5;
  // The plan, every field set (GeometryPlan).
  PartPlan pp;
  pp.node = 7;
  pp.body = 42;
  pp.levels = {1, 2};
  pp.outline = square;
  pp.holes = {{{1.5, 2.5}, 1.4, 5.4, 2.9, 3.9}};
  pp.discs = {{{0.5, -0.5}, 0.0, 2.4, 2.5, 2.5}, {{0.5, -0.5}, 2.4, 3.4, 3.5, 2.5}};
  pp.fuses = {{2.0, 2.4, smaller}};
  pp.pockets = {{20.0, 29.0, smaller}};
  pp.fin = {{3.0, 3.8, smaller}};
  pp.cuts = {{8, 1.6, 4.8, false}, {9, 2.4, 4.4, true}};
  pp.bulges = {{kChassisNode, {3, 4}, 3.7, smaller}};
  pp.problems = {"its hinge with P8 has no axle"};
  g.plan.parts = {pp, PartPlan{}};
  g.plan.parts[1].node = 8;
  g.plan.joints = g.joints;
  g.plan.drives = g.drives;
  g.plan.warnings = {"a warning"};
  g.plan.pins = {{7, 8, {1.5, 2.5}, {-1.0, 0.25}}};
  g.plan.includes = {{7, 8}, {7, 9}};
  g.plan.gives_way = {{9, 7}};
  g.plan.contacts = {{7, 8}};
  g.plan.layered_pins_mm = {{1.5, 2.5}};
  const std::string gj = geometry_to_json(g);
  const auto g2 = geometry_from_json(gj).value();
  EXPECT_EQ(geometry_to_json(g2), gj);
  EXPECT_TRUE(g2.plan == g.plan);
  EXPECT_EQ(g2.plan.parts.front().cuts.back().exact, true);
  EXPECT_EQ(g2.plan.parts.front().bulges.front().partner, kChassisNode);
  EXPECT_EQ(g2.plan.parts.front().discs.back().r0_mm, 3.5);
  const PartSolid& r = g2.parts.front();
  EXPECT_EQ(r.slabs[1].top, smaller);
  EXPECT_EQ(r.slabs[0].top, square);
  EXPECT_EQ(r.mesh.triangles, p.mesh.triangles);
  EXPECT_EQ(r.fin, smaller);
  EXPECT_EQ(r.absorbed_into, 9);
  EXPECT_EQ(r.split_by.front().last_frame, 17);
  EXPECT_EQ(r.thickened.front().added_mm2, 1.75);
  EXPECT_EQ(g2.parts[1].absorbed_into, 0);
  EXPECT_FALSE(g2.parts[1].has_fins);
  EXPECT_TRUE(g2.parts[1].mesh.triangles.empty());
  EXPECT_EQ(g2.joints[1].owner, kChassisNode);
  EXPECT_EQ(g2.drives.front().kind, DriveKind::Socket);
  EXPECT_EQ(g2.drives.front().head_z1_mm, 25.5);

  Chassis c;
  c.present = false;
  c.absent_reason = "no part turns on the background";
  const std::string cj = chassis_to_json(c);
  EXPECT_EQ(chassis_to_json(chassis_from_json(cj).value()), cj);
  c.present = true;
  c.nx = 2;
  c.ny = 1;
  c.density = {0.25, 1.0};
  c.passive = {0, 1};
  c.mounts = {{7, {5, 6}, 9.6, 12.1, 17.6, square}};
  c.axles = {{7, {3, 4}, {1.5, -2.0}, {{0.0, 2.4}, {4.8, 9.6}}, {8}, true}};
  c.slabs = {{0.0, 2.0, square, square}};
  c.mesh = mesh_stack(c.slabs).value();
  const std::string cj2 = chassis_to_json(c);
  const auto c2 = chassis_from_json(cj2).value();
  EXPECT_EQ(chassis_to_json(c2), cj2);
  EXPECT_EQ(c2.mounts.front().shelf_z_mm, 12.1);
  EXPECT_EQ(c2.axles.front().crossed_by, std::vector<NodeId>{8});
  EXPECT_EQ(c2.mesh.triangles, c.mesh.triangles);
  // Not such a dump: BadInput, with the key.
  EXPECT_EQ(chassis_from_json(R"({"schema": "mechfab.chassis/1", "present": true})").error().code, ErrorCode::BadInput);
  c.density = {0.5};  // not nx * ny values
  EXPECT_EQ(chassis_from_json(chassis_to_json(c)).error().code, ErrorCode::BadInput);
}

TEST(StageDumps, NotADumpIsBadInput) {
  for (const char* text : {"", "{", "{\"schema\": \"mechfab.trajectory/1\"}", "[1, 2]"}) {
    EXPECT_EQ(trajectory_from_json(text).error().code, ErrorCode::BadInput) << text;
    EXPECT_EQ(observations_from_json(text).error().code, ErrorCode::BadInput) << text;
    EXPECT_EQ(layout_from_json(text).error().code, ErrorCode::BadInput) << text;
    EXPECT_EQ(geometry_from_json(text).error().code, ErrorCode::BadInput) << text;
    EXPECT_EQ(chassis_from_json(text).error().code, ErrorCode::BadInput) << text;
  }
  const std::string odd_loop = R"({"schema": "mechfab.geometry/1", "sweeps_ms": 0, "solids_ms": 0, "meshes_ms": 0,
    "warnings": [], "joints": [], "drives": [], "parts": [{"node": "P1", "name": "P1", "color": [1, 1, 1, 1],
    "rest_mm": [0, 0, 0], "levels": [0, 0], "volume_mm3": 0, "closed_manifold": true, "components": 1,
    "min_wall_mm": 0, "fin": null, "absorbed_into": null, "split_by": [], "thickened": [], "problems": [],
    "slabs": [{"z_mm": [0, 2], "bottom": [[0, 0, 1, 0, 1]]}]}]})";
  EXPECT_EQ(geometry_from_json(odd_loop).error().code, ErrorCode::BadInput);
  const std::string bad_name = R"({"schema": "mechfab.observations/1", "parts": ["Q5"]})";
  EXPECT_EQ(observations_from_json(bad_name).error().code, ErrorCode::BadInput);
}

// What `build` wrote regenerates byte for byte from its own reading.
TEST(StageDumps, TheBuildsFilesRegenerate) {
  const fs::path out = fs::temp_directory_path() / fmt::format("mechfab-dumps-{}", ::getpid());
  fs::remove_all(out);
  const std::string cmd = fmt::format("'{}' build '{}' -o '{}' --stop-after layout >/dev/null 2>&1", MECHFAB_CLI,
                                      (test::source_dir() / "examples" / "detach.phn").string(), out.string());
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string t = test::read_text(out / "trajectory.json"), o = test::read_text(out / "observations.json"),
                    l = test::read_text(out / "layout.json");
  const auto& s = test::example("detach.phn");
  EXPECT_EQ(trajectory_to_json(trajectory_from_json(t).value()), t);
  EXPECT_EQ(observations_to_json(observations_from_json(o).value(), s.scene), o);
  const auto lay = layout_from_json(l).value();
  EXPECT_EQ(layout_to_json(lay.first, lay.second), l);
  fs::remove_all(out);
}

// The same for the solids of a whole build.
TEST(StageDumps, TheBuildsSolidsRegenerate) {
  const fs::path out = fs::temp_directory_path() / fmt::format("mechfab-solids-{}", ::getpid());
  fs::remove_all(out);
  const std::string cmd = fmt::format("'{}' build '{}' -o '{}' >/dev/null 2>&1", MECHFAB_CLI,
                                      (test::source_dir() / "examples" / "detach.phn").string(), out.string());
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string g = test::read_text(out / "geometry.json"), c = test::read_text(out / "chassis.json");
  const auto geo = geometry_from_json(g);
  ASSERT_TRUE(geo) << to_string(geo.error());
  EXPECT_EQ(geometry_to_json(*geo), g);
  EXPECT_FALSE(geo->parts.empty());
  const auto ch = chassis_from_json(c);
  ASSERT_TRUE(ch) << to_string(ch.error());
  EXPECT_EQ(chassis_to_json(*ch), c);
  fs::remove_all(out);
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

// The centre of the node circle drawn for `name` in graph.svg (its label follows it).
std::pair<double, double> node_at(const std::string& svg, const std::string& name) {
  const auto label = svg.find(">" + name + "</text>");
  const auto circle = svg.rfind("<circle", label);
  double x = 0, y = 0;
  std::sscanf(svg.c_str() + svg.find("cx=\"", circle), "cx=\"%lf\" cy=\"%lf\"", &x, &y);
  return {x, y};
}

// Issue 18, item 4: graph.svg is laid out in rows, the chassis on top and each part a row
// below the lowest part that includes it; inclusions that follow from others are not drawn,
// so the arrows read as the inclusion tree.
TEST(GraphSvg, RowsFollowTheInclusionTree) {
  Observations obs;
  obs.parts = {5, 6, 7};
  obs.joints = {{kChassisNode, 5, 0}, {5, 6, 0}, {6, 7, 0}};
  Orientation o;
  o.nodes = {kChassisNode, 5, 6, 7};
  o.rules = {{RuleKind::Include, kChassisNode, 5, "t"}, {RuleKind::Include, 5, 6, "t"},
             {RuleKind::Include, kChassisNode, 6, "implied"}, {RuleKind::LayerHinge, 6, 7, "t"},
             {RuleKind::Interact, 5, 7, "t"}};
  Scene scene;
  const std::string svg = graph_to_svg(obs, scene, &o);
  const auto c = node_at(svg, "chassis"), p5 = node_at(svg, "P5"), p6 = node_at(svg, "P6"), p7 = node_at(svg, "P7");
  EXPECT_LT(c.second, p5.second);
  EXPECT_LT(p5.second, p6.second);
  EXPECT_DOUBLE_EQ(p5.second, p7.second) << "P7 is included by nothing: it sits on the first row under the chassis";
  std::size_t arrows = 0;
  for (auto k = svg.find("marker-end"); k != std::string::npos; k = svg.find("marker-end", k + 1)) ++arrows;
  EXPECT_EQ(arrows, 2u) << "chassis ⊃ P6 follows from chassis ⊃ P5 ⊃ P6";
  EXPECT_NE(svg.find(" Q"), std::string::npos) << "P5 and P7, of one row, are joined by an arc";
}

}  // namespace
}  // namespace mechfab
