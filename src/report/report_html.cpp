// The HTML report: one file, no network. Design choices:
//  - Pictures (SVG, PNG) are <img> elements with base64 data: URIs instead of inline <svg>:
//    an SVG written from a user's scene can then neither break the page's markup nor run
//    script, whatever it holds, and needs no escaping of its own.
//  - The 3D data is one JSON block (<script type="application/json">) read by JSON.parse;
//    meshes and poses inside it are base64 little-endian typed arrays (Float32 positions,
//    Uint16 indices where the vertex count allows, else Uint32; Float32 x, y, angle per
//    frame), about a third of the size of JSON number arrays and decoded without parsing.
//    Every '<', '>' and '&' in that JSON is a \u escape (they occur only inside JSON
//    strings), so no "</script" or "<!--" can appear in the block.
//  - The tables, lists and part check boxes are written here as HTML, so the report reads
//    without JavaScript; the viewer script only wires them to the 3D view.
//  - three.js r147 is the last release with both build/three.min.js and the classic
//    examples/js/OrbitControls.js: two plain scripts over the THREE global that can be
//    inlined as they are. Later releases ship ES modules only, which import each other by
//    URL and would need an import map or blob: URLs to inline.
#include "mechfab/report.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <numbers>
#include <optional>
#include <set>
#include <string_view>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "report_js.hpp"

namespace mechfab {
namespace {

using json = nlohmann::json;

// Valid UTF-8 with the C0 controls other than tab, line feed and carriage return removed:
// each invalid byte (or control) becomes U+FFFD, so names from a scene file cannot make the
// page or its JSON invalid.
std::string clean_utf8(std::string_view s) {
  static constexpr std::string_view kReplacement = "\xEF\xBF\xBD";
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 && c != '\t' && c != '\n' && c != '\r')
        out += kReplacement;
      else
        out += static_cast<char>(c);
      ++i;
      continue;
    }
    std::size_t len = 0;
    std::uint32_t cp = 0;
    if (c >= 0xC2 && c <= 0xDF) { len = 2; cp = c & 0x1Fu; }
    else if (c >= 0xE0 && c <= 0xEF) { len = 3; cp = c & 0x0Fu; }
    else if (c >= 0xF0 && c <= 0xF4) { len = 4; cp = c & 0x07u; }
    bool ok = len > 0 && i + len <= s.size();
    for (std::size_t k = 1; ok && k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      ok = (d & 0xC0u) == 0x80u;
      cp = (cp << 6) | (d & 0x3Fu);
    }
    // Overlong forms, surrogates and code points past U+10FFFF are invalid too.
    ok = ok && !(len == 3 && cp < 0x800) && !(len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) &&
         !(cp >= 0xD800 && cp <= 0xDFFF);
    if (ok) {
      out.append(s.substr(i, len));
      i += len;
    } else {
      out += kReplacement;
      ++i;
    }
  }
  return out;
}

// HTML text and attribute values (always double-quoted here).
std::string esc(std::string_view s) {
  const std::string clean = clean_utf8(s);
  std::string out;
  out.reserve(clean.size() + clean.size() / 8);
  for (const char c : clean) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(std::string_view bytes) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16 |
                            static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8 |
                            static_cast<unsigned char>(bytes[i + 2]);
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += kDigits[(v >> 6) & 63];
    out += kDigits[v & 63];
  }
  if (const std::size_t rest = bytes.size() - i; rest > 0) {
    std::uint32_t v = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (rest == 2) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += rest == 2 ? kDigits[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// Little-endian bytes whatever the host: typed arrays in every browser in use are
// little-endian.
void put_u32(std::string& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out += static_cast<char>((v >> (8 * k)) & 0xFFu);
}
void put_u16(std::string& out, std::uint16_t v) {
  out += static_cast<char>(v & 0xFFu);
  out += static_cast<char>(v >> 8);
}
void put_f32(std::string& out, double v) { put_u32(out, std::bit_cast<std::uint32_t>(static_cast<float>(v))); }

std::string css_hex(const Color& c) {
  const auto byte = [](double v) {
    return static_cast<int>(std::lround(std::clamp(std::isfinite(v) ? v : 1.0, 0.0, 1.0) * 255.0));
  };
  return fmt::format("#{:02x}{:02x}{:02x}", byte(c[0]), byte(c[1]), byte(c[2]));
}

// JSON safe to embed in a <script> element: see the note at the top of the file.
std::string script_json(const json& j) {
  const std::string text = j.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size() + 64);
  for (const char c : text) {
    switch (c) {
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default: out += c;
    }
  }
  return out;
}

// The colours the viewer shows: the design's own where they differ, spread where two parts'
// colours are too close to tell apart (frogger: 18 of 24 parts shared a colour). Fixed parts
// keep theirs. A clash gets the first hue, in golden-angle steps, far enough from every
// colour kept so far.
std::vector<Color> distinct_colours(const std::vector<ReportPart>& parts) {
  constexpr double kApart = 0.18;  // RGB distance (0..√3) below which two colours read as one
  auto dist = [](const Color& a, const Color& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); };
  auto hsl = [](double h, double sat, double l) {  // h in turns
    auto f = [&](double n) {
      const double k = std::fmod(n + h * 12.0, 12.0), a = sat * std::min(l, 1.0 - l);
      return l - a * std::max(-1.0, std::min({k - 3.0, 9.0 - k, 1.0}));
    };
    return Color{f(0.0), f(8.0), f(4.0), 1.0};
  };
  std::vector<Color> out;  // the colours kept so far
  double hue = 0.07;
  for (const ReportPart& p : parts) {
    Color c = p.color;
    const bool clash = std::any_of(out.begin(), out.end(), [&](const Color& k) { return dist(k, c) < kApart; });
    if (clash && !p.fixed) {
      for (int tries = 0; tries < 64; ++tries) {
        hue = std::fmod(hue + 0.6180339887498949, 1.0);
        const Color candidate = hsl(hue, 0.65, tries % 2 ? 0.42 : 0.58);
        if (std::none_of(out.begin(), out.end(), [&](const Color& k) { return dist(k, candidate) < kApart; }) ||
            tries == 63) {
          c = {candidate[0], candidate[1], candidate[2], p.color[3]};
          break;
        }
      }
    }
    out.push_back(c);
  }
  return out;
}

