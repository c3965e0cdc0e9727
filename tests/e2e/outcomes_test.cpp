// Pinned outcomes of whole builds through the real `mechfab build` binary (issues 13, 14):
//
// - `Golden/Example.*` (label `golden`): every bundled example, compared with
//   tests/golden/examples.json: observation counts, the layout (status, levels, thickness,
//   objective), every solid's volume, and the verification (outcome, counts, smallest
//   clearance, each pair's smallest clearance). Counts and statuses are exact; volumes and
//   clearances within the file's named tolerances.
// - `Real/Save.*` (label `real`): every real Algodoo save in ../shared/scenes/algodoo, with
//   the exit code and the class of the reason pinned in tests/golden/real_saves.json, each
//   run bounded by --time-limit-s and timeout(1).
//
// - `Zoo/Zoo.*` (label `zoo`): every mechanism of examples/zoo against tests/golden/zoo.json
//   (see below).
//
// An intended change that moves a result updates the golden file in the same commit, and
// the commit says why: `MECHFAB_UPDATE_GOLDEN=1 ctest --test-dir build -L 'golden|real' -j1`
// rewrites the entries of the tests that ran (one at a time: they share the file).
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../unit/test_support.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

struct BuildRun {
  int code = -1;
  std::string err;
  json summary;  // null when none was written
  std::string report;  // report.html ("" when none was written)
};

// `mechfab build SCENE -o OUT ARGS` under timeout(1).
BuildRun build(const fs::path& scene, const std::string& args, double hang_s) {
  const fs::path out = fs::temp_directory_path() / fmt::format("mechfab-outcome-{}-{}", ::getpid(), scene.stem().string());
  fs::remove_all(out);
  const fs::path err = out.string() + ".err";
  const std::string cmd = fmt::format("timeout -k 10 {:.0f} '{}' build '{}' -o '{}' {} >/dev/null 2>'{}'", hang_s,
                                      MECHFAB_CLI, scene.string(), out.string(), args, err.string());
  const int status = std::system(cmd.c_str());
  BuildRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = test::read_text(err);
  if (fs::exists(out / "summary.json")) r.summary = json::parse(test::read_text(out / "summary.json"));
  if (fs::exists(out / "report.html")) r.report = test::read_text(out / "report.html");
  fs::remove_all(out);
  fs::remove(err);
  return r;
}

bool updating() { return std::getenv("MECHFAB_UPDATE_GOLDEN") != nullptr; }

ordered_json load(const fs::path& p) { return ordered_json::parse(test::read_text(p)); }

void store(const fs::path& p, const std::string& section, const std::string& key, const ordered_json& value) {
  ordered_json doc = load(p);
  doc[section][key] = value;
  std::ofstream(p) << doc.dump(1) << "\n";
}

// ---- the bundled examples -----------------------------------------------------------------

fs::path examples_golden() { return test::source_dir() / "tests" / "golden" / "examples.json"; }

// What is pinned of one example's build.
ordered_json record(const BuildRun& r) {
  ordered_json out;
  out["exit"] = r.code;
  const json& s = r.summary;
  if (s.is_null()) return out;
  if (s.contains("observations")) {
    ordered_json o;
    for (const char* k : {"joints", "overlaps", "contacts", "erasures", "detachments", "free_assemblies", "near_passes"})
      o[k] = s["observations"].value(k, -1);
    out["observations"] = o;
  }
  if (s.contains("layout")) {
    const json& l = s["layout"];
    out["layout"] = ordered_json{{"status", l["status"]}, {"levels", l["levels"]}, {"total_thickness", l["total_thickness"]},
                                 {"objective", l.value("objective", json())}};
  }
  if (s.contains("geometry")) {
    ordered_json v;
    for (const auto& [name, part] : s["geometry"]["parts"].items()) v[name] = part["volume_mm3"];
    if (s.contains("chassis") && s["chassis"].value("present", false)) v["chassis"] = s["chassis"]["volume_mm3"];
    out["volumes_mm3"] = v;
  }
  if (s.contains("verification")) {
    const json& v = s["verification"];
    ordered_json pairs;
    for (const json& p : v["pairs"]) pairs[p["a"].get<std::string>() + "-" + p["b"].get<std::string>()] = p["min_mm"];
    out["verification"] = ordered_json{{"ok", v["ok"]},
                                       {"collisions", v["collisions"]},
                                       {"clearance_deficits", v["clearance_deficits"]},
                                       {"lost_contacts", v["lost_contacts"]},
                                       {"bad_hinges", v["bad_hinges"]},
                                       {"bodies_in_pieces", v["bodies_in_pieces"]},
                                       {"min_clearance_mm", v["min_clearance_mm"]},
                                       {"pairs_min_mm", pairs}};
  }
  return out;
}

