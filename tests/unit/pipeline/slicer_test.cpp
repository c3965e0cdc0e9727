// Every example through the real CLI, its meshes through a real slicer: PrusaSlicer must
// find every object manifold and slice the assembly, with the parts at their heights.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <map>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mechfab_support/test_support.hpp"
#include "mechfab/print_estimate.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;

int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

std::string q(const fs::path& p) { return fmt::format("'{}'", p.string()); }

struct Outcome {
  int code = -1;
  std::string output;
};

Outcome sh(const std::string& cmd, const fs::path& log) {
  Outcome r;
  r.code = exit_code(std::system(fmt::format("{} >{} 2>&1", cmd, q(log)).c_str()));
  r.output = test::read_text(log);
  return r;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A binary STL as a reader sees it (independent of the writer): float32 corners, a vertex
// being its exact float32 coordinates. Counts the triangles that collapse or have a zero
// normal, and whether every directed edge appears once with its reverse once (a strict
// closed 2-manifold, with no repair).
struct StlCheck {
  std::size_t triangles = 0, degenerate = 0;
  bool strictly_closed = false;
};

StlCheck check_stl(const fs::path& p) {
  const std::string b = test::read_text(p);
  StlCheck out;
  if (b.size() < 84) return out;
  std::uint32_t n = 0;
  std::memcpy(&n, b.data() + 80, 4);
  if (b.size() < 84 + 50ull * n) return out;
  std::map<std::array<float, 3>, int> ids;
  std::map<std::pair<int, int>, int> directed;
  for (std::uint32_t t = 0; t < n; ++t) {
    std::array<std::array<float, 3>, 3> c;
    std::memcpy(c.data(), b.data() + 84 + 50ull * t + 12, 36);
    std::array<int, 3> v;
    for (int k = 0; k < 3; ++k) v[k] = ids.try_emplace(c[k], static_cast<int>(ids.size())).first->second;
    const float ux = c[1][0] - c[0][0], uy = c[1][1] - c[0][1], uz = c[1][2] - c[0][2];
    const float wx = c[2][0] - c[0][0], wy = c[2][1] - c[0][1], wz = c[2][2] - c[0][2];
    const bool zero = uy * wz - uz * wy == 0.0f && uz * wx - ux * wz == 0.0f && ux * wy - uy * wx == 0.0f;
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2] || zero) ++out.degenerate;
    for (int k = 0; k < 3; ++k) ++directed[{v[k], v[(k + 1) % 3]}];
  }
  out.triangles = n;
  out.strictly_closed = n > 0 && std::all_of(directed.begin(), directed.end(), [&](const auto& e) {
    const auto r = directed.find({e.first.second, e.first.first});
    return e.second == 1 && r != directed.end() && r->second == 1;
  });
  return out;
}

class Slicer : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("mechfab-slicer-{}-{}", GetParam(), ::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  Outcome slicer(const std::string& args) {
    return sh("prusa-slicer --datadir " + q(dir_ / "config") + " " + args, dir_ / "slicer.log");
  }
  fs::path dir_;
};

