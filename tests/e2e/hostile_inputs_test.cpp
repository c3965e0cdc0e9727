// Hostile inputs end to end through the real `mechfab build` binary (issue 8, robustness):
// each must end with a clear message and the right exit code, within a time bound, and
// leave no partial output. The scenes are generated into a temporary folder by the tests.
//
// "No partial output" (docs/ARCHITECTURE.md, "Failures and outputs"):
// - exit 1, 2, 4, 5 (bad input, bad usage, internal error, time limit): no file at all; the
//   output folder is removed again when the build created it, a folder that existed keeps
//   exactly what it held;
// - exit 3 (read but not fabricable at stage X): summary.json (status not_fabricable, the
//   reason) and the diagnostic files of the stages that ran (scene.json, trajectory.json, ...),
//   never a mesh — except after a failed verification, where the meshes of the checked solids
//   are written for inspection;
// - never a temporary ".partial" file.
//
// Time bounds are generous (CI machines are noisy) and multiplied by 10 under ASan, 4 in
// other unoptimised builds, or by MECHFAB_TIME_SCALE when set; every run is also wrapped in
// timeout(1) so a hang fails the test instead of blocking it (ctest's TIMEOUT is the last net).
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mechfab_support/test_support.hpp"
#include "scenes/test_scenes.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;

double time_scale() {
  if (const char* s = std::getenv("MECHFAB_TIME_SCALE")) {
    const double v = std::atof(s);
    if (v > 0) return v;
  }
#if defined(__SANITIZE_ADDRESS__)
  return 10.0;
#elif !defined(NDEBUG)
  return 4.0;
#else
  return 1.0;
#endif
}

struct BuildRun {
  int code = -1;
  std::string out, err;
  double seconds = 0;
};

// The scenes, as Thyme text: the scene library's (tools/scenes/test_scenes.hpp).
using scenes::test_scenes::big_polygon_scene;
using scenes::test_scenes::falling_scene;
using scenes::test_scenes::many_parts_scene;
using scenes::test_scenes::pendulum_scene;
using scenes::test_scenes::whip_scene;

class Hostile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / fmt::format("mechfab-e2e-{}-{}", info->name(), ::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }

  // `mechfab build SCENE -o OUT ARGS`, killed by timeout(1) after `hang_s` (scaled).
  BuildRun build(const fs::path& scene, const fs::path& out, const std::string& args, double hang_s = 900) {
    const fs::path so = dir_ / "stdout.txt", se = dir_ / "stderr.txt";
    const std::string cmd = fmt::format("timeout -k 10 {:.0f} '{}' build '{}' -o '{}' {} >'{}' 2>'{}'", hang_s * time_scale(),
                                        MECHFAB_CLI, scene.string(), out.string(), args, so.string(), se.string());
    const auto t0 = std::chrono::steady_clock::now();
    const int status = std::system(cmd.c_str());
    BuildRun r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = test::read_text(so);
    r.err = test::read_text(se);
    return r;
  }

  static bool has_mesh(const fs::path& out) {
    return fs::exists(out / "mechanism.3mf") || fs::exists(out / "mechanism.stl") || fs::exists(out / "parts");
  }
  static bool has_partial(const fs::path& out) {
    std::error_code ec;
    if (!fs::exists(out, ec)) return false;
    for (const auto& e : fs::recursive_directory_iterator(out, ec))
      if (e.path().filename().string().find(".partial") != std::string::npos) return true;
    return false;
  }
  // Exit 3: the summary says why, nothing printable was written.
  static void expect_not_fabricable(const fs::path& out, const BuildRun& r) {
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("mechfab: "), std::string::npos) << r.err;
    ASSERT_TRUE(fs::exists(out / "summary.json")) << r.err;
    const auto summary = nlohmann::json::parse(test::read_text(out / "summary.json"));
    EXPECT_EQ(summary.at("status"), "not_fabricable");
    EXPECT_FALSE(summary.at("not_fabricable").get<std::string>().empty());
    bool verify_failed = false;
    for (const auto& s : summary.at("stages")) verify_failed |= s.at("name") == "verify" && s.at("status") == "failed";
    if (!verify_failed) {
      EXPECT_FALSE(has_mesh(out)) << "a mesh was written for a mechanism that cannot be fabricated";
    }
    EXPECT_FALSE(has_partial(out));
  }
  // Exit 1, 2, 4, 5: no file at all.
  static void expect_nothing_written(const fs::path& out) {
    EXPECT_FALSE(fs::exists(out)) << "the failed build left " << out;
  }

  double bound(double seconds) const { return seconds * time_scale(); }

  fs::path dir_;
};

