// The CLI contract, end to end through the real binary: verbs, exit codes, outputs.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mechfab_support/test_support.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("mechfab-cli-") + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, std::string_view bytes) {
    std::ofstream(dir_ / name, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return dir_ / name;
  }

  CliRun run(const std::string& args) {
    const std::string out = (dir_ / "stdout.txt").string(), err = (dir_ / "stderr.txt").string();
    const std::string cmd = fmt::format("'{}' {} >'{}' 2>'{}'", MECHFAB_CLI, args, out, err);
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = test::read_text(out);
    r.err = test::read_text(err);
    return r;
  }

  static std::string q(const fs::path& p) { return fmt::format("'{}'", p.string()); }

  fs::path dir_;
};

TEST_F(Cli, BuildWritesTheSummaryContract) {
  const fs::path out = dir_ / "out";
  const CliRun r = run("build " + q(test::source_dir() / "examples" / "gear-pair.phn") + " -o " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  // One line per stage on stderr, in order, as each ends.
  std::size_t at = 0;
  for (const char* stage : {"read", "simulate", "analyze", "layout", "geometry", "chassis", "verify"}) {
    const auto next = r.err.find(fmt::format("  {:<9} done (", stage), at);
    ASSERT_NE(next, std::string::npos) << stage << "\n" << r.err;
    at = next;
  }
  const auto summary = nlohmann::json::parse(test::read_text(out / "summary.json"));
  EXPECT_EQ(summary.at("schema"), "mechfab.summary/1");
  EXPECT_EQ(summary.at("input").at("format"), "phn");
  for (const char* key : {"parts", "hinges", "fixjoints", "motors", "bodies", "excluded", "scale_mm_per_m", "size_mm",
                          "warnings"})
    EXPECT_TRUE(summary.at("scene").contains(key)) << key;
  EXPECT_EQ(summary.at("scene").at("parts"), 2);
  EXPECT_EQ(summary.at("scene").at("motors"), 1);
  EXPECT_TRUE(summary.contains("outputs"));
  EXPECT_TRUE(summary.at("timings_ms").contains("read"));
  EXPECT_TRUE(summary.at("timings_ms").contains("total"));
  for (const char* key : {"frames", "duration_s", "period_found"}) EXPECT_TRUE(summary.at("simulation").contains(key)) << key;
  EXPECT_TRUE(summary.at("simulation").at("period_found").get<bool>());
  for (const char* key : {"joints", "overlaps", "contacts", "erasures", "detachments", "free_assemblies"})
    EXPECT_TRUE(summary.at("observations").contains(key)) << key;
  EXPECT_EQ(summary.at("observations").at("joints"), 2);
  EXPECT_EQ(summary.at("observations").at("contacts"), 1);
  for (const char* key : {"status", "inclusions", "layerings", "levels", "total_thickness", "hinges_total",
                          "hinges_supported_both_sides", "intervals", "conflict"})
    EXPECT_TRUE(summary.at("layout").contains(key)) << key;
  EXPECT_EQ(summary.at("layout").at("status"), "optimal");
  EXPECT_EQ(summary.at("layout").at("hinges_supported_both_sides"), 2);
  EXPECT_EQ(summary.at("stages").at(1).at("name"), "simulate");
  EXPECT_EQ(summary.at("stages").at(1).at("status"), "done");
  EXPECT_EQ(summary.at("stages").at(4).at("name"), "geometry");
  EXPECT_EQ(summary.at("stages").at(4).at("status"), "done");
  for (const char* part : {"P5", "P6"}) {
    const auto& g = summary.at("geometry").at("parts").at(part);
    EXPECT_GT(g.at("volume_mm3").get<double>(), 0.0) << part;
    EXPECT_TRUE(g.at("closed_manifold").get<bool>()) << part;
    EXPECT_EQ(g.at("components"), 1) << part;
    EXPECT_TRUE(fs::exists(out / "parts" / (std::string(part) + ".stl"))) << part;
  }
  EXPECT_EQ(summary.at("stages").at(5).at("name"), "chassis");
  EXPECT_EQ(summary.at("stages").at(5).at("status"), "done");
  for (const char* key : {"present", "area_fraction", "connected"}) EXPECT_TRUE(summary.at("chassis").contains(key)) << key;
  EXPECT_TRUE(summary.at("chassis").at("present").get<bool>());
  EXPECT_TRUE(summary.at("chassis").at("connected").get<bool>());
  EXPECT_EQ(summary.at("stages").at(6).at("name"), "verify");
  EXPECT_EQ(summary.at("stages").at(6).at("status"), "done");
  EXPECT_TRUE(summary.at("verification").at("ok").get<bool>());
  EXPECT_EQ(summary.at("verification").at("collisions"), 0);
  // The contract keys stay; the checks of issue 13 add theirs.
  for (const char* key : {"ok", "collisions", "lost_contacts", "bad_hinges", "min_clearance_mm", "min_depth_gap_mm",
                          "footprint_mm", "fits_bed", "pairs", "contacts", "hinges", "failures", "clearance_deficits",
                          "bodies_in_pieces", "max_hinge_drift_mm", "unheld_axles", "mesh_check_frames",
                          "mesh_check_disagreements", "thinnest_feature_mm", "thin_features", "features"})
    EXPECT_TRUE(summary.at("verification").contains(key)) << key;
  EXPECT_EQ(summary.at("verification").at("thin_features"), 0);
  EXPECT_GE(summary.at("verification").at("thinnest_feature_mm").get<double>(), 0.8 - 0.05);
  EXPECT_EQ(summary.at("verification").at("clearance_deficits"), 0);
  EXPECT_EQ(summary.at("verification").at("bodies_in_pieces"), 0);
  const auto& gap = summary.at("verification").at("min_depth_gap_mm");
  EXPECT_TRUE(gap.is_null() || gap.get<double>() >= 0.4 - 1e-6) << "a figure only when solids are stacked";
  EXPECT_TRUE(summary.at("observations").contains("near_passes"));
  for (const char* key : {"orient", "solve"}) EXPECT_TRUE(summary.at("timings_ms").contains(key)) << key;
  EXPECT_EQ(summary.at("status"), "done");
  for (const char* f : {"trajectory.json", "observations.json", "graph.svg", "layout.json", "depth.svg", "scene.json",
                        "geometry.json", "chassis.json", "mechanism.3mf", "mechanism.stl"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  for (const auto& f : summary.at("outputs")) EXPECT_TRUE(fs::exists(out / f.get<std::string>())) << f;
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

TEST_F(Cli, AnUnknownVerbIsAUsageErrorThatNamesIt) {
  for (const char* args : {"print", "print --help", "bulid x.phn -o out"}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find(fmt::format("unknown verb '{}'", std::string(args).substr(0, std::string(args).find(' ')))),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("inspect, build, convert, serve"), std::string::npos) << r.err;
  }
  EXPECT_EQ(run("--help").code, 0);
  EXPECT_EQ(run("build --help").code, 0);
  EXPECT_EQ(run("serve --help").code, 0);
}

// Issue 18, item 6: --quiet prints nothing for a print, and only the reason for a refusal.
TEST_F(Cli, QuietPrintsOnlyTheReasonOfARefusal) {
  CliRun r = run("build " + q(test::source_dir() / "examples" / "erase.phn") + " -o " + q(dir_ / "a") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(fs::exists(dir_ / "a" / "mechanism.3mf"));
  r = run("build " + q(test::source_dir() / "examples" / "four-bars.phn") + " -o " + q(dir_ / "b") + " -q");
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("mechfab: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("no layout exists"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("  read"), std::string::npos) << "no stage lines";
}

TEST_F(Cli, StopAfterReadRunsOnlyRead) {
  const fs::path out = dir_ / "out";
  const CliRun r = run("build " + q(test::source_dir() / "examples" / "gear-pair.phn") + " -o " + q(out) +
                    " --stop-after read");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(out / "summary.json"));
  EXPECT_EQ(summary.at("stages").size(), 1u);
  EXPECT_EQ(summary.at("status"), "done");
}

TEST_F(Cli, InspectJsonHasInputAndScene) {
  const CliRun r = run("inspect --json " + q(test::shared_dir() / "scenes/algodoo/phun-js-box2d/gears.phz"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc.at("input").at("format"), "phz");
  EXPECT_EQ(doc.at("scene").at("hinges"), 5);
  EXPECT_GT(doc.at("scene").at("scale_mm_per_m").get<double>(), 0.0);
}

TEST_F(Cli, SidecarExclusionsAndCommandLineExclusions) {
  CliRun r = run("inspect --json " + q(test::source_dir() / "examples" / "scissor.phn"));
  ASSERT_EQ(r.code, 0) << r.err;
  const int excluded = nlohmann::json::parse(r.out).at("scene").at("excluded");
  EXPECT_GE(excluded, 1);
  r = run("inspect --json --no-settings " + q(test::source_dir() / "examples" / "scissor.phn"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("scene").at("excluded"), 0);
  const fs::path scene = write("s.phn",
                               "Scene.addBox { geomID := 1; body := 1; pos := [0, 0]; size := [1, 1]; color := [1, 0, 1, 1] };\n"
                               "Scene.addBox { geomID := 2; body := 2; pos := [2, 0]; size := [1, 1] };");
  r = run("inspect --json --exclude '#ff00ff' " + q(scene));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("scene").at("excluded"), 1);
  r = run("inspect --exclude 77 " + q(scene));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("77"), std::string::npos);
  r = run("inspect --exclude abc " + q(scene));
  EXPECT_EQ(r.code, 2);
}

TEST_F(Cli, ConvertRoundTripsThroughJsonPhnAndPhz) {
  const fs::path src = test::shared_dir() / "scenes/algodoo/algodoo-stuff/Scissor_Mechanism.phz";
  ASSERT_EQ(run("convert " + q(src) + " " + q(dir_ / "a.json")).code, 0);
  ASSERT_EQ(run("convert " + q(dir_ / "a.json") + " " + q(dir_ / "b.phn")).code, 0);
  ASSERT_EQ(run("convert " + q(dir_ / "b.phn") + " " + q(dir_ / "c.phz")).code, 0);
  ASSERT_EQ(run("convert " + q(dir_ / "c.phz") + " " + q(dir_ / "d.json")).code, 0);
  auto a = nlohmann::json::parse(test::read_text(dir_ / "a.json"));
  auto d = nlohmann::json::parse(test::read_text(dir_ / "d.json"));
  a.erase("unsupported");  // counts of springs and scripts do not travel through .phn
  d.erase("unsupported");
  EXPECT_EQ(a, d);
}

TEST_F(Cli, NothingToFabricateExitsThreeWithASummary) {
  const fs::path scene = write("bg.phn", "Scene.addBox { geomID := 1; body := 0; glued := true; pos := [0, 0]; size := [1, 1] };");
  const CliRun r = run("build " + q(scene) + " -o " + q(dir_ / "out"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("nothing to fabricate"), std::string::npos);
  const auto summary = nlohmann::json::parse(test::read_text(dir_ / "out" / "summary.json"));
  EXPECT_EQ(summary.at("status"), "not_fabricable");
}

// A bar hinged above a motor disc, drawn 0.05 m into it: the scene settles as Algodoo's
// does (the bar swings out) and the motion starts from there, with a warning.
TEST_F(Cli, AnOverlapAtRestSettlesAndIsNamed) {
  const fs::path scene = write("settle.phn",
      "Sim -> { gravitySwitch = false };\n"
      "Scene.addCircle { geomID := 1; body := 1; pos := [0, 0]; radius := 1 };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0]; motor := true; motorSpeed := 1 };\n"
      "Scene.addBox { geomID := 2; body := 2; pos := [1.05, 1]; size := [0.2, 2.2] };\n"
      "Scene.addHinge { geom0 := 2; geom1 := 0; geom0pos := [0, 1]; geom1pos := [1.05, 2] };\n");
  const CliRun r = run("build " + q(scene) + " -o " + q(dir_ / "out"));
  EXPECT_NE(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("geoms 1 and 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("settled"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(dir_ / "out" / "summary.json"));
  ASSERT_EQ(summary.at("rest_overlaps").size(), 1u);
  EXPECT_EQ(summary.at("rest_overlaps").at(0).at("geoms"), nlohmann::json::array({1, 2}));
  EXPECT_FALSE(summary.at("rest_overlaps").at(0).at("stays").get<bool>());
  ASSERT_EQ(summary.at("simulation").at("settled").size(), 1u);
  EXPECT_EQ(summary.at("simulation").at("settled").at(0).at("geom"), 2);
  EXPECT_GT(summary.at("simulation").at("settled").at(0).at("moved_mm").get<double>(), 0.5);
}

// Two discs on fixed axles drawn into each other cannot come apart: exit 3 naming them, and
// the report draws the overlap.
TEST_F(Cli, AnOverlapThatStaysIsRefusedAndDrawn) {
  const fs::path scene = write("stay.phn",
      "Scene.addCircle { geomID := 1; body := 1; pos := [0, 0]; radius := 1 };\n"
      "Scene.addCircle { geomID := 2; body := 2; pos := [1.5, 0]; radius := 1 };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0]; motor := true };\n"
      "Scene.addHinge { geom0 := 2; geom1 := 0; geom0pos := [0, 0]; geom1pos := [1.5, 0] };\n");
  const CliRun r = run("build " + q(scene) + " -o " + q(dir_ / "out"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("geoms 1 and 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("do not come apart"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(dir_ / "out" / "summary.json"));
  EXPECT_EQ(summary.at("status"), "not_fabricable");
  ASSERT_EQ(summary.at("rest_overlaps").size(), 1u);
  EXPECT_TRUE(summary.at("rest_overlaps").at(0).at("stays").get<bool>());
  const std::string html = test::read_text(dir_ / "out" / "report.html");
  const std::string img = "alt=\"The 2D scene\" src=\"data:image/svg+xml;base64,";
  const auto at = html.find(img);
  ASSERT_NE(at, std::string::npos);
  const auto from = at + img.size();
  const std::string svg = test::unbase64(html.substr(from, html.find('"', from) - from));
  EXPECT_NE(svg.find("class=\"rest-overlap\""), std::string::npos) << svg;
  EXPECT_NE(svg.find("geoms 1 and 2 overlap at rest"), std::string::npos) << svg;
}

// Progress goes to stderr as each stage ends, not once the build is over: a build that runs
// out of time later still shows the stages it finished, in order, before the reason.
TEST_F(Cli, StagesArePrintedAsTheyEnd) {
  const CliRun r = run("build " + q(test::source_dir() / "examples" / "frogger.phn") + " -o " + q(dir_ / "out") +
                       " --time-limit-s 1");
  ASSERT_EQ(r.code, 5) << r.err;
  const auto read = r.err.find("  read      done ("), reason = r.err.find("mechfab: ");
  ASSERT_NE(read, std::string::npos) << r.err;
  ASSERT_NE(reason, std::string::npos) << r.err;
  EXPECT_LT(read, reason) << r.err;
}

// A bar drawn 0.3 mm thin at print scale, alone on its axle: there is room round it, so it
// is thickened into it (issue 14, item 2), said on stderr and in the summary, and verifies.
TEST_F(Cli, AThinBarWithRoomIsThickened) {
  const fs::path scene = write("thin.phn",
      "Sim -> { gravitySwitch = false };\n"
      "Scene.addBox { geomID := 1; body := 1; pos := [0, 0]; size := [2, 0.004] };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0]; motor := true };\n");
  const CliRun r = run("build " + q(scene) + " -o " + q(dir_ / "out"));
  EXPECT_EQ(r.code, 0) << r.err;
  std::smatch m;
  EXPECT_TRUE(std::regex_search(
      r.err, m, std::regex("P1 had features thinner than --min-wall-mm 0\\.80 \\(the thinnest 0\\.(2[89]|30) mm\\)")))
      << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(dir_ / "out" / "summary.json"));
  const auto& grown = summary.at("geometry").at("parts").at("P1").at("thickened");
  ASSERT_FALSE(grown.empty());
  for (const auto& g : grown) {
    // 0.3 mm measured to within the bisection step (1.6 mm / 128) below it; grown by what
    // it lacks each side (0.25 mm and a margin) or by half a wall and a margin.
    EXPECT_GE(g.at("thinnest_mm").get<double>(), 0.28);
    EXPECT_LE(g.at("thinnest_mm").get<double>(), 0.31);
    EXPECT_GE(g.at("grown_mm").get<double>(), 0.25);
    EXPECT_LE(g.at("grown_mm").get<double>(), 0.4 + 0.15 + 1e-9);
    EXPECT_GT(g.at("added_mm2").get<double>(), 0.0);
  }
  EXPECT_EQ(summary.at("verification").at("thin_features"), 0);
  EXPECT_GE(summary.at("verification").at("thinnest_feature_mm").get<double>(), 0.8 - 0.05);
}

// A bar drawn 0.25 mm thin inside a disc on the same axle (another collision layer): the
// disc's material is all round it, so there is no room to thicken it, and the refusal says
// the fix: the size at which it becomes a wall, whether that fits the bed, and how much to
// widen it instead.
TEST_F(Cli, AThinBarWithNoRoomIsRefusedWithItsFix) {
  const fs::path scene = write("thin.phn",
      "Sim -> { gravitySwitch = false };\n"
      "Scene.addBox { geomID := 1; body := 1; pos := [0, 0]; size := [2, 0.004] };\n"
      "Scene.addCircle { geomID := 2; body := 2; pos := [0, 0]; radius := 1.2; collideSet := 2 };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0] };\n"
      "Scene.addHinge { geom0 := 2; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0] };\n");
  const CliRun r = run("build " + q(scene) + " -o " + q(dir_ / "out"));
  EXPECT_EQ(r.code, 3) << r.err;
  // 150 mm over the disc's 2.4 m: 0.25 mm, measured to within the bisection step below it:
  // 150 x 0.8 / 0.25 = 480 mm, or up to 506 mm; widen by 220 % up to 237 %.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex("P1 has a feature 0\\.2[345] mm thin"))) << r.err;
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex("at --size-mm ([0-9]+) \\(now 150\\) it becomes 0\\.8 mm"))) << r.err;
  EXPECT_GE(std::stoi(m[1]), 480);
  EXPECT_LE(std::stoi(m[1]), 506);
  ASSERT_TRUE(std::regex_search(
      r.err, m, std::regex("does not fit the 200 x 200 mm bed: widen the parts named above in Algodoo by ([0-9]+) %")))
      << r.err;
  EXPECT_GE(std::stoi(m[1]), 220);
  EXPECT_LE(std::stoi(m[1]), 237);
  const auto summary = nlohmann::json::parse(test::read_text(dir_ / "out" / "summary.json"));
  EXPECT_EQ(summary.at("verification").at("thin_features"), 1);
  EXPECT_FALSE(summary.at("geometry").at("parts").at("P1").contains("thickened"));
}

// Larger than the bed: exit 3 with the bed it needs, which works, and a bound on the size.
TEST_F(Cli, AnAssemblyLargerThanTheBedIsRefusedWithTheBedItNeeds) {
  const std::string scene = q(test::source_dir() / "examples" / "erase.phn");
  const CliRun r = run("build " + scene + " -o " + q(dir_ / "big") + " --bed-mm 100");
  ASSERT_EQ(r.code, 3) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex("the assembly is ([0-9]+) x ([0-9]+) mm: it does not fit the 100 x 100 mm bed")))
      << r.err;
  EXPECT_GT(std::max(std::stoi(m[1]), std::stoi(m[2])), 100);
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex("it fits only below --size-mm ([0-9]+) \\(now 150\\)"))) << r.err;
  EXPECT_LT(std::stoi(m[1]), 150);
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex("print it on a bed of at least [0-9]+ x [0-9]+ mm \\(--bed-mm ([0-9]+x[0-9]+)\\)")))
      << r.err;
  const CliRun fits = run("build " + scene + " -o " + q(dir_ / "fits") + " --bed-mm " + m[1].str());
  EXPECT_EQ(fits.code, 0) << "the advice does not work: " << fits.err;
}

TEST_F(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate x").code, 2);
  EXPECT_EQ(run("build " + q(test::source_dir() / "examples" / "gear-pair.phn")).code, 2);  // no -o
  const CliRun r = run("build " + q(test::source_dir() / "examples" / "gear-pair.phn") + " -o " + q(dir_ / "o") +
                    " --stop-after melt");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "o"));
  EXPECT_EQ(run("--help").code, 0);
}