TEST_P(Slicer, ExampleMeshesAreManifoldAndSlice) {
  ASSERT_EQ(exit_code(std::system("command -v prusa-slicer >/dev/null 2>&1")), 0)
      << "prusa-slicer is required (scripts/test installs it: MECHFAB_TEST_PACKAGES in scripts/deps.sh)";
  const fs::path out = dir_ / "out";
  // Up to the chassis: what is printed (the verification has its own tests).
  const Outcome build = sh(fmt::format("'{}' build {} -o {} --stop-after chassis", MECHFAB_CLI,
                                       q(test::source_dir() / "examples" / GetParam()),
                                   q(out)),
                       dir_ / "build.log");
  ASSERT_EQ(build.code, 0) << build.output;
  const auto summary = nlohmann::json::parse(test::read_text(out / "summary.json"));
  int parts = 0;
  for (const auto& [name, g] : summary.at("geometry").at("parts").items()) {
    if (g.contains("absorbed_into")) continue;
    ++parts;
    const fs::path stl = out / "parts" / (name + ".stl");
    ASSERT_TRUE(fs::exists(stl)) << stl;
    // As written, before any repair: no degenerate triangle, every edge paired.
    const StlCheck f32 = check_stl(stl);
    EXPECT_GT(f32.triangles, 0u) << name;
    EXPECT_EQ(f32.degenerate, 0u) << name;
    EXPECT_TRUE(f32.strictly_closed) << name;
    const Outcome info = slicer("--info " + q(stl));
    ASSERT_EQ(info.code, 0) << info.output;
    EXPECT_EQ(count(info.output, "manifold = yes"), 1) << name << "\n" << info.output;
  }
  EXPECT_GT(parts, 0);

  // The assembly in one file: the parts placed, each corner rounded where it lands.
  EXPECT_EQ(check_stl(out / "mechanism.stl").degenerate, 0u) << "mechanism.stl";
  const Outcome info = slicer("--info " + q(out / "mechanism.3mf"));
  ASSERT_EQ(info.code, 0) << info.output;
  EXPECT_EQ(count(info.output, "manifold = yes"), 1) << info.output;
  EXPECT_EQ(count(info.output, "manifold = no"), 0) << info.output;

  const fs::path gcode = dir_ / "m.gcode";
  const Outcome slice = slicer("--export-gcode " + q(out / "mechanism.3mf") + " --output " + q(gcode));
  ASSERT_EQ(slice.code, 0) << slice.output;
  // The assembly keeps its height: the top layer is near the highest part's top.
  double top_layer = 0.0;
  std::istringstream lines(test::read_text(gcode));
  for (std::string line; std::getline(lines, line);)
    if (line.starts_with(";Z:")) top_layer = std::max(top_layer, std::stod(line.substr(3)));
  double lowest = 1e9, highest = 0.0;
  const double t = 2.0, s = 0.4;
  for (const auto& [name, g] : summary.at("geometry").at("parts").items()) {
    if (g.contains("absorbed_into")) continue;
    lowest = std::min(lowest, (t + s) * g.at("levels").at(0).get<int>());
    highest = std::max(highest, (t + s) * (g.at("levels").at(1).get<int>() + 1) - s);
  }
  if (summary.contains("chassis") && summary.at("chassis").at("present").get<bool>()) {
    lowest = std::min(lowest, (t + s) * summary.at("chassis").at("levels").at(0).get<int>());
    highest = std::max(highest, (t + s) * (summary.at("chassis").at("levels").at(1).get<int>() + 1) - s);
    EXPECT_TRUE(fs::exists(out / "parts" / "chassis.stl"));
    const StlCheck f32 = check_stl(out / "parts" / "chassis.stl");
    EXPECT_EQ(f32.degenerate, 0u) << "chassis";
    EXPECT_TRUE(f32.strictly_closed) << "chassis";
  }
  // A drive's knob (or socket hub) stands above the chassis' top wall.
  if (summary.at("geometry").contains("drives"))
    for (const auto& d : summary.at("geometry").at("drives"))
      if (d.at("built").get<bool>()) highest = std::max(highest, d.at("head_z_mm").at(1).get<double>());
  EXPECT_GT(top_layer, highest - lowest - 0.5) << "the parts were not sliced at their own heights";
  EXPECT_LT(top_layer, highest - lowest + 0.5);
}

INSTANTIATE_TEST_SUITE_P(Examples, Slicer,
                         ::testing::Values("gear-pair.phn", "gear-train.phn", "erase.phn", "detach.phn", "wheel.phn",
                                           "three-leg.phn", "rack-slider.phn", "scissor.phn", "eagle.phn",
                                           "frogger.phn"),
                         [](const auto& param_info) { return test::example_test_name(param_info.param); });

// PrusaSlicer's paths differ slightly from run to run on one file (its threads); its
// filament total moved by less than 0.1 % over repeated slices of the examples.
constexpr double kSlicerRunToRunFilament = 0.001;

