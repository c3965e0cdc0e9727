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
// - `Zoo/Zoo.*` (label `zoo`): every mechanism of examples/zoo against tests/golden/zoo.json; `ZooLayering.*`: the
//   layered hinge of the oscillating engine
//   (see below).
//
// All three build with `--print kit` (issue 19): the in-place outcome is what is pinned, and
// every build that exits 0 has its kit checked against its verified solids (`check_kit`).
//
// An intended change that moves a result updates the golden file in the same commit, and
// the commit says why: `MECHFAB_UPDATE_GOLDEN=1 ctest --test-dir build -L 'golden|real' -j1`
// rewrites the entries of the tests that ran (one at a time: they share the file).
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mechfab_support/test_support.hpp"
#include "mechfab/kit.hpp"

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
BuildRun build(const fs::path& scene, const std::string& args, double hang_s,
               const std::function<void(const fs::path&, const BuildRun&)>& inspect = {}) {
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
  if (inspect) inspect(out, r);
  fs::remove_all(out);
  fs::remove(err);
  return r;
}

// ---- the kit (`--print kit`, issue 19) ------------------------------------------------------

struct Tri {
  std::array<std::array<double, 3>, 3> v;
};

std::vector<Tri> read_stl(const fs::path& p) {
  const std::string b = test::read_text(p);
  std::vector<Tri> out;
  if (b.size() < 84) return out;
  std::uint32_t n = 0;
  std::memcpy(&n, b.data() + 80, 4);
  if (b.size() < 84 + 50ull * n) return out;
  for (std::uint32_t i = 0; i < n; ++i) {
    float f[12];
    std::memcpy(f, b.data() + 84 + 50ull * i, sizeof f);
    Tri t;
    for (int k = 0; k < 3; ++k) t.v[k] = {f[3 + 3 * k], f[4 + 3 * k], f[5 + 3 * k]};
    out.push_back(t);
  }
  return out;
}

// x' = R x + t, R row-major, as kit.json writes a pose.
std::vector<Tri> posed(std::vector<Tri> m, const json& pose) {
  const std::vector<double> r = pose["rotation"].get<std::vector<double>>();
  const std::vector<double> t = pose["translation_mm"].get<std::vector<double>>();
  for (Tri& tri : m)
    for (auto& v : tri.v) {
      const std::array<double, 3> a = v;
      for (int i = 0; i < 3; ++i) v[i] = r[3 * i] * a[0] + r[3 * i + 1] * a[1] + r[3 * i + 2] * a[2] + t[i];
    }
  return m;
}