// A part that nothing holds falls away: the runaway is caught at its first step out of the
// scene (exit 3, file:line of the geom), not simulated for --max-time-s.
TEST_F(Hostile, PartLeavingTheSceneIsCaught) {
  const fs::path scene = write("fall.phn", falling_scene()), out = dir_ / "out";
  const BuildRun r = build(scene, out, "--max-time-s 60");
  expect_not_fabricable(out, r);
  EXPECT_NE(r.err.find("fall.phn:3:1: the simulation exploded at t = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("geom 2 left the scene"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "trajectory.json"));
  EXPECT_LT(r.seconds, bound(30)) << r.err;
}

// Extreme speeds, torques and densities: the frame cap ends the simulation with a warning,
// the rest of the build ends cleanly (done, or not fabricable with its reason).
TEST_F(Hostile, HugeVelocitiesAndDensitiesEndCleanly) {
  const fs::path scene = write("whip.phn", whip_scene()), out = dir_ / "out";
  const BuildRun r = build(scene, out, "--max-time-s 5");
  EXPECT_TRUE(r.code == 0 || r.code == 3) << r.code << ": " << r.err;
  EXPECT_NE(r.err.find("warning: stopped at t = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frames (the motion is too fast or too long for --sample-mm)"), std::string::npos) << r.err;
  if (r.code == 3) expect_not_fabricable(out, r);
  const auto summary = nlohmann::json::parse(test::read_text(out / "summary.json"));
  EXPECT_EQ(summary.at("simulation").at("stop_reason"), "max_frames");
  EXPECT_FALSE(has_partial(out));
  EXPECT_LT(r.seconds, bound(60)) << r.err;
}

// No period: the simulation ends at --max-time-s, says so, and the build goes on with the
// motion recorded so far.
TEST_F(Hostile, MechanismThatNeverRepeatsEndsAtMaxTime) {
  const fs::path scene = write("pendulum.phn", pendulum_scene()), out = dir_ / "out";
  const BuildRun r = build(scene, out, "--max-time-s 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: no period found: the motion did not repeat within --max-time-s = 2 s"), std::string::npos)
      << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(out / "summary.json"));
  EXPECT_EQ(summary.at("simulation").at("stop_reason"), "max_time");
  EXPECT_FALSE(summary.at("simulation").at("period_found").get<bool>());
  EXPECT_NEAR(summary.at("simulation").at("duration_s").get<double>(), 2.0, 0.01);
  EXPECT_TRUE(fs::exists(out / "mechanism.3mf"));
  EXPECT_FALSE(has_partial(out));
  EXPECT_LT(r.seconds, bound(60)) << r.err;
}

TEST_F(Hostile, TenThousandVertexPolygonBuilds) {
  const fs::path scene = write("bigpoly.phn", big_polygon_scene()), out = dir_ / "out";
  const BuildRun r = build(scene, out, "");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(out / "summary.json"));
  EXPECT_EQ(summary.at("status"), "done");
  EXPECT_TRUE(summary.at("geometry").at("parts").at("P2").at("closed_manifold").get<bool>());
  EXPECT_TRUE(fs::exists(out / "parts" / "P2.stl"));
  EXPECT_FALSE(has_partial(out));
  EXPECT_LT(r.seconds, bound(90)) << r.err;
}