json part_json(const ReportPart& p, const Color& colour, std::size_t frames) {
  const std::size_t nv = p.mesh.vertices.size();
  std::string positions;
  positions.reserve(nv * 12);
  for (const Vec3& v : p.mesh.vertices) {
    put_f32(positions, v.x);
    put_f32(positions, v.y);
    put_f32(positions, v.z);
  }
  const bool small = nv <= 65536;
  std::string indices;
  indices.reserve(p.mesh.triangles.size() * (small ? 6 : 12));
  std::size_t triangles = 0;
  for (const auto& t : p.mesh.triangles) {
    if (std::ranges::any_of(t, [nv](int i) { return i < 0 || static_cast<std::size_t>(i) >= nv; })) continue;
    for (const int i : t) {
      if (small)
        put_u16(indices, static_cast<std::uint16_t>(i));
      else
        put_u32(indices, static_cast<std::uint32_t>(i));
    }
    ++triangles;
  }
  // The viewer holds the last pose past the end of the list, so more than one per frame
  // (or than one for a still view) would be dead weight.
  const std::size_t pose_count = std::min(p.poses.size(), std::max<std::size_t>(frames, 1));
  std::string poses;
  poses.reserve(pose_count * 12);
  for (std::size_t k = 0; k < pose_count; ++k) {
    put_f32(poses, p.poses[k].x_m);
    put_f32(poses, p.poses[k].y_m);
    put_f32(poses, p.poses[k].angle_rad);
  }
  const double alpha = std::isfinite(p.color[3]) ? std::clamp(p.color[3], 0.05, 1.0) : 1.0;
  return json{{"name", clean_utf8(p.name)},
              {"color", css_hex(colour)},
              {"opacity", alpha},
              {"fixed", p.fixed},
              {"vertices", nv},
              {"triangles", triangles},
              {"index_bytes", small ? 2 : 4},
              {"positions", base64(positions)},
              {"indices", base64(indices)},
              {"poses", base64(poses)}};
}

// --- summary.json ----------------------------------------------------------------------

struct StageRow {
  std::string name, status, message;
  std::optional<double> ms;
};

struct SummaryView {
  bool present = false;
  bool readable = false;
  std::string status;
  std::string not_fabricable;
  std::vector<StageRow> rows;
  std::vector<std::string> warnings;
  std::vector<std::string> problems;  // "where: what"
  // The "what to print" card.
  std::vector<std::string> outputs;   // files written beside the report
  std::optional<double> min_clearance_mm, footprint_x_mm, footprint_y_mm, volume_mm3;
  std::vector<std::string> drives;    // how the print is turned, in words
  // An infeasible layout: the sets of design changes after which one exists.
  std::vector<std::vector<std::string>> repairs;
  // Any other refusal: what to change, one sentence each (summary.json `refusal`).
  std::vector<std::string> what_to_change;
  // What needs the slicer's supports in place: the overhanging area by part, largest first.
  std::vector<std::pair<std::string, double>> overhangs_mm2;
  // `--estimate-print`: PrusaSlicer's words on the print, or why it has none.
  std::optional<double> print_time_s, slicer_filament_mm, slicer_filament_g, slicer_support_cm3;
  bool slicer_supports = false;  // sliced with the supports it generates
  std::string slicer, estimate_skipped;
};

std::string json_text(const json& j) { return j.is_string() ? j.get<std::string>() : j.dump(-1, ' ', false, json::error_handler_t::replace); }

// Every "warnings" list anywhere in the document, and the lists that name what went wrong
// (a part's or the chassis' "problems", the layout's "conflict", invariant violations) with
// where they were found.
void collect_lists(const json& j, const std::string& where, SummaryView& v) {
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      const std::string here = where.empty() ? key : where + "." + key;
      if (value.is_array() && key == "warnings") {
        for (const json& w : value) v.warnings.push_back(json_text(w));
      } else if (value.is_array() && (key == "problems" || key == "conflict" || key == "invariant_violations")) {
        for (const json& w : value) v.problems.push_back(fmt::format("{}: {}", here, json_text(w)));
      } else {
        collect_lists(value, here, v);
      }
    }
  } else if (j.is_array()) {
    for (const json& e : j) collect_lists(e, where, v);
  }
}