// Numbers under `tolerance_key`-named fields compare within the tolerance, the rest exactly.
void compare(const ordered_json& want, const ordered_json& got, const ordered_json& tol, const std::string& where) {
  if (want.is_number() && got.is_number()) {  // integers read back may be unsigned: compare values
    const double a = want.get<double>(), b = got.get<double>();
    if (!want.is_number_float() && !got.is_number_float())
      EXPECT_EQ(b, a) << where;
    else if (where.find("volumes_mm3") != std::string::npos)
      EXPECT_NEAR(b, a, tol["volume_relative"].get<double>() * std::max(1.0, std::fabs(a))) << where;
    else if (where.find("_mm") != std::string::npos)
      EXPECT_NEAR(b, a, tol["clearance_mm"].get<double>()) << where;
    else
      EXPECT_EQ(b, a) << where;
    return;
  }
  ASSERT_EQ(want.type(), got.type()) << where << ": " << want.dump() << " vs " << got.dump();
  if (want.is_object()) {
    for (const auto& [k, v] : want.items()) {
      if (!got.contains(k)) {
        ADD_FAILURE() << where << "." << k << " is missing";
        continue;
      }
      compare(v, got[k], tol, where + "." + k);
    }
    for (const auto& [k, v] : got.items())
      if (!want.contains(k)) ADD_FAILURE() << where << "." << k << " is new: " << v.dump();
    return;
  }
  EXPECT_EQ(want, got) << where;
}

// With MECHFAB_UPDATE_GOLDEN set, writes `got` as the golden entry (the test is skipped);
// otherwise compares it with the entry, within the file's tolerances.
void pin_or_compare(const fs::path& golden, const std::string& section, const std::string& key, const ordered_json& got) {
  // An internal error or a crash is a bug to fix, never an outcome to pin (update mode too).
  const int code = got.value("exit", 0);
  ASSERT_TRUE(code == 0 || code == 1 || code == 3 || code == 5) << key << ": exit " << code;
  if (updating()) {
    store(golden, section, key, got);
    GTEST_SKIP() << "golden entry rewritten";
  }
  const ordered_json doc = load(golden);
  ASSERT_TRUE(doc[section].contains(key)) << "no golden entry: run with MECHFAB_UPDATE_GOLDEN=1";
  compare(doc[section][key], got, doc["tolerances"], key);
}

class Golden : public ::testing::TestWithParam<const char*> {};

TEST_P(Golden, Example) {
  const fs::path scene = test::source_dir() / "examples" / GetParam();
  const BuildRun r = build(scene, "", 600);
  pin_or_compare(examples_golden(), "examples", GetParam(), record(r));
}

INSTANTIATE_TEST_SUITE_P(Examples, Golden,
                         ::testing::Values("gear-pair.phn", "gear-train.phn", "erase.phn", "detach.phn", "wheel.phn",
                                           "three-leg.phn", "rack-slider.phn", "scissor.phn", "eagle.phn", "frogger.phn",
                                           "four-bars.phn"),
                         [](const auto& p) { return test::example_test_name(p.param); });

// The prior-work baseline the paper compares with (every joint layered, the layering
// fallback of the method) is built end to end on every example: where its layout exists it
// either prints and verifies, or is refused before the verification for a reason of its
// own (wheel: its chassis axle would be cut on both sides, which prior work does not
// guard) — never a print that fails the verification. Its results are pinned too.
class GoldenLayering : public ::testing::TestWithParam<const char*> {};

TEST_P(GoldenLayering, Example) {
  const fs::path scene = test::source_dir() / "examples" / GetParam();
  const BuildRun r = build(scene, "--layout layering", 600);
  const ordered_json got = record(r);
  const std::string key = std::string(GetParam()) + " --layout layering";
  ASSERT_TRUE(r.code == 0 || r.code == 3) << r.err;
  if (r.code == 0) {
    EXPECT_TRUE(r.summary["verification"]["ok"].get<bool>());
  } else {
    EXPECT_FALSE(r.summary.contains("verification")) << r.summary["not_fabricable"].get<std::string>();
  }
  pin_or_compare(examples_golden(), "examples", key, got);
}