// Every kind of bad input: exit 1, a message naming the file, and no output at all.
TEST_F(Cli, BadInputsExitOneAndWriteNothing) {
  std::mt19937 rng(1234);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xFF);
  const std::string real_phz = test::read_text(test::shared_dir() / "scenes/algodoo/phun-js-box2d/gears.phz");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"noise.phn", noise},
      {"noise.phz", noise},
      {"truncated.phz", real_phz.substr(0, real_phz.size() / 2)},
      {"empty.phz", ""},
      {"text.phz", "Scene.addBox { geomID := 1 };"},
      {"syntax.phn", "Scene.addBox {\n  geomID := 1;\n  pos := [0, 0\n};"},
      {"bowtie.phn", "Scene.addPolygon { geomID := 1; pos := [0, 0]; surfaces := [[[0, 0], [1, 1], [1, 0], [0, 1]]] };"},
      {"zero.phn", "Scene.addBox { geomID := 1; body := 1; pos := [0, 0]; size := [0, 0] };"},
      {"nan.phn", "Scene.addCircle { geomID := 1; body := 1; pos := [NaN, 0]; radius := 1 };"},
      {"dup.phn", "Scene.addCircle { geomID := 1; pos := [0, 0]; radius := 1 };\nScene.addCircle { geomID := 1; pos := [3, 0]; radius := 1 };"},
      {"joint.phn", "Scene.addCircle { geomID := 1; pos := [0, 0]; radius := 1 };\nScene.addHinge { geom0 := 1; geom1 := 5 };"},
      {"type.phn", "Scene.addCircle { geomID := 1; pos := [0, 0]; radius := \"big\" };"},
      {"deep.phn", "S -> { a = " + std::string(5000, '[') + " };"},
      {"bad.json", "{\"schema\": \"mechfab.scene/1\", \"geoms\": [1, 2"},
      {"scene.txt", "hello"},
  };
  for (const auto& [name, bytes] : cases) {
    const fs::path in = write(name, bytes);
    const fs::path out = dir_ / ("out-" + name);
    const CliRun r = run("build " + q(in) + " -o " + q(out));
    EXPECT_EQ(r.code, 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << name << ": message should name the file: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << name << ": no output may be written";
    EXPECT_EQ(run("inspect " + q(in)).code, 1) << name;
  }
  EXPECT_EQ(run("build " + q(dir_ / "missing.phn") + " -o " + q(dir_ / "o")).code, 1);
}