// 1000 parts: read and simulated quickly; the whole build bounded by --time-limit-s ends
// within it (plus the longest stretch between two checks of the clock) either done, not
// fabricable with its reason, or interrupted with the stage named. Frames every 1 mm: at 0.2 mm trajectory.json alone is 0.5 GB.
TEST_F(Hostile, ThousandPartScene) {
  const fs::path scene = write("many.phn", many_parts_scene(1000));
  BuildRun r = build(scene, dir_ / "sim", "--sample-mm 1 --stop-after simulate");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(dir_ / "sim" / "summary.json"));
  EXPECT_EQ(summary.at("scene").at("parts"), 1000);
  EXPECT_GT(summary.at("simulation").at("frames").get<int>(), 1);
  EXPECT_LT(r.seconds, bound(30)) << r.err;

  const fs::path out = dir_ / "out";
  r = build(scene, out, "--sample-mm 1 --time-limit-s 15");
  if (r.code == 5) {
    EXPECT_TRUE(std::regex_search(r.err, std::regex("many\\.phn: the time limit \\(--time-limit-s 15\\) ran out during "
                                                    "the (read|simulate|analyze|layout|geometry|chassis|verify|export) "
                                                    "stage, after [0-9.]+ s")))
        << r.err;
    expect_nothing_written(out);
  } else if (r.code == 3) {
    expect_not_fabricable(out, r);
  } else {
    EXPECT_EQ(r.code, 0) << r.err;
  }
  EXPECT_LT(r.seconds, 15 + bound(60)) << r.err;
}

// Figure 6: no layout exists; exit 3 with the conflicting rules, no mesh.
TEST_F(Hostile, InfeasibleLayoutExplainsItself) {
  const fs::path out = dir_ / "out";
  const BuildRun r = build(test::source_dir() / "examples" / "four-bars.phn", out, "");
  expect_not_fabricable(out, r);
  EXPECT_NE(r.err.find("no layout exists: these rules cannot hold together:"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(out / "summary.json"));
  EXPECT_EQ(summary.at("layout").at("status"), "infeasible");
  EXPECT_FALSE(summary.at("layout").at("conflict").empty());
  EXPECT_LT(r.seconds, bound(60)) << r.err;
}

// The depth solver's own limit, too short for 200 parts to find any layout: exit 5, the
// option to raise named, nothing written.
TEST_F(Hostile, SolverTimeLimitWithoutAnswer) {
  const fs::path scene = write("many200.phn", many_parts_scene(200)), out = dir_ / "out";
  const BuildRun r = build(scene, out, "--solver-time-s 0.01");
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_NE(r.err.find("many200.phn: the depth solver found no answer within its time limit (--solver-time-s 0.01); "
                       "raise --solver-time-s"),
            std::string::npos)
      << r.err;
  expect_nothing_written(out);
  EXPECT_LT(r.seconds, bound(60)) << r.err;
}

// --time-limit-s: the build stops at the next check after the limit, names the stage it
// interrupted, exits 5 and writes nothing (a folder that existed keeps what it held).
TEST_F(Hostile, BuildTimeLimit) {
  const fs::path scene = write("bigpoly.phn", big_polygon_scene());
  const std::regex stage("bigpoly\\.phn: the time limit \\(--time-limit-s [0-9.]+\\) ran out during the "
                         "(read|simulate|analyze|layout|geometry|chassis|verify|export) stage, after [0-9.]+ s");
  for (const double limit : {0.02, 1.0}) {
    SCOPED_TRACE(limit);
    const fs::path out = dir_ / fmt::format("out-{}", limit);
    const BuildRun r = build(scene, out, fmt::format("--time-limit-s {}", limit));
    EXPECT_EQ(r.code, 5) << r.err;
    EXPECT_TRUE(std::regex_search(r.err, stage)) << r.err;
    EXPECT_NE(r.err.find("nothing was written"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
    expect_nothing_written(out);
    EXPECT_LT(r.seconds, limit + bound(20)) << r.err;
  }
  // Into a folder that already holds something: it keeps exactly that.
  const fs::path out = dir_ / "existing";
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "mine";
  const BuildRun r = build(scene, out, "--time-limit-s 0.5");
  EXPECT_EQ(r.code, 5) << r.err;
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(out)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"keep.txt"});
  // The option is checked like the others.
  EXPECT_EQ(build(scene, dir_ / "bad", "--time-limit-s -1").code, 2);
  expect_nothing_written(dir_ / "bad");
}

// A limit inside the analysis, the geometry or the chassis ends soon after it: see
// tests/unit/pipeline/deadline_test.cpp (deterministic, at the stage level).

}  // namespace
}  // namespace mechfab