INSTANTIATE_TEST_SUITE_P(Examples, GoldenLayering,
                         ::testing::Values("gear-pair.phn", "gear-train.phn", "erase.phn", "detach.phn", "wheel.phn",
                                           "three-leg.phn", "rack-slider.phn", "scissor.phn", "eagle.phn", "frogger.phn"),
                         [](const auto& p) { return test::example_test_name(p.param); });

// The layering fallback on hinges, end to end: scissor's baseline layout layers every hinge
// between two parts, which the geometry builds as interlocking conical axles between
// adjacent levels, and the result verifies.
TEST(GoldenLayering, LayeredHingesPrintAndVerify) {
  const BuildRun r = build(test::source_dir() / "examples" / "scissor.phn", "--layout layering", 600);
  ASSERT_EQ(r.code, 0) << r.err;
  const json& s = r.summary;
  EXPECT_LT(s["layout"]["hinges_supported_both_sides"].get<int>(), s["layout"]["hinges_total"].get<int>());
  EXPECT_GT(s["geometry"]["interlocking_axles"].get<int>(), 0);
  EXPECT_TRUE(s["verification"]["ok"].get<bool>());
  EXPECT_EQ(s["verification"]["bad_hinges"].get<int>(), 0);
}

// ---- the real saves -----------------------------------------------------------------------

fs::path real_golden() { return test::source_dir() / "tests" / "golden" / "real_saves.json"; }

// The class of an outcome: "fabricated", "bad input", "time limit", or the first clause of
// the reason a design is refused ("no layout exists", "the verification over the motion
// failed", ...).
std::string outcome_class(const BuildRun& r) {
  if (r.code == 0) return "fabricated";
  if (r.code == 1) return "bad input";
  if (r.code == 5) return "time limit";
  if (r.code == 3 && r.summary.is_object() && r.summary.contains("not_fabricable")) {
    const std::string why = r.summary["not_fabricable"].get<std::string>();
    return why.substr(0, why.find_first_of(":\n"));
  }
  return fmt::format("exit {}", r.code);
}

std::vector<std::string> real_saves() {
  std::vector<std::string> out;
  const fs::path root = test::shared_dir() / "scenes" / "algodoo";
  if (!fs::exists(root)) return out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.path().extension() == ".phz" || e.path().extension() == ".phn")
      out.push_back(fs::relative(e.path(), test::shared_dir()).string());
  std::sort(out.begin(), out.end());
  return out;
}

class Real : public ::testing::TestWithParam<std::string> {};

TEST_P(Real, Save) {
  constexpr double kLimitS = 60.0;  // --time-limit-s: every build ends within a minute
  const BuildRun r = build(test::shared_dir() / GetParam(), fmt::format("--time-limit-s {:.0f}", kLimitS), kLimitS + 60.0);
  const ordered_json got{{"exit", r.code}, {"outcome", outcome_class(r)}};
  EXPECT_TRUE(r.code != -1 && r.code != 124) << "killed by timeout(1): the build ignored --time-limit-s";
  EXPECT_NE(r.code, 4) << "internal error: " << r.err;
  // Issue 14, item 5: a mesh that does not close is a defect, never an outcome (shapes.phz's
  // thickened parts once meshed open while the save was refused for thin walls anyway).
  EXPECT_EQ(r.err.find("not a closed 2-manifold"), std::string::npos) << r.err;
  // A refusal says what to change (issue 14: "refused for a reason that is true of the
  // design and says what would change it").
  if (r.code == 3) {
    ASSERT_TRUE(r.summary.is_object() && r.summary.contains("refusal")) << r.err;
    EXPECT_FALSE(r.summary["refusal"]["what_to_change"].empty()) << r.err;
  }
  if (updating()) {
    store(real_golden(), "saves", GetParam(), got);
    GTEST_SKIP() << "golden entry rewritten";
  }
  const ordered_json doc = load(real_golden());
  ASSERT_TRUE(doc["saves"].contains(GetParam())) << "no golden entry: run with MECHFAB_UPDATE_GOLDEN=1";
  ordered_json want = doc["saves"][GetParam()];
  // An outcome that depends on the machine's speed is pinned with the one other outcome it
  // may end in and the reason (`speed_dependent`), never silently.
  if (want.contains("speed_dependent")) {
    const ordered_json other = want["speed_dependent"]["or"];
    want.erase("speed_dependent");
    if (got == other) return;
  }
  EXPECT_EQ(want, got) << r.err;
}