SummaryView read_summary(const std::string& text) {
  SummaryView v;
  v.present = !text.empty();
  if (!v.present) return v;
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return v;
  v.readable = true;
  if (auto it = doc.find("status"); it != doc.end()) v.status = json_text(*it);
  if (auto it = doc.find("not_fabricable"); it != doc.end()) v.not_fabricable = json_text(*it);
  const json timings = doc.contains("timings_ms") && doc["timings_ms"].is_object() ? doc["timings_ms"] : json::object();
  std::set<std::string> seen;
  if (auto it = doc.find("stages"); it != doc.end() && it->is_array()) {
    for (const json& s : *it) {
      if (!s.is_object()) continue;
      StageRow r;
      r.name = s.contains("name") ? json_text(s["name"]) : "";
      r.status = s.contains("status") ? json_text(s["status"]) : "";
      r.message = s.contains("message") ? json_text(s["message"]) : "";
      if (auto t = timings.find(r.name); t != timings.end() && t->is_number()) r.ms = t->get<double>();
      seen.insert(r.name);
      v.rows.push_back(std::move(r));
    }
  }
  // Timed steps that are not stages of their own (orient, solve, export, total).
  for (const auto& [key, value] : timings.items())
    if (!seen.contains(key) && value.is_number()) v.rows.push_back({key, "", "", value.get<double>()});
  collect_lists(doc, "", v);
  auto overhang = [&](const std::string& name, const json& j) {
    if (j.is_object() && j.contains("overhang_area_mm2") && j["overhang_area_mm2"].is_number() &&
        j["overhang_area_mm2"].get<double>() > 0.0)
      v.overhangs_mm2.emplace_back(name, j["overhang_area_mm2"].get<double>());
  };
  if (doc.contains("geometry") && doc["geometry"].is_object() && doc["geometry"].contains("parts") &&
      doc["geometry"]["parts"].is_object())
    for (const auto& [name, p] : doc["geometry"]["parts"].items()) overhang(name, p);
  if (doc.contains("chassis")) overhang("chassis", doc["chassis"]);
  std::stable_sort(v.overhangs_mm2.begin(), v.overhangs_mm2.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  if (doc.contains("layout") && doc["layout"].is_object())
    if (auto it = doc["layout"].find("repairs"); it != doc["layout"].end() && it->is_array())
      for (const json& set : *it) {
        std::vector<std::string> changes;
        if (set.is_array())
          for (const json& c : set) changes.push_back(json_text(c));
        if (!changes.empty()) v.repairs.push_back(std::move(changes));
      }
  if (auto it = doc.find("outputs"); it != doc.end() && it->is_array())
    for (const json& o : *it)
      if (o.is_string()) v.outputs.push_back(o.get<std::string>());
  auto number = [](const json& j, const char* a, const char* b) -> std::optional<double> {
    if (!j.contains(a) || !j[a].is_object() || !j[a].contains(b) || !j[a][b].is_number()) return std::nullopt;
    return j[a][b].get<double>();
  };
  v.min_clearance_mm = number(doc, "verification", "min_clearance_mm");
  if (doc.contains("verification") && doc["verification"].is_object()) {
    const json& f = doc["verification"].value("footprint_mm", json());
    if (f.is_array() && f.size() == 2 && f[0].is_number() && f[1].is_number()) {
      v.footprint_x_mm = f[0].get<double>();
      v.footprint_y_mm = f[1].get<double>();
    }
  }
  double volume = 0.0;
  bool any = false;
  if (doc.contains("geometry") && doc["geometry"].is_object()) {
    const json& g = doc["geometry"];
    if (g.contains("parts") && g["parts"].is_object())
      for (const auto& [name, part] : g["parts"].items())
        if (part.is_object() && part.contains("volume_mm3") && part["volume_mm3"].is_number())
          volume += part["volume_mm3"].get<double>(), any = true;
    if (g.contains("drives") && g["drives"].is_array())
      for (const json& d : g["drives"]) {
        if (!d.is_object() || !d.value("built", false)) continue;
        const std::string part = d.contains("part") ? json_text(d["part"]) : "?";
        v.drives.push_back(json_text(d.value("kind", json("handle"))) == "socket"
                               ? fmt::format("{} has a socket for an N20 gear motor's 3 mm D-shaft on top: push the "
                                             "motor into its mount on the chassis.",
                                             part)
                               : fmt::format("Turn it by the knob on {}, above the chassis.", part));
      }
  }
  if (auto c = number(doc, "chassis", "volume_mm3")) volume += *c, any = true;
  if (any) v.volume_mm3 = volume;
  if (auto it = doc.find("refusal"); it != doc.end() && it->is_object() && it->contains("what_to_change") &&
                                     (*it)["what_to_change"].is_array())
    for (const json& w : (*it)["what_to_change"]) v.what_to_change.push_back(json_text(w));
  if (auto it = doc.find("print_estimate"); it != doc.end() && it->is_object()) {
    if (auto t = number(doc, "print_estimate", "print_time_s")) v.print_time_s = t;
    if (auto f = number(doc, "print_estimate", "filament_mm")) v.slicer_filament_mm = f;
    if (auto g = number(doc, "print_estimate", "filament_g_pla")) v.slicer_filament_g = g;
    v.slicer_support_cm3 = number(doc, "print_estimate", "support_cm3");
    if (it->contains("profile") && (*it)["profile"].is_string())
      v.slicer_supports = (*it)["profile"].get<std::string>().find("with the supports") != std::string::npos;
    if (it->contains("slicer") && (*it)["slicer"].is_string()) v.slicer = (*it)["slicer"].get<std::string>();
    if (it->contains("skipped") && (*it)["skipped"].is_string()) v.estimate_skipped = (*it)["skipped"].get<std::string>();
  }
  return v;
}

// --- HTML pieces -----------------------------------------------------------------------

// A legend under a figure: each entry a colour sample (a CSS background) and its meaning.
std::string legend(std::initializer_list<std::pair<std::string_view, std::string_view>> entries) {
  std::string out = "<p class=\"legend\">";
  for (const auto& [css, words] : entries)
    fmt::format_to(std::back_inserter(out), "<span><i style=\"{}\"></i>{}</span>", css, words);
  return out + "</p>\n";
}

void image_section(std::string& out, std::string_view id, std::string_view heading, std::string_view what,
                   const std::string& svg, const std::string& key = {}) {
  fmt::format_to(std::back_inserter(out), "<section id=\"{}\">\n<h2>{}</h2>\n", id, heading);
  if (svg.empty())
    fmt::format_to(std::back_inserter(out), "<p class=\"missing\">{}: not produced.</p>\n", what);
  else
    fmt::format_to(std::back_inserter(out), "<img class=\"figure\" alt=\"{}\" src=\"data:image/svg+xml;base64,{}\">\n{}",
                   esc(what), base64(svg), key);
  out += "</section>\n";
}

void list_items(std::string& out, const std::vector<std::string>& lines) {
  out += "<ul>\n";
  for (const std::string& l : lines) fmt::format_to(std::back_inserter(out), "<li>{}</li>\n", esc(l));
  out += "</ul>\n";
}

std::string_view status_class(std::string_view status) {
  if (status == "done") return "ok";
  if (status == "failed" || status == "not_fabricable") return "bad";
  if (status.empty()) return "none";
  return "todo";
}

std::string status_words(std::string_view status) {
  std::string s(status);
  std::ranges::replace(s, '_', ' ');
  return s;
}

constexpr std::string_view kStyle = R"css(
:root { color-scheme: light; --ink: #1f2933; --muted: #616e7c; --line: #d9dee4; --card: #ffffff; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: var(--ink); background: #eef1f4; }
header { padding: 18px 24px 8px; background: #22303c; color: #fff; }
header h1 { margin: 0 0 4px; font-size: 22px; overflow-wrap: anywhere; }
header nav { display: flex; flex-wrap: wrap; gap: 2px 14px; }
header nav a { color: #cfe3ff; text-decoration: none; }
header p { margin: 4px 0 10px; }
main { max-width: 1240px; margin: 0 auto; padding: 16px; }
section { background: var(--card); border: 1px solid var(--line); border-radius: 8px; padding: 12px 18px 16px; margin: 0 0 16px; }
h2 { font-size: 18px; margin: 4px 0 10px; }
h3 { font-size: 15px; margin: 12px 0 6px; }
.missing, .note { color: var(--muted); font-style: italic; }
.figure { max-width: 100%; height: auto; border: 1px solid var(--line); background: #fff; }
img.preview { display: block; max-width: 100%; height: auto; border: 1px solid var(--line); border-radius: 6px; margin: 0 0 8px; }
.density { image-rendering: pixelated; max-width: 100%; height: auto; border: 1px solid var(--line); }
.legend { display: flex; flex-wrap: wrap; gap: 4px 16px; font-size: 13px; color: var(--muted); margin: 6px 0 0; }
.legend span { display: inline-flex; align-items: center; gap: 6px; }
.legend i { display: inline-block; width: 18px; height: 12px; box-sizing: border-box; }
table { border-collapse: collapse; width: 100%; }
th, td { text-align: left; padding: 4px 10px; border-bottom: 1px solid var(--line); vertical-align: top; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
.badge { display: inline-block; padding: 0 8px; border-radius: 10px; font-size: 13px; }
.badge.ok { background: #d7f5dd; color: #11602b; }
.badge.bad { background: #fde0e0; color: #8a1c1c; }
.badge.todo { background: #eceff3; color: #4a5561; }
.badge.none { display: none; }
ul { margin: 4px 0; padding-left: 22px; }
li { overflow-wrap: anywhere; }
.viewer { display: flex; gap: 14px; flex-wrap: wrap; }
.stage3d { flex: 1 1 640px; min-width: 320px; }
#view3d-canvas { display: block; width: 100%; height: 60vh; min-height: 360px; border: 1px solid var(--line); border-radius: 6px; background: #f3f4f6; touch-action: none; }
.controls { display: flex; align-items: center; gap: 8px 10px; margin: 0 0 8px; flex-wrap: wrap; }
.canvas-wrap { position: relative; }
#view3d-scale { position: absolute; left: 12px; bottom: 10px; font-size: 12px; color: #333; pointer-events: none; }
#view3d-scale span { display: block; height: 6px; border: 2px solid #333; border-top: none; margin-bottom: 2px; }
#view3d-picked { font-weight: 600; min-width: 6em; }
fieldset.parts button.solo { margin-left: auto; font-size: 12px; padding: 0 6px; }
.controls input[type=range] { flex: 1 1 240px; }
#view3d-frame { font-variant-numeric: tabular-nums; color: var(--muted); min-width: 15em; }
fieldset.parts { flex: 0 1 260px; border: 1px solid var(--line); border-radius: 6px; margin: 0; max-height: 60vh; overflow: auto; }
fieldset.parts label { display: flex; align-items: center; gap: 6px; overflow-wrap: anywhere; }
.swatch { flex: none; width: 14px; height: 14px; border-radius: 3px; border: 1px solid rgba(0,0,0,.35); }
pre { white-space: pre-wrap; overflow-wrap: anywhere; font-size: 12px; background: #f6f8fa; padding: 8px; border-radius: 6px; max-height: 480px; overflow: auto; }
ol.steps { display: flex; flex-wrap: wrap; gap: 12px; padding-left: 0; list-style-position: inside; }
ol.steps li { flex: 0 1 360px; }
ol.steps img.step { display: block; max-width: 100%; height: auto; border: 1px solid var(--line); border-radius: 6px; }
ol.steps p { margin: 4px 0 0; }
footer { max-width: 1240px; margin: 0 auto; padding: 0 16px 24px; color: var(--muted); font-size: 13px; }
)css";

// The viewer: reads #mechfab-data, builds one group per part, moves them through the frames.
constexpr std::string_view kViewer = R"js(
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('mechfab-data').textContent);
  var canvas = document.getElementById('view3d-canvas');
  var note = document.getElementById('view3d-note');
  var probe = document.createElement('canvas');
  if (!(probe.getContext('webgl2') || probe.getContext('webgl'))) {
    note.textContent = 'The 3D view needs WebGL, which this browser does not offer; the rest of the report does not need it.';
    return;
  }
  function bytes(b64) {
    var bin = atob(b64), out = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
    return out.buffer;
  }
  var renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  var scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf3f4f6);
  var camera = new THREE.PerspectiveCamera(35, 1, 0.1, 1e6);
  camera.up.set(0, 0, 1);  // mechfab's z is up, from the build plate
  scene.add(camera);
  var hemi = new THREE.HemisphereLight(0xffffff, 0x6b7785, 0.85);
  hemi.position.set(0, 0, 1);
  scene.add(hemi);
  var sun = new THREE.DirectionalLight(0xffffff, 0.65);
  sun.position.set(0.4, 0.8, 1.0);
  camera.add(sun);  // a light that follows the camera keeps every side readable

  var times = data.frames;
  var nFrames = times.length;
  var parts = data.parts.map(function (p) {
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(bytes(p.positions)), 3));
    var ib = bytes(p.indices);
    g.setIndex(new THREE.BufferAttribute(p.index_bytes === 2 ? new Uint16Array(ib) : new Uint32Array(ib), 1));
    g.computeBoundingBox();
    var m = new THREE.MeshStandardMaterial({ color: p.color, flatShading: true, roughness: 0.8, metalness: 0.0,
                                             transparent: p.opacity < 1, opacity: p.opacity });
    var group = new THREE.Group();
    var mesh = new THREE.Mesh(g, m);
    group.add(mesh);
    scene.add(group);
    return { group: group, mesh: mesh, material: m, name: p.name, fixed: p.fixed, opacity: p.opacity,
             box: g.boundingBox, poses: new Float32Array(bytes(p.poses)), positions: g.attributes.position.array,
             index: g.index.array };
  });
  var dirty = true, renders = 0;  // drawn only when something changed
  function redraw() { dirty = true; }

  function place(part, f) {
    var n = part.poses.length / 3;
    if (n === 0) return;
    var k = 3 * Math.min(f, n - 1);
    part.group.position.set(part.poses[k], part.poses[k + 1], 0);
    part.group.rotation.z = part.poses[k + 2];
  }

  // The box the mechanism sweeps over the whole motion, to aim the camera and lay the grid.
  var world = new THREE.Box3();
  var corner = new THREE.Vector3();
  parts.forEach(function (part) {
    if (part.box.isEmpty()) return;
    var n = Math.max(1, part.poses.length / 3);
    for (var f = 0; f < n; ++f) {
      place(part, f);
      part.group.updateMatrixWorld(true);
      for (var c = 0; c < 8; ++c) {
        corner.set(c & 1 ? part.box.max.x : part.box.min.x, c & 2 ? part.box.max.y : part.box.min.y,
                   c & 4 ? part.box.max.z : part.box.min.z);
        world.expandByPoint(corner.applyMatrix4(part.group.matrixWorld));
      }
    }
  });
  if (world.isEmpty()) world.set(new THREE.Vector3(-50, -50, 0), new THREE.Vector3(50, 50, 10));
  var center = world.getCenter(new THREE.Vector3());
  var radius = Math.max(world.getSize(new THREE.Vector3()).length() / 2, 1);
  var extent = Math.max(world.max.x - world.min.x, world.max.y - world.min.y);
  var cell = Math.pow(10, Math.floor(Math.log10(Math.max(extent, 1) / 4)));
  var cells = Math.min(200, Math.ceil(1.4 * extent / cell / 2) * 2);
  var grid = new THREE.GridHelper(cells * cell, cells, 0xaab2bd, 0xd5dae0);
  grid.rotation.x = Math.PI / 2;  // GridHelper lies in xz; mechfab's floor is xy
  grid.position.set(center.x, center.y, world.min.z - 0.01 * radius);
  scene.add(grid);

  var controls = new THREE.OrbitControls(camera, canvas);
  controls.enableDamping = false;
  controls.addEventListener('change', redraw);
  var views = { 'three-quarter': [0.55, -1.0, 0.75], top: [0, -1e-3, 1], front: [0, -1, 1e-3] };
  function setView(name) {
    var d = views[name] || views['three-quarter'];
    var dist = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.05;
    camera.position.copy(center).add(new THREE.Vector3(d[0], d[1], d[2]).normalize().multiplyScalar(dist));
    camera.near = dist / 100;
    camera.far = dist * 20;
    camera.updateProjectionMatrix();
    controls.target.copy(center);
    controls.update();
    redraw();
  }
  function resetView() { setView('three-quarter'); }
  Array.prototype.forEach.call(document.querySelectorAll('button.view-preset'), function (b) {
    b.addEventListener('click', function () { setView(b.dataset.view); });
  });

  // A scale bar: a round length of millimetres at the distance of the orbit's centre.
  var scaleBar = document.getElementById('view3d-scale');
  function updateScale() {
    var h = canvas.clientHeight;
    if (!scaleBar || h === 0) return;
    var mmPerPx = 2 * camera.position.distanceTo(controls.target) * Math.tan(THREE.MathUtils.degToRad(camera.fov / 2)) / h;
    var want = 100 * mmPerPx, step = Math.pow(10, Math.floor(Math.log10(want))), len = step;
    [1, 2, 5, 10].forEach(function (k) { if (k * step <= want * 1.5) len = k * step; });
    scaleBar.firstChild.style.width = (len / mmPerPx).toFixed(0) + 'px';
    scaleBar.lastChild.textContent = (len >= 1 ? len.toFixed(0) : len.toPrecision(1)) + ' mm';
  }

  function resize() {
    var w = canvas.clientWidth, h = canvas.clientHeight;
    if (w === 0 || h === 0) return;
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    redraw();
  }
  resize();
  resetView();
  new ResizeObserver(resize).observe(canvas);

  var play = document.getElementById('view3d-play');
  var scrub = document.getElementById('view3d-scrub');
  var label = document.getElementById('view3d-frame');
  var speedBox = document.getElementById('view3d-speed');
  var t0 = nFrames ? times[0] : 0;
  var duration = nFrames ? times[nFrames - 1] - t0 : 0;
  var timed = duration > 0;
  for (var i = 1; i < nFrames && timed; ++i) timed = times[i] >= times[i - 1];
  var frame = 0, clock = 0, playing = nFrames > 1;
  scrub.max = String(Math.max(0, nFrames - 1));

  function frameAt(t) {  // the last frame at or before time t
    var lo = 0, hi = nFrames - 1;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (times[mid] - t0 <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function show(f) {
    if (f !== frame) redraw();
    frame = f;
    parts.forEach(function (part) { place(part, f); });
    scrub.value = String(f);
    label.textContent = nFrames ? 'frame ' + (f + 1) + ' / ' + nFrames + ', t = ' + times[f].toFixed(3) + ' s'
                                : 'no motion recorded: parts at rest';
  }
  function setPlaying(on) {
    playing = on && nFrames > 1;
    play.textContent = playing ? 'Pause' : 'Play';
  }
  play.disabled = nFrames < 2;
  scrub.disabled = nFrames < 2;
  play.addEventListener('click', function () { setPlaying(!playing); });
  scrub.addEventListener('input', function () {
    setPlaying(false);
    show(Number(scrub.value));
    clock = nFrames ? times[frame] - t0 : 0;
  });
  document.getElementById('view3d-reset').addEventListener('click', resetView);
  var boxes = Array.prototype.slice.call(document.querySelectorAll('input.part-toggle'));
  var chassisMode = document.getElementById('view3d-chassis');
  function applyVisibility() {
    var mode = chassisMode ? chassisMode.value : 'ghost';
    boxes.forEach(function (box) {
      var part = parts[Number(box.dataset.part)];
      if (!part) return;
      part.group.visible = box.checked && !(part.fixed && mode === 'hidden');
      if (part.fixed) {
        part.material.opacity = mode === 'solid' ? 1 : Math.min(part.opacity, 0.3);
        part.material.transparent = mode !== 'solid';
        part.material.depthWrite = mode === 'solid';
        part.material.needsUpdate = true;
      }
    });
    redraw();
  }
  boxes.forEach(function (box) { box.addEventListener('change', applyVisibility); });
  if (chassisMode) chassisMode.addEventListener('change', applyVisibility);
  Array.prototype.forEach.call(document.querySelectorAll('button.solo'), function (b) {
    b.addEventListener('click', function (e) {
      e.preventDefault();
      boxes.forEach(function (box) { box.checked = box.dataset.part === b.dataset.part; });
      applyVisibility();
    });
  });
  document.getElementById('view3d-all').addEventListener('click', function () {
    boxes.forEach(function (box) { box.checked = true; });
    applyVisibility();
  });
  applyVisibility();

  // Click a part to name it and light it up (a drag orbits instead).
  var picked = document.getElementById('view3d-picked');
  var ray = new THREE.Raycaster(), pointer = new THREE.Vector2(), down = null, lit = null;
  function pickAt(x, y) {  // client coordinates; the part's index, or -1
    var r = canvas.getBoundingClientRect();
    pointer.set(((x - r.left) / r.width) * 2 - 1, -((y - r.top) / r.height) * 2 + 1);
    ray.setFromCamera(pointer, camera);
    var moving = [], fixed = [];
    parts.forEach(function (p) { if (p.group.visible) (p.fixed ? fixed : moving).push(p.mesh); });
    var hit = ray.intersectObjects(moving, false);
    if (!hit.length && chassisMode && chassisMode.value === 'solid') hit = ray.intersectObjects(fixed, false);
    if (!hit.length) return -1;
    for (var i = 0; i < parts.length; ++i) if (parts[i].mesh === hit[0].object) return i;
    return -1;
  }
  // The picked part lit in every figure too (scene, graph, depth chart): each figure's SVG
  // drawn again with a style for the elements that carry its name (data-part).
  var figures = Array.prototype.slice.call(document.querySelectorAll('img.figure'));
  figures.forEach(function (f) { f.dataset.svg = f.src.slice(f.src.indexOf(',') + 1); });
  function lightFigures(name) {
    figures.forEach(function (f) {
      var text = atob(f.dataset.svg);
      if (name) {
        var open = text.indexOf('>', text.indexOf('<svg')) + 1;
        text = text.slice(0, open) + '<style>[data-part="' + name + '"]{stroke:#ff9800 !important;' +
               'stroke-width:0.6% !important;fill-opacity:1 !important}</style>' + text.slice(open);
      }
      f.src = 'data:image/svg+xml;base64,' + btoa(text);
    });
  }
  function light(i) {
    if (lit !== null) parts[lit].material.emissive.setHex(0x000000);
    lit = i >= 0 ? i : null;
    if (lit !== null) parts[lit].material.emissive.setHex(0x664400);
    picked.textContent = lit !== null ? parts[lit].name : '';
    lightFigures(lit !== null && !parts[lit].fixed ? parts[lit].name : '');
    redraw();
  }
  canvas.addEventListener('pointerdown', function (e) { down = [e.clientX, e.clientY]; });
  canvas.addEventListener('pointerup', function (e) {
    if (down && Math.abs(e.clientX - down[0]) + Math.abs(e.clientY - down[1]) < 5) light(pickAt(e.clientX, e.clientY));
    down = null;
  });
  // For tests and scripts: where on the page a part's first visible triangle is, and how
  // many times the view was drawn.
  window.mechfabView = {
    renders: function () { return renders; },
    pointOf: function (i) {
      var p = parts[i], a = p.index, v = p.positions, r = canvas.getBoundingClientRect();
      p.group.updateMatrixWorld(true);
      for (var t = 0; t + 2 < a.length; t += 3) {
        var c = new THREE.Vector3();
        for (var k = 0; k < 3; ++k) c.add(new THREE.Vector3(v[3 * a[t + k]], v[3 * a[t + k] + 1], v[3 * a[t + k] + 2]));
        c.multiplyScalar(1 / 3).applyMatrix4(p.group.matrixWorld).project(camera);
        var x = r.left + (c.x + 1) / 2 * r.width, y = r.top + (1 - c.y) / 2 * r.height;
        if (Math.abs(c.x) < 0.95 && Math.abs(c.y) < 0.95 && pickAt(x, y) === i) return { x: x, y: y };
      }
      return null;
    },
  };

  show(0);
  setPlaying(playing);
  var last = performance.now();
  function tick(now) {
    var dt = Math.min(0.1, Math.max(0, (now - last) / 1000));  // no leap after a hidden tab
    last = now;
    if (playing) {
      var speed = Number(speedBox.value) || 1;
      if (timed) {
        clock = (clock + dt * speed) % duration;
        show(frameAt(clock));
      } else {
        clock += dt * speed * 30;  // untimed frames: 30 per second
        show(Math.floor(clock) % nFrames);
      }
    }
    if (dirty) {
      renderer.render(scene, camera);
      updateScale();
      ++renders;
      dirty = false;
    }
    canvas.dataset.ready = '1';
    requestAnimationFrame(tick);
  }
  requestAnimationFrame(tick);
})();
)js";

void append_pieces(std::string& out, std::span<const std::string_view> pieces) {
  for (const std::string_view p : pieces) out += p;
}

}  // namespace

std::string report_html(const ReportData& data) {
  const SummaryView summary = read_summary(data.summary_json);
  const std::vector<Color> colours = distinct_colours(data.parts);  // as the viewer shows them
  std::vector<std::string> warnings;
  std::set<std::string> seen;
  for (const auto* list : {&data.warnings, &summary.warnings})
    for (const std::string& w : *list)
      if (seen.insert(w).second) warnings.push_back(w);

  std::string out;
  auto it = std::back_inserter(out);
  const std::string title = esc(data.title.empty() ? std::string("mechanism") : data.title);
  fmt::format_to(it,
                 "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                 "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
                 "<title>mechfab report: {}</title>\n<style>{}</style>\n</head>\n<body>\n<header>\n"
                 "<h1>mechfab report: {}</h1>\n",
                 title, kStyle, title);
  if (!summary.status.empty() && summary.repairs.empty() && summary.what_to_change.empty())
    fmt::format_to(it, "<p>Result: <span class=\"badge {}\">{}</span> {}</p>\n", status_class(summary.status),
                   esc(status_words(summary.status)), esc(summary.not_fabricable));
  if (!summary.status.empty() && summary.repairs.empty() && !summary.what_to_change.empty()) {
    // What to change first, in design terms; the problems in full folded below.
    const std::size_t colon = summary.not_fabricable.find(':');
    fmt::format_to(it, "<p>Result: <span class=\"badge {}\">{}</span> {}.</p>\n", status_class(summary.status),
                   esc(status_words(summary.status)), esc(summary.not_fabricable.substr(0, colon)));
    out += "<div id=\"refusal\"><p>What to change:</p>\n<ul>\n";
    for (const std::string& w : summary.what_to_change) fmt::format_to(it, "<li>{}</li>\n", esc(w));
    fmt::format_to(it, "</ul>\n<details><summary>The problems in full</summary><pre>{}</pre></details></div>\n",
                   esc(summary.not_fabricable));
  }
  if (!summary.status.empty() && !summary.repairs.empty()) {
    // The repair first, in design terms; the solver's wording folded below it.
    fmt::format_to(it, "<p>Result: <span class=\"badge {}\">{}</span> no layout exists for this design.</p>\n",
                   status_class(summary.status), esc(status_words(summary.status)));
    out += summary.repairs.size() == 1 ? "<div id=\"repair\"><p>What to change: a layout exists once</p>\n<ul>\n"
                                       : "<div id=\"repair\"><p>What to change: a layout exists once any one of "
                                         "these holds:</p>\n<ul>\n";
    for (const auto& set : summary.repairs) {
      std::string words;
      for (const std::string& c : set) words += (words.empty() ? "" : ", and ") + esc(c);
      fmt::format_to(it, "<li>{}</li>\n", words);
    }
    fmt::format_to(it, "</ul>\n<details><summary>The rules that cannot hold together</summary><pre>{}</pre></details></div>\n",
                   esc(summary.not_fabricable));
  }
  const bool printable =
      std::find(summary.outputs.begin(), summary.outputs.end(), "mechanism.3mf") != summary.outputs.end();
  out += printable ? "<nav><a href=\"#print\">Print</a>" : "<nav>";
  if (!data.kit_steps.empty()) out += "<a href=\"#kit\">Kit</a>";
  out += "<a href=\"#warnings\">Warnings</a><a href=\"#view3d\">3D view</a><a href=\"#stages\">Stages</a>"
         "<a href=\"#scene\">Scene</a><a href=\"#graph\">Graph</a><a href=\"#depth\">Depth</a>"
         "<a href=\"#chassis\">Chassis</a><a href=\"#verification\">Verification</a>"
         "<a href=\"#summary\">summary.json</a></nav>\n</header>\n<main>\n";

  // What to print, when there is something to print: the files, the size, the filament.
  if (printable) {
    double height = 0.0;
    for (const ReportPart& p : data.parts)
      for (const Vec3& q : p.mesh.vertices) height = std::max(height, q.z);
    out += "<section id=\"print\">\n<h2>What to print</h2>\n";
    if (!data.parts.empty())
      fmt::format_to(it,
                     "<img class=\"preview\" width=\"480\" height=\"320\" alt=\"The mechanism as it prints, "
                     "assembled\" src=\"data:image/png;base64,{}\">\n",
                     base64(png_bytes(render_preview(data.parts, colours, 480, 320))));
    out += "<ul>\n";
    out += "<li><a href=\"mechanism.3mf\" download>mechanism.3mf</a>: open it in your slicer and print it as it "
           "is, in one piece: the parts are printed assembled (parts that start above the bed sit on your "
           "slicer's supports, which come away once printed).</li>\n";
    if (std::find(summary.outputs.begin(), summary.outputs.end(), "mechanism.stl") != summary.outputs.end())
      out += "<li><a href=\"mechanism.stl\" download>mechanism.stl</a>: the same as one STL.</li>\n";
    std::vector<std::string> parts;
    for (const std::string& o : summary.outputs)
      if (o.rfind("parts/", 0) == 0) parts.push_back(o);
    if (!parts.empty()) {
      out += "<li>Each part on its own:";
      for (const std::string& o : parts)
        fmt::format_to(it, " <a href=\"{}\" download>{}</a>", esc(o), esc(o.substr(6)));
      out += "</li>\n";
    }
    for (const std::string& d : summary.drives) fmt::format_to(it, "<li>{}</li>\n", esc(d));
    if (!summary.overhangs_mm2.empty()) {
      double total = 0.0;
      for (const auto& [name, a] : summary.overhangs_mm2) total += a;
      std::vector<std::string> most;
      for (std::size_t k = 0; k < summary.overhangs_mm2.size() && k < 3; ++k)
        most.push_back(fmt::format("{} {:.1f} cm²", summary.overhangs_mm2[k].first, summary.overhangs_mm2[k].second / 100.0));
      fmt::format_to(it,
                     "<li id=\"supports\">Supports: {:.1f} cm² of faces above the bed look down more than 45°; your "
                     "slicer holds them up while printing (most: {}).</li>\n",
                     total / 100.0, esc(fmt::format("{}", fmt::join(most, ", "))));
    }
    out += "</ul>\n<p>";
    if (summary.footprint_x_mm && summary.footprint_y_mm)
      fmt::format_to(it, "Size: {:.0f} × {:.0f} mm on the bed, {:.1f} mm high. ", *summary.footprint_x_mm,
                     *summary.footprint_y_mm, height);
    if (summary.volume_mm3)
      fmt::format_to(it, "Filament: {:.1f} cm³ of plastic ({:.1f} m of 1.75 mm filament). ", *summary.volume_mm3 / 1000.0,
                     *summary.volume_mm3 / (std::numbers::pi * 0.875 * 0.875) / 1000.0);
    if (summary.min_clearance_mm)
      fmt::format_to(it, "Smallest gap between moving solids: {:.2f} mm. ", *summary.min_clearance_mm);
    if (summary.print_time_s && summary.slicer_filament_mm && summary.slicer_filament_g) {
      const long minutes = std::lround(*summary.print_time_s / 60.0);
      fmt::format_to(it,
                     "<span id=\"print-estimate\">{} estimates {}h {:02d}min of printing and {:.1f} m of filament "
                     "({:.0f} g of PLA), with its default profiles and {}.</span> ",
                     esc(summary.slicer.empty() ? std::string("PrusaSlicer") : summary.slicer), minutes / 60,
                     minutes % 60, *summary.slicer_filament_mm / 1000.0, *summary.slicer_filament_g,
                     !summary.slicer_supports ? std::string("no supports")
                     : summary.slicer_support_cm3 && *summary.slicer_support_cm3 > 0.0
                         ? fmt::format("the supports it generates: {:.1f} cm³ of them to break out after printing",
                                       *summary.slicer_support_cm3)
                         : std::string("supports where it finds overhangs (it finds none)"));
    } else if (!summary.estimate_skipped.empty()) {
      fmt::format_to(it, "<span id=\"print-estimate\">Print time: {}.</span> ", esc(summary.estimate_skipped));
    }
    fmt::format_to(it, "{}</p>\n</section>\n",
                   warnings.empty() ? std::string("No warnings.")
                                    : fmt::format("{} warning{}: see below.", warnings.size(), warnings.size() == 1 ? "" : "s"));
  }

  // `--print kit`: the files and the steps to put the pieces together, a picture each.
  if (!data.kit_steps.empty()) {
    std::vector<std::string> plates, pieces;
    for (const std::string& o : summary.outputs)
      if (o.rfind("kit/plate-", 0) == 0)
        plates.push_back(o);
      else if (o.rfind("kit/", 0) == 0)
        pieces.push_back(o);
    out += "<section id=\"kit\">\n<h2>Print it as a kit</h2>\n<ul>\n";
    fmt::format_to(it,
                   "<li><a href=\"kit.3mf\" download>kit.3mf</a>: the {} pieces, each lying on the face it prints on "
                   "without support (nothing steeper than 45°, no bridge longer than 10 mm), the plates side by side. "
                   "Print a plate at a time:",
                   pieces.size());
    for (const std::string& o : plates) fmt::format_to(it, " <a href=\"{}\" download>{}</a>", esc(o), esc(o.substr(4)));
    out += ".</li>\n<li>Each piece on its own:";
    for (const std::string& o : pieces) fmt::format_to(it, " <a href=\"{}\" download>{}</a>", esc(o), esc(o.substr(4)));
    out += ".</li>\n<li><a href=\"kit.json\" download>kit.json</a>: where each piece goes, its pegs and "
           "sockets.</li>\n</ul>\n<p>Put it together in this order, each piece lowered straight down onto the ones "
           "before it, its pegs pressed into their sockets (a drop of glue keeps a loose one):</p>\n"
           "<ol class=\"steps\">\n";
    for (const ReportKitStep& step : data.kit_steps) {
      std::string words;
      for (const std::string& p : step.pieces) words += (words.empty() ? "" : ", ") + esc(p);
      std::string on;
      for (const std::string& p : step.rests_on) on += (on.empty() ? "" : ", ") + esc(p);
      std::string glue;
      for (const std::string& p : step.glued_to) glue += (glue.empty() ? "" : ", ") + esc(p);
      fmt::format_to(it,
                     "<li><img class=\"step\" width=\"360\" height=\"240\" alt=\"The kit after adding {}\" "
                     "src=\"data:image/png;base64,{}\"><p>{}{}{}</p></li>\n",
                     words, base64(step.png), words, on.empty() ? std::string(" (on the bed)") : " onto " + on,
                     glue.empty() ? std::string() : "; glue it to " + glue + " (no room for a peg there)");
    }
    out += "</ol>\n</section>\n";
  }

  // Warnings and problems first: they are what a user must read.
  out += "<section id=\"warnings\">\n<h2>Warnings</h2>\n";
  if (warnings.empty())
    out += "<p class=\"note\">No warnings.</p>\n";
  else
    list_items(out, warnings);
  // A conflict already folded under its repair at the top is not listed again.
  std::vector<std::string> problems = summary.problems;
  if (!summary.repairs.empty())
    std::erase_if(problems, [](const std::string& p) { return p.rfind("layout.conflict: ", 0) == 0; });
  // So is a problem that the refusal at the top says in full.
  if (!summary.what_to_change.empty())
    std::erase_if(problems, [&](const std::string& p) {
      const std::size_t at = p.find(": ");
      return at != std::string::npos && summary.not_fabricable.find(p.substr(at + 2)) != std::string::npos;
    });
  if (!problems.empty()) {
    out += "<h3>Problems</h3>\n";
    list_items(out, problems);
  }
  out += "</section>\n";

  std::size_t triangles = 0;
  for (const ReportPart& p : data.parts) triangles += p.mesh.triangles.size();
  fmt::format_to(it,
                 "<section id=\"view3d\">\n<h2>3D view of the {}</h2>\n"
                 "<p class=\"note\" id=\"view3d-note\">{} parts, {} triangles, {} frames; millimetres, z up. "
                 "Drag to orbit, right-drag to pan, scroll to zoom.</p>\n"
                 "<noscript><p class=\"missing\">The 3D view needs JavaScript.</p></noscript>\n"
                 "<div class=\"viewer\">\n<div class=\"stage3d\">\n"
                 "<div class=\"controls\"><button type=\"button\" id=\"view3d-play\">Play</button>"
                 "<input type=\"range\" id=\"view3d-scrub\" min=\"0\" max=\"0\" step=\"1\" value=\"0\" "
                 "aria-label=\"frame\"><span id=\"view3d-frame\"></span>"
                 "<label>speed <select id=\"view3d-speed\"><option value=\"0.25\">0.25×</option>"
                 "<option value=\"0.5\">0.5×</option><option value=\"1\" selected>1×</option>"
                 "<option value=\"2\">2×</option><option value=\"4\">4×</option></select></label>"
                 "<span>view <button type=\"button\" class=\"view-preset\" data-view=\"top\">top</button>"
                 "<button type=\"button\" class=\"view-preset\" data-view=\"front\">front</button>"
                 "<button type=\"button\" class=\"view-preset\" data-view=\"three-quarter\">¾</button>"
                 "<button type=\"button\" id=\"view3d-reset\">Reset view</button></span>{}"
                 "<span id=\"view3d-picked\" aria-live=\"polite\"></span></div>\n"
                 "<div class=\"canvas-wrap\"><canvas id=\"view3d-canvas\"></canvas>"
                 "<div id=\"view3d-scale\"><span></span><b></b></div></div>\n</div>\n"
                 "<fieldset class=\"parts\"><legend>Parts (click one in the view to name it)</legend>\n"
                 "<button type=\"button\" id=\"view3d-all\">Show all</button>\n",
                 data.outlines_only ? "design as drawn: its outlines as flat plates, moving as simulated (no part was "
                                      "built)"
                                    : "assembled mechanism",
                 data.parts.size(), triangles, data.frame_times_s.size(),
                 std::any_of(data.parts.begin(), data.parts.end(), [](const ReportPart& p) { return p.fixed; })
                     ? "<label>chassis <select id=\"view3d-chassis\"><option value=\"solid\">solid</option>"
                       "<option value=\"ghost\" selected>see-through</option><option value=\"hidden\">hidden</option>"
                       "</select></label>"
                     : "");
  for (std::size_t i = 0; i < data.parts.size(); ++i) {
    const ReportPart& p = data.parts[i];
    fmt::format_to(it,
                   "<label><input type=\"checkbox\" class=\"part-toggle\" id=\"part-{0}\" data-part=\"{0}\" checked>"
                   "<span class=\"swatch\" style=\"background:{1}\"></span><span class=\"part-name\">{2}</span>{3}"
                   "<button type=\"button\" class=\"solo\" data-part=\"{0}\" title=\"show only this part\">solo</button>"
                   "</label>\n",
                   i, css_hex(colours[i]), esc(p.name), p.fixed ? " (fixed)" : "");
  }
  if (data.parts.empty()) out += "<p class=\"missing\">No parts.</p>\n";
  out += "</fieldset>\n</div>\n</section>\n";

  out += "<section id=\"stages\">\n<h2>Stages and timings</h2>\n";
  if (!summary.present) {
    out += "<p class=\"missing\">summary.json: not produced.</p>\n";
  } else if (!summary.readable) {
    out += "<p class=\"missing\">summary.json could not be read (it is not a JSON object).</p>\n";
  } else {
    out += "<table>\n<thead><tr><th>stage</th><th>status</th><th>message</th><th class=\"num\">time (ms)</th></tr>"
           "</thead>\n<tbody>\n";
    for (const StageRow& r : summary.rows)
      fmt::format_to(it,
                     "<tr><td>{}</td><td><span class=\"badge {}\">{}</span></td><td>{}</td><td class=\"num\">{}</td>"
                     "</tr>\n",
                     esc(r.name), status_class(r.status), esc(status_words(r.status)), esc(r.message),
                     r.ms ? fmt::format("{:.1f}", *r.ms) : std::string("–"));
    out += "</tbody>\n</table>\n";
  }
  out += "</section>\n";

  image_section(out, "scene", "2D scene", "The 2D scene", data.scene_svg,
                legend({{"background:#bbb", "the design at rest, at print scale, in its own colours (hover a part for "
                                            "its name)"},
                        {"border:2px solid #e00000", "a part the refusal names"},
                        {"background:#e00000", "an overlap at rest that stays"},
                        {"border:2px solid #ff8c00", "an overlap at rest, settled apart"}}));
  image_section(out, "graph", "Mechanism graph", "The mechanism graph", data.graph_svg,
                legend({{"background:#000;height:2px", "A → B: A includes B (its levels on both sides of B's)"},
                        {"background:#d62728;height:3px", "layered: on levels of their own"},
                        {"background:#1f5fd6;height:4px", "they touch: a common end level"},
                        {"border-top:3px dashed #1f5fd6", "they touch: any common level"},
                        {"border:3px solid #e00000;border-radius:50%", "a part the refusal names"}}));
  image_section(out, "depth", "Depth chart", "The depth chart", data.depth_svg,
                legend({{"background:#888", "the levels each part spans, level 0 on the build plate; the chassis' "
                                            "walls are its first and last level"}}));

  out += "<section id=\"chassis\">\n<h2>Chassis</h2>\n";
  if (data.chassis_svg.empty())
    out += "<p class=\"missing\">The chassis outline: not produced.</p>\n";
  else
    fmt::format_to(it, "<img class=\"figure\" alt=\"The chassis outline\" src=\"data:image/svg+xml;base64,{}\">\n{}",
                   base64(data.chassis_svg),
                   legend({{"background:#9bb7d4", "the walls' outline"},
                           {"background:#5b7fa6", "posts through every level"},
                           {"background:#8b5a2b", "the base"},
                           {"background:#c00000;border-radius:50%", "a background axle"},
                           {"background:#c00000;height:2px", "its largest force, to scale"}}));
  out += "<h3>Density field</h3>\n";
  if (data.chassis_density_png.empty())
    out += "<p class=\"missing\">The chassis density field: not produced.</p>\n";
  else
    fmt::format_to(it, "<img class=\"density\" alt=\"The chassis density field\" src=\"data:image/png;base64,{}\">\n{}",
                   base64(data.chassis_density_png),
                   legend({{"background:linear-gradient(90deg,#fff,#000)", "the optimised density, white (none) to "
                                                                            "black (solid)"},
                           {"background:#8b5a2b", "solid where it must be (passive)"},
                           {"background:#1f4e79;height:2px", "the final outline"},
                           {"background:#c00000", "axles, with their largest force"}}));
  out += "</section>\n";

  out += "<section id=\"verification\">\n<h2>Verification</h2>\n";
  if (data.verification.empty())
    out += "<p class=\"missing\">Verification results: not produced.</p>\n";
  else
    list_items(out, data.verification);
  out += "</section>\n";

  out += "<section id=\"summary\">\n<h2>summary.json</h2>\n";
  if (data.summary_json.empty())
    out += "<p class=\"missing\">summary.json: not produced.</p>\n";
  else
    fmt::format_to(it, "<details><summary>The whole file</summary><pre>{}</pre></details>\n", esc(data.summary_json));
  out += "</section>\n</main>\n";
  fmt::format_to(it,
                 "<footer>Written by mechfab. The 3D view uses three.js {} (MIT licence, © three.js authors), "
                 "embedded in this file.</footer>\n",
                 esc(report_js::three_version()));

  json payload;
  payload["title"] = clean_utf8(data.title);
  payload["frames"] = json::array();
  for (const double t : data.frame_times_s) payload["frames"].push_back(std::isfinite(t) ? t : 0.0);
  payload["parts"] = json::array();
  for (std::size_t i = 0; i < data.parts.size(); ++i)
    payload["parts"].push_back(part_json(data.parts[i], colours[i], data.frame_times_s.size()));
  out += "<script type=\"application/json\" id=\"mechfab-data\">";
  out += script_json(payload);
  out += "</script>\n<script>\n";
  append_pieces(out, report_js::three_js());
  out += "\n</script>\n<script>\n";
  append_pieces(out, report_js::orbit_controls_js());
  out += "\n</script>\n<script>";
  out += kViewer;
  out += "</script>\n</body>\n</html>\n";
  return out;
}

}  // namespace mechfab
