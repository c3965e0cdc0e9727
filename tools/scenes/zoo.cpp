// The mechfab zoo generator: the list of mechanisms, its README and generate_zoo.
//
// The zoo is a test of mechfab on designs that were not made to suit it:
// rough boxes, circles and polygons, guides glued to the background, a motor,
// gravity on, and every collision layer set by hand.  There is no kinematic
// model here (cams, ratchets and Geneva wheels move by contact); before a
// file is written the scene is checked statically: ids, polygons, joints,
// four-bars, no overlap at rest of geoms that can collide, and the written
// text parses back to the same geoms and joints.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "generators.hpp"
#include "zoo.hpp"

#ifndef MECHFAB_SCENES_REPO_ROOT
#define MECHFAB_SCENES_REPO_ROOT "."
#endif

namespace mechfab::scenes {

std::vector<SceneEntry> zoo_all() {
  std::vector<SceneEntry> all;
  for (auto part : {zoo_sliders, zoo_linkages, zoo_gears, zoo_cams}) {
    for (SceneEntry& e : part()) {
      all.push_back(std::move(e));
    }
  }
  std::set<std::string> names;
  for (const SceneEntry& e : all) {
    if (!names.insert(e.name).second) {
      throw std::logic_error("zoo scene names must be unique: " + e.name);
    }
  }
  return all;
}

const std::map<std::string, std::string>& zoo_handle_notes() {
  // (none today: planetary's sun got its handle once its planets no longer
  // cut the top wall round the shaft)
  static const std::map<std::string, std::string> notes;
  return notes;
}

const std::map<std::string, std::string>& zoo_notes() {
  // one entry per mechanism that tests/golden/zoo.json pins as refused (none is, today)
  static const std::map<std::string, std::string> notes;
  return notes;
}

namespace {

using nlohmann::json;

// Python str() of a JSON value as json.load returns it (int, float, str, None, bool).
std::string py_str(const json& v) {
  if (v.is_null()) {
    return "None";
  }
  if (v.is_boolean()) {
    return v.get<bool>() ? "True" : "False";
  }
  if (v.is_number_integer()) {
    return v.dump();
  }
  if (v.is_number_float()) {
    const double x = v.get<double>();
    if (std::isnan(x)) {
      return "nan";
    }
    if (std::isinf(x)) {
      return x > 0 ? "inf" : "-inf";
    }
    // repr(float): shortest round-trip digits, exponent form outside 1e-4 <= |x| < 1e16
    const std::string digits = fmt::format("{:e}", x);  // only for the exponent
    const int exp10 = std::stoi(digits.substr(digits.find('e') + 1));
    if (x != 0.0 && (exp10 < -4 || exp10 >= 16)) {
      std::string s = fmt::format("{}", x);
      if (s.find('e') == std::string::npos) {
        s = fmt::format("{:e}", x);
      }
      return s;
    }
    std::string s = fmt::format("{}", x);
    if (s.find_first_of(".e") == std::string::npos) {
      s += ".0";
    }
    return s;
  }
  if (v.is_string()) {
    return v.get<std::string>();
  }
  return v.dump();
}

// Python "%d" of a JSON number (floats truncate).
std::string py_d(const json& v) {
  if (v.is_number_float()) {
    return fmt::format("{}", static_cast<long long>(v.get<double>()));
  }
  if (v.is_boolean()) {
    return v.get<bool>() ? "1" : "0";
  }
  return v.dump();
}

// Python "%.2f" of a JSON number.
std::string py_2f(const json& v) { return fmt::format("{:.2f}", v.get<double>()); }

// dict.get(key, default) for a JSON object.
const json& get_or(const json& obj, const std::string& key, const json& fallback) {
  if (obj.is_object()) {
    const auto it = obj.find(key);
    if (it != obj.end()) {
      return *it;
    }
  }
  return fallback;
}

// What the build does with one mechanism, from tests/golden/zoo.json (what the
// zoo test pins) and, for a refusal, the maker's explanation in zoo_notes().
std::string outcome_text(const std::string& name, const json* pinned,
                         const std::map<std::string, std::string>& notes) {
  if (pinned == nullptr) {
    return "not pinned yet (run the zoo test with MECHFAB_UPDATE_GOLDEN=1)";
  }
  const json& p = *pinned;
  static const json empty_obj = json::object();
  static const json null_v = nullptr;
  static const json zero = 0;
  static const json nan_v = std::nan("");
  static const json empty_list = json::array();
  if (p.at("exit") == 0) {
    const json& v = get_or(p, "verification", empty_obj);
    const json& levels = get_or(get_or(p, "layout", empty_obj), "levels", null_v);
    std::string text = fmt::format("prints and verifies: {} parts on {} levels, smallest clearance {} mm",
                                   py_d(get_or(p, "parts", zero)), py_str(levels),
                                   py_2f(get_or(v, "min_clearance_mm", nan_v)));
    const json& drives = get_or(p, "drives", empty_list);
    bool all_built = true;
    for (const json& d : drives) {
      all_built = all_built && d.at("built").get<bool>();
    }
    if (!drives.empty() && all_built) {
      std::string parts;
      for (const json& d : drives) {
        parts += (parts.empty() ? "" : ", ") + py_str(d.at("part"));
      }
      text += "; turned by a knob with a crank pin above the top wall (" + parts + ")";
    } else if (!drives.empty()) {
      const auto& hn = zoo_handle_notes();
      const auto it = hn.find(name);
      text += "; no handle" + (it != hn.end() ? ": " + it->second : std::string());
    }
    return text;
  }
  std::string text = "refused (exit " + py_d(p.at("exit")) + "): " + py_str(p.at("outcome"));
  const auto it = notes.find(name);
  if (it != notes.end()) {
    text += ". " + it->second;
  }
  return text;
}

// examples/zoo/README.md for the scenes written, with the pinned outcomes.
void write_readme(const std::vector<Design>& scenes, const std::string& out_dir,
                  const std::string& golden) {
  json pinned = json::object();
  if (std::filesystem::exists(golden)) {
    std::ifstream f(golden, std::ios::binary);
    const json data = json::parse(f);
    pinned = get_or(data, "zoo", json::object());
  }
  size_t built = 0;
  for (const Design& sc : scenes) {
    const auto it = pinned.find(sc.name);
    if (it != pinned.end() && it->is_object() && it->contains("exit") && it->at("exit") == 0) {
      ++built;
    }
  }
  std::vector<std::string> lines = {
      "# The mechfab zoo", "",
      "Classic mechanisms drawn as an Algodoo user draws them (rough shapes, glued "
      "guides, one motor, gravity on, collision layers set by hand). They are made by "
      "`build/mechfab-scenes zoo` (static checks only: the motion is Box2D's, in "
      "mechfab); do not edit them by hand. `tests/golden/zoo.json` pins what "
      "`mechfab build` does with each (tests/e2e/outcomes_test.cpp, label `zoo`); the "
      "last column is written from it.",
      "",
      fmt::format("{} of {} build and verify with the defaults.", built, scenes.size()),
      "",
      "| file | what it is | what the build does with it |",
      "| --- | --- | --- |"};
  for (const Design& sc : scenes) {
    const auto it = pinned.find(sc.name);
    const json* p = it == pinned.end() ? nullptr : &*it;
    lines.push_back(fmt::format("| `{}.phn` | {} | {} |", sc.name, sc.comment,
                                outcome_text(sc.name, p, zoo_notes())));
  }
  lines.emplace_back("");
  std::string text;
  for (size_t i = 0; i < lines.size(); ++i) {
    text += (i > 0 ? "\n" : "") + lines[i];
  }
  write_text_file(out_dir + "/README.md", text);
}

// The zoo's checks: those of the examples that need no kinematic sweep.
Errors static_check(Design& sc) {
  Errors errors;
  sc.finish();
  check_ids(sc, errors);
  check_polygons(sc, errors);
  check_joints(sc, errors);
  check_fourbars(sc, errors);
  const RestShapes rest = rest_shapes(sc);
  for (const Geom& g : sc.geoms) {
    if (!g.collide) {
      errors.push_back(g.name + ": collideSet not set (the zoo sets every layer by hand)");
    }
  }
  if (errors.empty()) {
    check_rest_overlaps(sc, rest, errors);
  }
  return errors;
}

// os.path.normpath for the output directory (no trailing slash).
std::string normalized_dir(const std::string& dir) {
  std::string s = std::filesystem::path(dir).lexically_normal().string();
  while (s.size() > 1 && s.back() == '/') {
    s.pop_back();
  }
  return s.empty() ? "." : s;
}

}  // namespace

int generate_zoo(const std::string& out_dir_in, const std::set<std::string>& only,
                 const std::string& golden_in) {
  const std::string out_dir = normalized_dir(out_dir_in);
  const std::string golden =
      golden_in.empty() ? std::string(MECHFAB_SCENES_REPO_ROOT) + "/tests/golden/zoo.json" : golden_in;
  std::filesystem::create_directories(out_dir);
  std::vector<Design> built;
  std::vector<std::string> failed;
  for (const SceneEntry& entry : zoo_all()) {
    if (!only.empty() && only.count(entry.name) == 0) {
      continue;
    }
    const std::string path = out_dir + "/" + entry.name + ".phn";
    Errors errors;
    std::optional<Design> sc;
    try {
      sc.emplace(entry.make());
      if (sc->name != entry.name) {
        throw std::logic_error("scene " + entry.name + " is named " + sc->name);
      }
      errors = static_check(*sc);
      if (errors.empty()) {
        const std::string text = write_phn(*sc);
        write_text_file(path, text);
        check_readback(*sc, text, errors);
        write_sidecar(*sc, out_dir);
      }
    } catch (const std::exception& ex) {
      errors.push_back(std::string("exception: ") + ex.what());
    }
    if (!errors.empty()) {
      failed.push_back(entry.name);
      for (const std::string& e : errors) {
        fmt::print("{}: ERROR: {}\n", entry.name, e);
      }
      std::error_code ec;
      std::filesystem::remove(path, ec);  // never leave a file that failed its checks
    } else {
      fmt::print("{:<28} {:3} geoms {:3} joints\n", entry.name, sc->geoms.size(), sc->joints.size());
      built.push_back(std::move(*sc));
    }
  }
  if (only.empty()) {
    write_readme(built, out_dir, golden);
  }
  if (!failed.empty()) {
    std::string names;
    for (const std::string& n : failed) {
      names += (names.empty() ? "" : ", ") + n;
    }
    fmt::print("FAILED: {}\n", names);
    return 1;
  }
  return 0;
}

}  // namespace mechfab::scenes