INSTANTIATE_TEST_SUITE_P(Shared, Real, ::testing::ValuesIn(real_saves()), [](const auto& p) {
  std::string n = fs::path(p.param).stem().string();
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
});

TEST(Real, TheSharedSavesAreThere) {
  ASSERT_EQ(real_saves().size(), 51u) << "../shared/scenes/algodoo holds the 51 real saves";
  const ordered_json doc = load(real_golden());
  EXPECT_EQ(doc["saves"].size(), 51u);
}

// Issue 14, item 3: a part split by the path of a part it includes is laid out again with
// that inclusion forbidden. Shitty_Ratchet_Gear.phz's wheel P130 included its lever P25603,
// which turns on the same background axle and swept away the wheel's middle level; laid out
// again, the two lie on their own levels, and the build reaches the verification.
// It is also the layering fallback end to end (issue 13, item 7) on a design nobody here
// wrote: the wheel and the lever share a hinge, which the default layout now layers (the two
// on adjacent levels, a layered pin between them), and the print verifies with every hinge
// held.
TEST(Real, APartSplitByAPartItIncludesIsLaidOutAgainApart) {
  const BuildRun r = build(test::shared_dir() / "scenes/algodoo/algodoo-stuff/Shitty_Ratchet_Gear.phz",
                           "--time-limit-s 60", 120.0);
  EXPECT_NE(r.err.find("P130 was split by the path of P25603; laid out again"), std::string::npos) << r.err;
  ASSERT_TRUE(r.summary.is_object()) << r.err;
  const json& iv = r.summary["layout"]["intervals"];
  const int l130 = iv["P130"][0], h130 = iv["P130"][1], l = iv["P25603"][0], h = iv["P25603"][1];
  EXPECT_TRUE(h130 < l || h < l130) << iv.dump();
  for (const auto& [name, p] : r.summary["geometry"]["parts"].items()) EXPECT_TRUE(p["problems"].empty()) << name;
  ASSERT_TRUE(r.summary["verification"].is_object());
  EXPECT_TRUE(h130 + 1 == l || h + 1 == l130) << "a layered hinge puts its parts on adjacent levels: " << iv.dump();
  EXPECT_LT(r.summary["layout"]["hinges_supported_both_sides"].get<int>(), r.summary["layout"]["hinges_total"].get<int>());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.summary["verification"]["ok"].get<bool>());
  EXPECT_EQ(r.summary["verification"]["bad_hinges"].get<int>(), 0);
  EXPECT_EQ(r.summary["verification"]["unheld_axles"].get<int>(), 0);
}

// Issue 18, item 2: every refusal says what to change in design terms, once, and marks the
// parts it names in the report's pictures. See-Saw_vs._Gears is refused in the geometry:
// parts swept away (a fix: leave them out), joints too close for the axles (move them), walls
// drawn thin (a size, or how much to widen them).
std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The parts marked as named by the refusal in one of the report's figures (an SVG in base64).
std::size_t marked_in(const std::string& html, const std::string& alt) {
  const std::string img = "alt=\"" + alt + "\" src=\"data:image/svg+xml;base64,";
  const auto at = html.find(img);
  if (at == std::string::npos) return 0;
  const auto from = at + img.size();
  return count_of(test::unbase64(html.substr(from, html.find('"', from) - from)), "class=\"conflict\"");
}

bool any_of_has(const json& list, const std::string& what) {
  return std::any_of(list.begin(), list.end(), [&](const json& w) { return w.get<std::string>().find(what) != std::string::npos; });
}