TEST_F(Cli, MessagesCarryFileLineColumn) {
  const fs::path in = write("where.phn", "Scene.addBox {\n  geomID := 1;\n  pos := \"x\";\n  size := [1, 1]\n};");
  const CliRun r = run("inspect " + q(in));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("where.phn:3:3:"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

// --constraints: forced rules go in before orientation; contradictions are clear errors.
TEST_F(Cli, ForcedLayoutRules) {
  const std::string scene = q(test::source_dir() / "examples" / "three-leg.phn");
  const fs::path layer = write("layer.json", R"({"schema": "mechfab.constraints/1", "rules": [{"layer": ["P5", "P6"]}]})");
  CliRun r = run("build " + scene + " -o " + q(dir_ / "a") + " --stop-after layout --constraints " + q(layer));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto layout = nlohmann::json::parse(test::read_text(dir_ / "a" / "layout.json"));
  bool forced = false;
  for (const auto& rule : layout.at("rules"))
    forced = forced || (rule.at("kind") == "layer_hinge" && rule.at("reason").get<std::string>().starts_with("forced"));
  EXPECT_TRUE(forced);

  const fs::path impossible = write("inc.json", R"({"schema": "mechfab.constraints/1", "rules": [{"include": ["P8", "P6"]}]})");
  r = run("build " + scene + " -o " + q(dir_ / "b") + " --stop-after layout --constraints " + q(impossible));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("P8 includes P6 (forced, but it cannot hold"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(dir_ / "b" / "summary.json"));
  EXPECT_EQ(summary.at("layout").at("status"), "infeasible");
  EXPECT_FALSE(summary.at("layout").at("conflict").empty());

  const fs::path contradictory =
      write("bad.json", R"({"schema": "mechfab.constraints/1", "rules": [{"include": ["P6", "P5"]}, {"layer": ["P5", "P6"]}]})");
  r = run("build " + scene + " -o " + q(dir_ / "c") + " --constraints " + q(contradictory));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("contradictory forced rules"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "c"));

  const fs::path unknown = write("unk.json", R"({"schema": "mechfab.constraints/1", "rules": [{"include": ["P999", "P5"]}]})");
  r = run("build " + scene + " -o " + q(dir_ / "d") + " --constraints " + q(unknown));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("rules[0].include[0]"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

// Figure 6 end to end: exit 3, the conflict on stderr and in summary.json.
TEST_F(Cli, FourBarsIsRefusedWithItsConflict) {
  const std::string scene = q(test::source_dir() / "examples" / "four-bars.phn");
  const CliRun r = run("build " + scene + " -o " + q(dir_ / "fb"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("no layout exists"), std::string::npos) << r.err;
  // The gears' mesh, even relaxed to any common level (the paper's contact rule is tried first).
  EXPECT_NE(r.err.find("P7 shares a level with P8"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(dir_ / "fb" / "summary.json"));
  EXPECT_EQ(summary.at("layout").at("status"), "infeasible");
  EXPECT_GE(summary.at("layout").at("conflict").size(), 2u);
}

}  // namespace
}  // namespace mechfab
