// Every example through the real CLI, its meshes through a real slicer: PrusaSlicer must
// find every object manifold and slice the assembly, with the parts at their heights.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../test_support.hpp"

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
    const Outcome info = slicer("--info " + q(stl));
    ASSERT_EQ(info.code, 0) << info.output;
    EXPECT_EQ(count(info.output, "manifold = yes"), 1) << name << "\n" << info.output;
  }
  EXPECT_GT(parts, 0);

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
  }
  EXPECT_GT(top_layer, highest - lowest - 0.5) << "the parts were not sliced at their own heights";
  EXPECT_LT(top_layer, highest - lowest + 0.5);
}

INSTANTIATE_TEST_SUITE_P(Examples, Slicer,
                         ::testing::Values("gear-pair.phn", "gear-train.phn", "erase.phn", "detach.phn", "wheel.phn",
                                           "three-leg.phn", "rack-slider.phn", "scissor.phn", "eagle.phn",
                                           "frogger.phn"),
                         [](const auto& param_info) { return test::example_test_name(param_info.param); });

}  // namespace
}  // namespace mechfab