TEST(Real, ARefusalInTheGeometrySaysWhatToChangeAndMarksTheParts) {
  const BuildRun r = build(test::shared_dir() / "scenes/algodoo/algodoo-stuff/See-Saw_vs._Gears.phz", "--time-limit-s 60", 120.0);
  ASSERT_EQ(r.code, 3) << r.err;
  ASSERT_TRUE(r.summary.contains("refusal")) << r.summary.dump(1);
  const json& parts = r.summary["refusal"]["parts"];
  for (const char* p : {"P59", "P74", "P241", "P242"})
    EXPECT_NE(std::find(parts.begin(), parts.end(), p), parts.end()) << p << " in " << parts.dump();
  const json& change = r.summary["refusal"]["what_to_change"];
  EXPECT_TRUE(any_of_has(change, "--exclude 74")) << change.dump(1);
  EXPECT_TRUE(any_of_has(change, "--size-mm")) << change.dump(1);
  EXPECT_TRUE(any_of_has(change, "P59: its joints with P23 and P57 are")) << change.dump(1);
  EXPECT_NE(r.report.find("<div id=\"refusal\"><p>What to change:</p>"), std::string::npos);
  // Each part named is marked in the 2D scene and in the graph.
  EXPECT_EQ(marked_in(r.report, "The 2D scene"), parts.size());
  EXPECT_EQ(marked_in(r.report, "The mechanism graph"), parts.size());
  // Said once: the problems folded under the change are not listed again.
  EXPECT_EQ(r.report.find("geometry.parts.P74.problems"), std::string::npos);
}

// Two_Scissor_… fails the verification: pairs too close and hinges that do not hold.
TEST(Real, AFailedVerificationSaysWhatToChangeAndMarksTheParts) {
  const BuildRun r = build(test::shared_dir() /
                               "scenes/algodoo/algodoo-stuff/"
                               "Two_Scissor_Mechanisms_For_Colinear_Reverse_Reciprocal_Motion_Transmission.phz",
                           "--time-limit-s 60", 120.0);
  ASSERT_EQ(r.code, 3) << r.err;
  ASSERT_TRUE(r.summary.contains("refusal")) << r.summary.dump(1);
  const json& change = r.summary["refusal"]["what_to_change"];
  EXPECT_TRUE(any_of_has(change, "do not hold as printed")) << change.dump(1);
  EXPECT_TRUE(any_of_has(change, "give them more room there in Algodoo")) << change.dump(1);
  const json& parts = r.summary["refusal"]["parts"];
  for (const json& v : r.summary["verification"]["pairs"]) {
    if (v["collision"].get<bool>() && v["a"] != "chassis" && v["b"] != "chassis") {
      EXPECT_NE(std::find(parts.begin(), parts.end(), v["a"]), parts.end()) << v.dump();
    }
  }
  EXPECT_NE(r.report.find("<div id=\"refusal\">"), std::string::npos);
  EXPECT_EQ(marked_in(r.report, "The 2D scene"), parts.size());
  EXPECT_EQ(marked_in(r.report, "The mechanism graph"), parts.size());
}

// ---- the zoo ------------------------------------------------------------------------------

// examples/zoo (issue 15): classic mechanisms drawn as an Algodoo user draws them
// (tools/gen_zoo.py). Each build is pinned in tests/golden/zoo.json: the exit code and the
// class of the outcome, the layout, the part count, the chassis and the verification's
// figures. What a print promises is asserted, not only pinned: a mechanism that builds has
// every body in one piece, a chassis in one piece, a clearance of at least --clearance-mm
// minus the verification's tolerance, and a 3MF PrusaSlicer reads as manifold.
fs::path zoo_golden() { return test::source_dir() / "tests" / "golden" / "zoo.json"; }

std::vector<std::string> zoo_scenes() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(test::source_dir() / "examples" / "zoo"))
    if (e.path().extension() == ".phn") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