// Issue 18, item 1: with --estimate-print, the report says what PrusaSlicer estimates for
// mechanism.3mf, as slicing that file by hand does; without PrusaSlicer on the PATH it
// says so and the build still ends well; without the flag nothing is sliced.
TEST(PrintEstimate, TheReportSaysWhatPrusaSlicerEstimates) {
  ASSERT_EQ(exit_code(std::system("command -v prusa-slicer >/dev/null 2>&1")), 0)
      << "prusa-slicer is required (scripts/test installs it: MECHFAB_TEST_PACKAGES in scripts/deps.sh)";
  const fs::path dir = fs::temp_directory_path() / fmt::format("mechfab-estimate-{}", ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scene = q(test::source_dir() / "examples" / "erase.phn");
  const Outcome build = sh(fmt::format("'{}' build {} -o {} --estimate-print", MECHFAB_CLI, scene, q(dir / "out")),
                           dir / "build.log");
  ASSERT_EQ(build.code, 0) << build.output;
  const auto summary = nlohmann::json::parse(test::read_text(dir / "out" / "summary.json"));
  ASSERT_TRUE(summary.contains("print_estimate")) << summary.dump(1);
  const auto& e = summary.at("print_estimate");
  EXPECT_EQ(e.at("slicer").get<std::string>().rfind("PrusaSlicer ", 0), 0u) << e.dump();
  EXPECT_GT(e.at("print_time_s").get<double>(), 60.0);
  EXPECT_GT(e.at("filament_mm").get<double>(), 100.0);
  EXPECT_NEAR(e.at("filament_g_pla").get<double>(), 1.24 * e.at("filament_cm3").get<double>(), 1e-9);
  // In place, with the supports PrusaSlicer generates (issue 19, item 3).
  EXPECT_NE(e.at("profile").get<std::string>().find("with the supports"), std::string::npos) << e.dump();
  // The same file sliced by hand, with supports, gives the same time and support.
  const fs::path gcode = dir / "m.gcode";
  const Outcome slice =
      sh(fmt::format("prusa-slicer --datadir {} --export-gcode {} --support-material --output {}", q(dir / "config"),
                     q(dir / "out" / "mechanism.3mf"), q(gcode)),
         dir / "slicer.log");
  ASSERT_EQ(slice.code, 0) << slice.output;
  const std::string g = test::read_text(gcode);
  double support_mm = 0.0, all_mm = 0.0;
  for (const auto& [role, mm] : filament_by_role_mm(g)) {
    all_mm += mm;
    if (role.starts_with("Support material")) support_mm += mm;
  }
  // The roles account for the slicer's own total (its figure is rounded to 0.01 mm).
  EXPECT_NEAR(all_mm, e.at("filament_mm").get<double>(), 0.01 + kSlicerRunToRunFilament * all_mm);
  EXPECT_NEAR(support_mm, e.at("support_filament_mm").get<double>(), 0.01 + kSlicerRunToRunFilament * support_mm);
  EXPECT_GE(e.at("support_cm3").get<double>(), 0.0);
  const std::string key = "; estimated printing time (normal mode) = ";
  const std::size_t at = g.rfind(key);
  ASSERT_NE(at, std::string::npos);
  const auto by_hand = parse_slicer_time(g.substr(at + key.size(), g.find('\n', at) - at - key.size()));
  ASSERT_TRUE(by_hand.has_value());
  // PrusaSlicer's estimate differs by a few seconds from run to run on one file (its
  // threads): 5199 s against 5202 s for this one. 1 % is the run-to-run tolerance.
  constexpr double kSlicerRunToRun = 0.01;
  EXPECT_NEAR(*by_hand, e.at("print_time_s").get<double>(), kSlicerRunToRun * *by_hand);
  const std::string html = test::read_text(dir / "out" / "report.html");
  EXPECT_NE(html.find("id=\"print-estimate\""), std::string::npos);
  EXPECT_NE(html.find("of printing and"), std::string::npos);
  EXPECT_NE(html.find(e.at("support_cm3").get<double>() > 0.0 ? "of them to break out" : "it finds none"),
            std::string::npos);

  // No PrusaSlicer on the PATH: said in the summary and the report, and the build ends well.
  const Outcome none = sh(fmt::format("env PATH=/nonexistent '{}' build {} -o {} --estimate-print", MECHFAB_CLI, scene,
                                      q(dir / "none")),
                          dir / "none.log");
  ASSERT_EQ(none.code, 0) << none.output;
  const auto s2 = nlohmann::json::parse(test::read_text(dir / "none" / "summary.json"));
  EXPECT_NE(s2.at("print_estimate").at("skipped").get<std::string>().find("not installed"), std::string::npos);
  EXPECT_NE(test::read_text(dir / "none" / "report.html").find("PrusaSlicer is not installed"), std::string::npos);
  // Without the flag: nothing sliced, no key.
  const Outcome plain = sh(fmt::format("'{}' build {} -o {}", MECHFAB_CLI, scene, q(dir / "plain")), dir / "plain.log");
  ASSERT_EQ(plain.code, 0) << plain.output;
  EXPECT_FALSE(nlohmann::json::parse(test::read_text(dir / "plain" / "summary.json")).contains("print_estimate"));
  fs::remove_all(dir);
}

// The filament of each extrusion role, from the moves: absolute and relative extrusion,
// G92 resets, and moves of the extruder alone (retract, unretract) left out.
TEST(PrintEstimate, CountsTheFilamentOfEachRole) {
  const std::string gcode =
      "M82 ; absolute\n"
      "G92 E0\n"
      "G1 X1 Y1 E0.5 ; prime line before any role\n"
      ";TYPE:Perimeter\n"
      "G1 X2 Y1 E1.5\n"
      "G1 E-0.8 F2400 ; retract\n"
      "G1 X9 Y9 F9000\n"
      ";TYPE:Support material\n"
      "G1 E1.5 ; unretract\n"
      "G1 X3 Y1 E4.0\n"
      "G92 E0\n"
      "G1 Y2 E0.25\n"
      ";TYPE:Support material interface\n"
      "M83 ; relative\n"
      "G1 X4 Y2 E0.75\n"
      "G1 E-0.8\n"
      "G1 X5 E1.0 ; comment E9\n";
  const auto by = filament_by_role_mm(gcode);
  ASSERT_EQ(by.size(), 4u);
  EXPECT_DOUBLE_EQ(by.at(""), 0.5);
  EXPECT_DOUBLE_EQ(by.at("Perimeter"), 1.0);
  EXPECT_DOUBLE_EQ(by.at("Support material"), 2.5 + 0.25);
  EXPECT_DOUBLE_EQ(by.at("Support material interface"), 1.75);
}

TEST(PrintEstimate, ReadsPrusaSlicersTimes) {
  EXPECT_EQ(parse_slicer_time("5h 1m 43s"), 5 * 3600.0 + 60.0 + 43.0);
  EXPECT_EQ(parse_slicer_time("1d 2h 0m 5s"), 86400.0 + 7200.0 + 5.0);
  EXPECT_EQ(parse_slicer_time("43s"), 43.0);
  EXPECT_FALSE(parse_slicer_time("").has_value());
  EXPECT_FALSE(parse_slicer_time("5x").has_value());
  EXPECT_FALSE(parse_slicer_time("h").has_value());
}

}  // namespace
}  // namespace mechfab