double volume(const std::vector<Tri>& m) {
  double v = 0.0;
  for (const Tri& t : m) {
    const auto& [a, b, c] = t.v;
    v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return v / 6.0;
}

std::array<double, 6> bounds(const std::vector<Tri>& m) {
  std::array<double, 6> b{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
  for (const Tri& t : m)
    for (const auto& v : t.v)
      for (int i = 0; i < 3; ++i) b[i] = std::min(b[i], v[i]), b[3 + i] = std::max(b[3 + i], v[i]);
  return b;
}

// Whether `p` lies inside the closed triangle soup: the crossings of a ray in a direction
// no mesh edge or face of ours runs along.
bool inside(const std::vector<Tri>& m, std::array<double, 3> p) {
  const std::array<double, 3> d{0.8017, 0.5347, 0.2671};
  int crossings = 0;
  for (const Tri& t : m) {
    const auto& [a, b, c] = t.v;
    const std::array<double, 3> e1{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const std::array<double, 3> h{d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
    const double det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];
    if (std::fabs(det) < 1e-14) continue;
    const std::array<double, 3> s{p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    const double u = (s[0] * h[0] + s[1] * h[1] + s[2] * h[2]) / det;
    if (u < 0.0 || u > 1.0) continue;
    const std::array<double, 3> q{s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
    const double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    if ((e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det > 0.0) ++crossings;
  }
  return crossings % 2 == 1;
}

// The kit in `out` against the verified mechanism beside it: every piece prints without
// support, and the pieces placed back by kit.json's transforms (dowels with their part) are
// the verified solids (each part's bounds, and its volume with the pegs and dowels added
// and the sockets taken out), and every point along each axle is held by a part's pieces
// once where its verified solid holds it, else by none. PrusaSlicer (when installed)
// slices each plate with support off.
void check_kit(const fs::path& out, const json& summary) {
  ASSERT_TRUE(fs::exists(out / "kit.json")) << "a build with --print kit that exits 0 writes kit.json";
  const json kit = json::parse(test::read_text(out / "kit.json"));
  EXPECT_TRUE(kit["problems"].empty()) << kit["problems"].dump();
  EXPECT_EQ(summary["kit"]["plates"], kit["plates"]);
  const double fit = kit["fits"]["peg_fit_mm"].get<double>();
  std::map<std::string, std::vector<std::vector<Tri>>> assembled;  // by part
  std::map<std::string, double> want_extra_mm3;                    // pegs less sockets, by part
  for (const json& piece : kit["pieces"]) {
    const std::string name = piece["name"];
    EXPECT_LE(piece["support"]["overhang_area_mm2"].get<double>(), kSupportAreaNoiseMm2) << name << " needs support";
    EXPECT_LE(piece["support"]["longest_bridge_mm"].get<double>(), kit["fits"]["max_bridge_mm"].get<double>()) << name;
    const std::vector<Tri> printed = read_stl(out / piece["file"].get<std::string>());
    ASSERT_FALSE(printed.empty()) << name;
    EXPECT_NEAR(bounds(printed)[2], 0.0, 1e-4) << name << " stands on the bed";
    assembled[piece["part"]].push_back(posed(printed, piece["stl_to_assembly"]));
  }
  for (const json& j : kit["joints"]) {
    const std::string part = j["lower"].get<std::string>().substr(0, j["lower"].get<std::string>().rfind('.'));
    const double side = j["side_mm"], depth = j["depth_mm"];
    const double pegs = static_cast<double>(j["pegs_mm"].size());
    const double socket = (side + 2.0 * fit) * (side + 2.0 * fit) * depth, peg = side * side * (depth - fit);
    // A dowel is as long as two sockets less their end gaps.
    const double dowel = side * side * (2.0 * depth - 2.0 * fit);
    want_extra_mm3[part] += j["kind"] == "dowel" ? pegs * (dowel - 2.0 * socket) : pegs * (peg - socket);
  }
  const json geometry = json::parse(test::read_text(out / "geometry.json"));
  // The verified solids as assembled: each part's mesh at its rest pose, the chassis as is;
  // the parts of one rigid body together, under the kit's name for it ("P5+P8").
  std::map<std::string, std::string> solid_of;  // part -> kit solid
  for (const json& b : summary["verification"]["bodies"]) {
    std::string name;  // of its parts with a solid of their own (not absorbed)
    for (const json& p : b["parts"]) {
      if (!fs::exists(out / "parts" / (p.get<std::string>() + ".stl"))) continue;
      if (!name.empty()) name += '+';
      name += p.get<std::string>();
    }
    for (const json& p : b["parts"]) solid_of[p.get<std::string>()] = name;
  }
  std::map<std::string, std::vector<std::vector<Tri>>> verified;
  for (const json& p : geometry["parts"]) {
    const std::string name = p["name"];
    if (!fs::exists(out / "parts" / (name + ".stl"))) continue;  // absorbed
    const double c = std::cos(p["rest_mm"][2].get<double>()), s = std::sin(p["rest_mm"][2].get<double>());
    const json rest{{"rotation", {c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0}},
                    {"translation_mm", {p["rest_mm"][0].get<double>(), p["rest_mm"][1].get<double>(), 0.0}}};
    verified[solid_of.contains(name) ? solid_of[name] : name].push_back(posed(read_stl(out / "parts" / (name + ".stl")), rest));
  }
  if (fs::exists(out / "parts" / "chassis.stl")) verified["chassis"] = {read_stl(out / "parts" / "chassis.stl")};
  auto in_verified = [&](const std::string& solid, std::array<double, 3> at) {
    return std::any_of(verified[solid].begin(), verified[solid].end(), [&](const auto& m) { return inside(m, at); });
  };
  // Where a peg, its socket and their fit are: left out of the comparisons point by point.
  struct PegSpot {
    double x, y, z0, z1, reach;
  };
  std::vector<PegSpot> pegs;
  for (const json& j : kit["joints"]) {
    const double side = j["side_mm"], depth = j["depth_mm"], z = j["z_mm"];
    for (const json& c : j["pegs_world_mm"])
      pegs.push_back({c[0], c[1], z - depth - 0.05, z + depth + 0.05, (0.5 * side + fit) * std::sqrt(2.0) + 0.05});
  }
  auto near_peg = [&](std::array<double, 3> at) {
    return std::any_of(pegs.begin(), pegs.end(), [&](const PegSpot& p) {
      return at[2] > p.z0 && at[2] < p.z1 && std::hypot(at[0] - p.x, at[1] - p.y) < p.reach;
    });
  };
  constexpr double kPlacedBackMm = 1e-3;     // float32 vertices of two files, through two poses
  constexpr double kVolumeRelative = 1e-5;   // float32 vertices: a few digits of the 7
  std::mt19937 random(19);
  for (const auto& [name, meshes] : verified) {
    ASSERT_TRUE(assembled.contains(name)) << name << " has no piece in the kit";
    std::vector<Tri> all, want_all;
    double v = 0.0;
    for (const auto& piece : assembled[name]) {
      all.insert(all.end(), piece.begin(), piece.end());
      v += volume(piece);
    }
    for (const auto& m : meshes) want_all.insert(want_all.end(), m.begin(), m.end());
    const auto want = bounds(want_all), got = bounds(all);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(got[i], want[i], kPlacedBackMm) << name << " bound " << i;
    if (meshes.size() == 1) {  // fused parts may overlap: their volumes do not add
      const double want_v = volume(meshes.front()) + want_extra_mm3[name];
      EXPECT_NEAR(v, want_v, kVolumeRelative * volume(meshes.front()) + 1e-3) << name;
    }
    // Point by point: 200 points in its bounds, in the kit's pieces once where the verified
    // solid is, else in none.
    int disagree = 0;
    for (int k = 0; k < 200; ++k) {
      std::array<double, 3> at;
      for (int i = 0; i < 3; ++i) at[i] = std::uniform_real_distribution<double>(want[i], want[3 + i])(random);
      if (near_peg(at)) continue;
      int in = 0;
      for (const auto& piece : assembled[name]) in += inside(piece, at) ? 1 : 0;
      if (in != (in_verified(name, at) ? 1 : 0)) ++disagree;
    }
    EXPECT_EQ(disagree, 0) << name << ": points where the kit's pieces and the verified solid differ";
  }
  EXPECT_EQ(assembled.size(), verified.size()) << "every kit solid is a verified solid";
  // Pin for pin: along each axle (eight heights over its extent), each part's pieces hold
  // the point once where its verified solid does and nowhere else; heights within 0.2 mm of
  // a cut of the owner, or of a peg's end, are left out (the fit's gap).
  std::map<std::string, std::vector<double>> cut_heights;
  for (const json& j : kit["joints"]) {
    const std::string part = j["lower"].get<std::string>().substr(0, j["lower"].get<std::string>().rfind('.'));
    const double z = j["z_mm"], depth = j["depth_mm"];
    cut_heights[part].insert(cut_heights[part].end(), {z, z - depth, z + depth});
  }
  int axle_points = 0;
  for (const json& j : geometry["joints"]) {
    if (j["kind"] == "fixed") continue;
    const std::string owner = j["owner"];
    const double z0 = j["z_mm"][0], z1 = j["z_mm"][1];
    for (int k = 0; k < 8; ++k) {
      const std::array<double, 3> at{j["world_mm"][0].get<double>(), j["world_mm"][1].get<double>(),
                                     z0 + 0.0123 + (z1 - z0) * k / 8.0};
      const auto& cuts = cut_heights[solid_of.contains(owner) ? solid_of[owner] : owner];
      if (std::any_of(cuts.begin(), cuts.end(), [&](double c) { return std::fabs(c - at[2]) < 0.2; })) continue;
      ++axle_points;
      for (const auto& [name, meshes] : verified) {
        int in = 0;
        for (const auto& piece : assembled[name]) in += inside(piece, at) ? 1 : 0;
        EXPECT_EQ(in, in_verified(name, at) ? 1 : 0) << "the " << j["kind"].get<std::string>() << " axle of " << owner
                                                 << " at z " << at[2] << ": in " << in << " pieces of " << name;
      }
    }
  }
  if (!geometry["joints"].empty()) {
    EXPECT_GT(axle_points, 0);
  }
  if (std::system("command -v prusa-slicer >/dev/null 2>&1") != 0) return;
  for (int k = 1; k <= kit["plates"].get<int>(); ++k) {
    const fs::path plate = out / "kit" / fmt::format("plate-{}.3mf", k);
    const std::string cmd = fmt::format("prusa-slicer --datadir '{0}/slicer' --export-gcode '{1}' --output '{0}/plate.gcode' "
                                        "> '{0}/slice.txt' 2>&1",
                                        out.string(), plate.string());
    EXPECT_EQ(std::system(cmd.c_str()), 0) << plate << "\n" << test::read_text(out / "slice.txt");
  }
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
  // With the kit besides (issue 19): the in-place outcome is the same, and the kit is the
  // verified mechanism in pieces.
  const BuildRun r = build(scene, "--print kit", 600, [](const fs::path& out, const BuildRun& run) {
    if (run.code == 0) check_kit(out, run.summary);
  });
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
  // With the kit besides (issue 19): a save that prints in place prints as a kit too.
  const BuildRun r = build(test::shared_dir() / GetParam(), fmt::format("--time-limit-s {:.0f} --print kit", kLimitS),
                           kLimitS + 60.0, [](const fs::path& out, const BuildRun& run) {
                             if (run.code == 0) check_kit(out, run.summary);
                           });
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

// A rigid body whose only bridge between two blocks is a bar thinner than a wall: the
// geometry leaves such a strip to the partners' walls, which left Sliding_Joint's block P438
// loose at --size-mm 100 (its bars P429 and P493 are 0.79 mm there), and the verification
// refused it as a body in two pieces. The geometry refuses it now as the thin walls they are,
// with the size that makes them thick enough, and at that size it prints.
TEST(Real, ABarTooThinToJoinItsRigidBodyIsAThinWallWithItsSize) {
  const auto save = test::shared_dir() / "scenes/algodoo/algodoo-stuff/Sliding_Joint.phz";
  const BuildRun thin = build(save, "--size-mm 100", 120.0);
  ASSERT_EQ(thin.code, 3) << thin.err;
  EXPECT_NE(thin.err.find("P429: a wall thinner than 0.8 mm"), std::string::npos) << thin.err;
  EXPECT_NE(thin.err.find("P438: a piece of it"), std::string::npos) << thin.err;
  EXPECT_NE(thin.err.find("at --size-mm 101 (now 100) it becomes 0.8 mm"), std::string::npos) << thin.err;
  EXPECT_EQ(thin.err.find("P429 lies inside"), std::string::npos) << "it does not: " << thin.err;
  const BuildRun wide = build(save, "--size-mm 101", 120.0);
  ASSERT_EQ(wide.code, 0) << wide.err;
  EXPECT_TRUE(wide.summary["verification"]["ok"].get<bool>());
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

// Two pins of one part close together: each reaches a spacing beyond the levels of the part it
// holds, so one stands in the other's part. Two_Scissor_…'s slider P255 holds P263 and P330 on
// pins 1.7 mm apart; the verification found P263 and P255 colliding at rest and refused.
// The geometry refuses it itself now, as joints too close, with the fix.
TEST(Real, TwoPinsThatStandInEachOthersPartsAreJointsTooClose) {
  const BuildRun r = build(test::shared_dir() /
                               "scenes/algodoo/algodoo-stuff/"
                               "Two_Scissor_Mechanisms_For_Colinear_Reverse_Reciprocal_Motion_Transmission.phz",
                           "--time-limit-s 60", 120.0);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("P255: its joints with P263 and P330 are 1.7 mm apart, too close for 5.0 mm axles: the pin for "
                       "P263 passes through P330"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(r.summary.contains("verification")) << "refused before the verification";
  const json& change = r.summary["refusal"]["what_to_change"];
  EXPECT_TRUE(any_of_has(change, "move them apart in Algodoo")) << change.dump(1);
}

// An includer's pin cut loose: springman at --axle-mm 3 (P48's pin for P44, its walls below
// and above P44 carved away round it by the path of P47). The verification found the axle
// "not attached"; the geometry finds it now, with the path that cuts it and the fix.
TEST(Real, APinWhoseWallsAPathCutsAwayIsRefusedWithThatPath) {
  const BuildRun r =
      build(test::shared_dir() / "scenes/algodoo/phun-js-box2d/springman.phz", "--axle-mm 3 --time-limit-s 60", 120.0);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("P48: the pin that P44 turns on is not held below it (z = 4.40 mm): the path of P47 cuts P48 "
                       "away round it there"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(r.summary.contains("verification")) << "refused before the verification";
  EXPECT_TRUE(any_of_has(r.summary["refusal"]["what_to_change"], "keep the paths of other parts off that hinge"));
}

// Ellipse_mechanism_almost_working was saved in mid-motion with five hinges pulled 3-8 mm
// apart at print. The scene settles first and closes them, as Algodoo does; before, the pin
// went where Box2D joined the bodies (geom0's anchor) and the hole where geom1's anchor was,
// and the crank P17154 was refused for "joints with chassis and chassis" 4.6 mm apart.
TEST(Real, ASaveWithJointsPulledApartIsClosedBeforeTheMotion) {
  const BuildRun r = build(test::shared_dir() / "scenes/algodoo/algodoo-stuff/Ellipse_mechanism_almost_working.phz",
                           "--time-limit-s 60", 120.0);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("saved in mid-motion with 5 joints pulled apart at print scale: the hinge between geoms 17084 "
                       "and 17154 (8.2 mm)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("which closed them"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("chassis and chassis"), std::string::npos) << r.err;
  // summary.json lists the five, in mm of print: the crank's rod was 0.9057 m off its pin.
  const json& stretched = r.summary["simulation"]["stretched_joints"];
  ASSERT_EQ(stretched.size(), 5u) << stretched.dump(1);
  const double scale = r.summary["scene"]["scale_mm_per_m"].get<double>();
  bool rod = false;
  for (const json& j : stretched)
    if (j["geoms"] == json::array({17084, 17154})) {
      rod = true;
      EXPECT_EQ(j["kind"], "hinge");
      constexpr double kAnchorDigitsM = 1e-4;  // the anchors as the file writes them, 8 digits
      EXPECT_NEAR(j["gap_mm"].get<double>() / scale, 0.9057, kAnchorDigitsM) << j.dump();
    }
  EXPECT_TRUE(rod) << stretched.dump(1);
  // The crank's two joints are its true radius apart: the motor's pivot and the rod's pin.
  EXPECT_NE(r.err.find("P17154: its joints with P17084 and chassis are 4.6 mm apart"), std::string::npos) << r.err;
  // A pinion swept away by the ring gear it turns in and the pinion beside it, and a part
  // that two paths split between them: each refusal names the paths, with its fix.
  EXPECT_NE(r.err.find("P15523: nothing of it is left after carving: the paths of P15512 and P15522 sweep over all of it"),
            std::string::npos)
      << r.err;
  const json& change = r.summary["refusal"]["what_to_change"];
  EXPECT_TRUE(any_of_has(change, "P15523: the paths of P15512 and P15522 sweep over all of it: move it off those paths in "
                                 "Algodoo, or leave it out of the print with --exclude 15523"))
      << change.dump(1);
  EXPECT_TRUE(any_of_has(change, "P17255: the paths of P15553 and P15565 carve it between them; in Algodoo, move P17255"))
      << change.dump(1);
}

// In 196414_ a 0.25 m box is drawn into a fixed flap, with the next flap 0.19 m below: the
// settling pushes it out of the one and into the other. The refusal names the pair that
// stays, and where the file has the overlap.
TEST(Real, AnOverlapTheSettlingMakesSaysWhereTheFileHasIt) {
  const BuildRun r = build(test::shared_dir() / "scenes/algodoo/algodoo-stuff/196414_.phz", "--time-limit-s 60", 120.0);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("do not come apart when the scene settles: geoms 189 and 647"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("As saved, geom 647 overlapped geoms 188 and 615 instead: the settling pushed it out of them and "
                       "into geom 189"),
            std::string::npos)
      << r.err;
}

// See-Saw_vs._Gears' P44 joins P52 and a piece of itself only by strips that touch (0.00 mm
// wide when said to two decimals): said as under 0.01 mm, and the part is not named beside
// itself.
TEST(Real, AStripThatOnlyTouchesIsSaidAsUnderAHundredthOfAMillimetre) {
  const BuildRun r =
      build(test::shared_dir() / "scenes/algodoo/algodoo-stuff/See-Saw_vs._Gears.phz", "--time-limit-s 60", 120.0);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("P44: a wall thinner than 0.8 mm at z = 4.80..6.80 mm: its strip beside P52 is under 0.01 mm wide "
                       "and is left out, so P52 and a piece of it would print loose"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("the strips of P44 (under 0.01 mm) that reach it are thinner than a wall"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("(0.00 mm)"), std::string::npos) << r.err;
}

// Rubber_band_gun's thinnest wall is a 0.02 mm sliver, P3816 (too small even to collide),
// which alone would ask for a model 5 m wide: the refusal says what leaving it out gives
// (the next, P6720, is 0.03 mm: still too thin to fit the bed).
TEST(Real, AThinWallRefusalSaysWhatLeavingOutTheThinnestPartGives) {
  const BuildRun r = build(test::shared_dir() / "scenes/algodoo/algodoo-stuff/Rubber_band_gun.phz", "--time-limit-s 60", 60.0);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("Without P3816 (--exclude 3816), the thinnest is P6720's 0.03 mm, thick enough at --size-mm "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("where the model still does not fit the bed."), std::string::npos) << r.err;
}

// car fails the verification: two parts that push each other in the simulation (a 3 mm car
// at print scale, its wheels on the body) no longer meet as printed. (This was Two_Scissor_…
// and then springman, until the geometry found their pins standing in each other's parts and
// their axles cut loose itself.)
TEST(Real, AFailedVerificationSaysWhatToChangeAndMarksTheParts) {
  const BuildRun r = build(test::shared_dir() / "scenes/algodoo/phun-js-box2d/car.phz", "--time-limit-s 60", 120.0);
  ASSERT_EQ(r.code, 3) << r.err;
  ASSERT_TRUE(r.summary.contains("refusal")) << r.summary.dump(1);
  EXPECT_FALSE(r.summary["verification"]["ok"].get<bool>());
  const json& change = r.summary["refusal"]["what_to_change"];
  EXPECT_TRUE(any_of_has(change, "P917 and P918 push each other in the simulation but do not meet as printed"))
      << change.dump(1);
  const json& parts = r.summary["refusal"]["parts"];
  for (const char* p : {"P917", "P918"})
    EXPECT_NE(std::find(parts.begin(), parts.end(), p), parts.end()) << p << " in " << parts.dump();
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
// (tools/scenes/zoo*.cpp). Each build is pinned in tests/golden/zoo.json: the exit code and the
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
  const std::string cmd = fmt::format("timeout -k 10 400 '{}' build '{}' -o '{}' --time-limit-s 240 --print kit "
                                      ">/dev/null 2>'{}.err'",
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
    check_kit(out, r.summary);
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

// The layering fallback end to end on a bundled example (issue 13, item 7): the oscillating
// engine's default layout layers the hinge of its piston rod on the flywheel's crank pin
// (neither can hold the other between its faces: the rod passes over the flywheel's shaft,
// and the cylinder it slides in is layered with the flywheel), and the print verifies with
// the layered pin held, its handle built.
TEST(ZooLayering, TheOscillatingEngineLayersItsCrankPinAndVerifies) {
  json layout;
  const BuildRun r = build(test::source_dir() / "examples" / "zoo" / "oscillating-engine.phn", "", 300,
                           [&](const fs::path& out, const BuildRun&) {
                             if (fs::exists(out / "layout.json")) layout = json::parse(test::read_text(out / "layout.json"));
                           });
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(layout.is_object());
  std::vector<std::pair<std::string, std::string>> layered;
  for (const json& rule : layout["rules"])
    if (rule["kind"] == "layer_hinge") layered.emplace_back(rule["a"], rule["b"]);
  ASSERT_EQ(layered.size(), 1u) << layout["rules"].dump();
  const json& iv = r.summary["layout"]["intervals"];
  const auto& [a, b] = layered.front();
  EXPECT_TRUE(iv[a][1].get<int>() + 1 == iv[b][0].get<int>() || iv[b][1].get<int>() + 1 == iv[a][0].get<int>())
      << "a layered hinge puts its parts on adjacent levels: " << iv.dump();
  EXPECT_LT(r.summary["layout"]["hinges_supported_both_sides"].get<int>(), r.summary["layout"]["hinges_total"].get<int>());
  const json& v = r.summary["verification"];
  EXPECT_TRUE(v["ok"].get<bool>());
  EXPECT_EQ(v["bad_hinges"].get<int>(), 0);
  EXPECT_EQ(v["unheld_axles"].get<int>(), 0);
  bool checked = false;  // the layered pin is among the hinges the verification holds
  for (const json& h : v["hinges"])
    if ((h["owner"] == a && h["part"] == b) || (h["owner"] == b && h["part"] == a)) {
      checked = true;
      EXPECT_TRUE(h["held"].get<bool>() && h["attached"].get<bool>() && h["hole_clear"].get<bool>()) << h.dump();
    }
  EXPECT_TRUE(checked) << v["hinges"].dump();
  for (const json& d : r.summary["geometry"]["drives"]) EXPECT_TRUE(d["built"].get<bool>()) << d.dump();
}

// Other sizes than the default, where the outlines, the fins and the paths meet otherwise: the
// rack and pinion's slider meshed open at --size-mm 100 (a hole pinched where its fin runs
// along its outline) and printed a loose piece of fin at --size-mm 130 --axle-mm 4. Both
// print and verify, every part one closed solid.
TEST(ZooSizes, TheRackAndPinionPrintsAtOtherSizesAndAxles) {
  for (const char* args : {"--size-mm 100", "--size-mm 130 --axle-mm 4"}) {
    SCOPED_TRACE(args);
    const BuildRun r = build(test::source_dir() / "examples" / "zoo" / "rack-pinion.phn", args, 300);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.summary["verification"]["ok"].get<bool>());
    for (const auto& [name, part] : r.summary["geometry"]["parts"].items()) {
      EXPECT_TRUE(part["closed_manifold"].get<bool>()) << name;
      EXPECT_EQ(part["components"].get<int>(), 1) << name;
    }
  }
}

// A part inside a rigid partner is cut by the partner's outline; where a third part's path
// also carves the partner beside one of its pieces, that piece would print loose. Jansen's leg
// at --axle-mm 3 had one (P10, inside its rigid partners P8 and P9, cut off at level 7 by the
// path of P12, which P9 included): the verification refused it. The geometry now finds it
// itself, names the path, and lays out again with that inclusion forbidden; the leg prints.
TEST(ZooSizes, TheJansenLegWithThinnerAxlesKeepsEveryPieceOfItsRigidBodies) {
  const BuildRun r = build(test::source_dir() / "examples" / "zoo" / "jansen-leg.phn", "--axle-mm 3", 300);
  EXPECT_NE(r.err.find("P10 was split by the path of P12; laid out again"), std::string::npos) << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.summary["verification"]["ok"].get<bool>());
  for (const auto& [name, part] : r.summary["geometry"]["parts"].items()) EXPECT_TRUE(part["problems"].empty()) << name;
}

TEST(ZooFile, EveryMechanismIsPinned) {
  const ordered_json doc = load(zoo_golden());
  EXPECT_GE(zoo_scenes().size(), 24u) << "issue 15: at least 24 mechanisms";
  EXPECT_EQ(doc["zoo"].size(), zoo_scenes().size());
}

}  // namespace
}  // namespace mechfab