ordered_json zoo_record(const BuildRun& r) {
  ordered_json out{{"exit", r.code}, {"outcome", outcome_class(r)}};
  const json& s = r.summary;
  if (s.is_null()) return out;
  if (s.contains("layout"))
    out["layout"] = ordered_json{{"status", s["layout"]["status"]}, {"levels", s["layout"].value("levels", json())}};
  if (s.contains("geometry")) out["parts"] = s["geometry"]["parts"].size();
  if (s.contains("geometry") && s["geometry"].contains("drives")) {
    ordered_json drives = ordered_json::array();  // which motor's part has its handle
    for (const json& d : s["geometry"]["drives"]) drives.push_back(ordered_json{{"part", d["part"]}, {"built", d["built"]}});
    out["drives"] = std::move(drives);
  }
  if (s.contains("chassis") && s["chassis"].value("present", false))
    out["chassis"] = ordered_json{{"connected", s["chassis"]["connected"]}, {"components", s["chassis"]["components"]}};
  if (s.contains("verification")) {
    const json& v = s["verification"];
    out["verification"] = ordered_json{{"ok", v["ok"]},
                                       {"collisions", v["collisions"]},
                                       {"clearance_deficits", v["clearance_deficits"]},
                                       {"bodies_in_pieces", v["bodies_in_pieces"]},
                                       {"unheld_axles", v["unheld_axles"]},
                                       {"thin_features", v["thin_features"]},
                                       {"min_clearance_mm", v["min_clearance_mm"]}};
  }
  return out;
}

class Zoo : public ::testing::TestWithParam<std::string> {};

TEST_P(Zoo, Mechanism) {
  const fs::path scene = test::source_dir() / "examples" / "zoo" / (GetParam() + ".phn");
  const fs::path out = fs::temp_directory_path() / fmt::format("mechfab-zoo-{}-{}", ::getpid(), GetParam());
  fs::remove_all(out);
  const std::string cmd = fmt::format("timeout -k 10 400 '{}' build '{}' -o '{}' --time-limit-s 240 >/dev/null 2>'{}.err'",
                                      MECHFAB_CLI, scene.string(), out.string(), out.string());
  const int status = std::system(cmd.c_str());
  BuildRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = test::read_text(out.string() + ".err");
  if (fs::exists(out / "summary.json")) r.summary = json::parse(test::read_text(out / "summary.json"));
  EXPECT_TRUE(r.code == 0 || r.code == 3) << "a zoo mechanism is a valid scene: it prints or is refused\n" << r.err;
  if (r.code == 3) {
    EXPECT_FALSE(r.summary["refusal"]["what_to_change"].empty()) << "a refusal says what to change\n" << r.err;
  }
  if (r.code == 0) {
    const json& v = r.summary["verification"];
    EXPECT_EQ(v["bodies_in_pieces"].get<int>(), 0);
    EXPECT_EQ(v["unheld_axles"].get<int>(), 0);
    EXPECT_GE(v["min_clearance_mm"].get<double>(),
              r.summary["geometry"]["clearance_mm"].get<double>() - v["clearance_tolerance_mm"].get<double>());
    if (r.summary["chassis"].value("present", false)) {
      EXPECT_EQ(r.summary["chassis"]["components"].get<int>(), 1);
    }
    // Every motor on the background has its handle above the chassis, or says why not.
    for (const json& d : r.summary["geometry"]["drives"]) {
      if (!d["built"].get<bool>()) {
        EXPECT_FALSE(d["reason"].get<std::string>().empty());
        continue;
      }
      EXPECT_GT(d["head_z_mm"][0].get<double>(), r.summary["layout"]["total_thickness"].get<double>())
          << "the knob stands above the top wall";
    }
    if (std::system("command -v prusa-slicer >/dev/null 2>&1") == 0) {
      const std::string info = fmt::format("prusa-slicer --datadir '{}/slicer' --info '{}/mechanism.3mf' > '{}/info.txt' 2>&1",
                                           out.string(), out.string(), out.string());
      EXPECT_EQ(std::system(info.c_str()), 0);
      const std::string text = test::read_text(out / "info.txt");
      EXPECT_NE(text.find("manifold = yes"), std::string::npos) << text;
      EXPECT_EQ(text.find("manifold = no"), std::string::npos) << text;
    }
  }
  fs::remove_all(out);
  fs::remove(out.string() + ".err");
  pin_or_compare(zoo_golden(), "zoo", GetParam(), zoo_record(r));
}

INSTANTIATE_TEST_SUITE_P(Zoo, Zoo, ::testing::ValuesIn(zoo_scenes()), [](const auto& p) {
  std::string n = p.param;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
});

TEST(ZooFile, EveryMechanismIsPinned) {
  const ordered_json doc = load(zoo_golden());
  EXPECT_GE(zoo_scenes().size(), 24u) << "issue 15: at least 24 mechanisms";
  EXPECT_EQ(doc["zoo"].size(), zoo_scenes().size());
}

}  // namespace
}  // namespace mechfab
