// report_html: self-contained (no reference off the file), every section present, hostile
// names kept as text, meshes and poses round-tripped through the embedded JSON.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "mechfab/report.hpp"
#include "mechfab_support/test_support.hpp"
#include "report_fixture.hpp"

namespace mechfab {
namespace {

using json = nlohmann::json;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return s;
}

// The page without its four <script> elements' contents (three.js itself mentions URLs in
// strings, e.g. the SVG namespace; what matters is the markup around it).
std::string markup(const std::string& html) {
  std::string out;
  std::size_t at = 0;
  while (true) {
    const auto open = html.find("<script", at);
    if (open == std::string::npos) break;
    const auto body = html.find('>', open) + 1;
    out += html.substr(at, body - at);
    at = html.find("</script>", body);
  }
  return out + html.substr(at);
}

json embedded_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"mechfab-data\">";
  const auto start = html.find(open) + open.size();
  return json::parse(html.substr(start, html.find("</script>", start) - start));
}

std::uint32_t u32_at(const std::string& b, std::size_t i) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = v << 8 | static_cast<unsigned char>(b[4 * i + static_cast<std::size_t>(k)]);
  return v;
}
float f32_at(const std::string& b, std::size_t i) { return std::bit_cast<float>(u32_at(b, i)); }
std::uint32_t u16_at(const std::string& b, std::size_t i) {
  return static_cast<unsigned char>(b[2 * i]) | static_cast<std::uint32_t>(static_cast<unsigned char>(b[2 * i + 1])) << 8;
}

bool valid_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t len = c < 0x80 ? 1 : c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
    if (len == 0 || i + len > s.size()) return false;
    for (std::size_t k = 1; k < len; ++k)
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
    i += len;
  }
  return true;
}

TEST(ReportHtml, NeedsNothingOffTheFile) {
  const std::string html = report_html(test::moving_boxes_report());
  const std::string page = lower(markup(html));
  EXPECT_EQ(count(page, "<link"), 0u);
  EXPECT_EQ(count(page, "@import"), 0u);
  EXPECT_EQ(count(page, "url("), 0u);
  EXPECT_EQ(count(lower(html), "<script src"), 0u);
  EXPECT_EQ(count(lower(html), "<iframe"), 0u);
  // Every src and href points into the file: a data: URI or a #fragment.
  const std::regex attr(R"re(\b(src|href)\s*=\s*"([^"]*)")re");
  int refs = 0;
  for (std::sregex_iterator it(page.begin(), page.end(), attr), end; it != end; ++it, ++refs) {
    const std::string value = (*it)[2];
    EXPECT_TRUE(value.starts_with("data:") || value.starts_with("#")) << value;
  }
  EXPECT_GE(refs, 12);  // 9 nav links + 3 pictures
  EXPECT_EQ(count(page, "http://"), 0u);
  EXPECT_EQ(count(page, "https://"), 0u);
}

TEST(ReportHtml, HasEverySection) {
  const std::string html = report_html(test::moving_boxes_report());
  for (const char* id : {"warnings", "view3d", "stages", "scene", "graph", "depth", "chassis", "verification", "summary"})
    EXPECT_EQ(count(html, std::string("<section id=\"") + id + "\">"), 1u) << id;
  EXPECT_NE(html.find("id=\"view3d-canvas\""), std::string::npos);
  EXPECT_NE(html.find("id=\"view3d-play\""), std::string::npos);
  EXPECT_NE(html.find("id=\"view3d-scrub\""), std::string::npos);
  EXPECT_EQ(count(html, "class=\"part-toggle\""), 3u);
  EXPECT_EQ(count(html, "src=\"data:image/svg+xml;base64,"), 3u);
  // The chassis was not produced here, nor its density field.
  EXPECT_NE(html.find("The chassis outline: not produced."), std::string::npos);
  EXPECT_NE(html.find("The chassis density field: not produced."), std::string::npos);
  // Stages with their statuses and timings, warnings from both sources, verification lines.
  EXPECT_NE(html.find("<td>simulate</td><td><span class=\"badge ok\">done</span></td><td></td><td class=\"num\">12.5</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>chassis</td><td><span class=\"badge todo\">not implemented</span></td><td>not written yet</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>total</td>"), std::string::npos);
  EXPECT_NE(html.find("<li>Spring: 1 present, not fabricated</li>"), std::string::npos);
  EXPECT_NE(html.find("<li>P2 block: a wall is 0.9 mm thin</li>"), std::string::npos);
  EXPECT_NE(html.find("<li>P1 bar and P2 block keep at least 0.4 mm apart in every frame</li>"), std::string::npos);
  EXPECT_NE(html.find("badge todo\">incomplete</span>"), std::string::npos);
  EXPECT_NE(html.find("three.js 0.147.0"), std::string::npos);
}

TEST(ReportHtml, AWrittenMechanismGetsAWhatToPrintCard) {
  // No 3MF written (the fixture's build is incomplete): no card, no link to it.
  EXPECT_EQ(report_html(test::moving_boxes_report()).find("id=\"print\""), std::string::npos);
  ReportData d = test::moving_boxes_report();
  d.summary_json = R"({"status": "done", "outputs": ["parts/P1.stl", "parts/chassis.stl", "mechanism.3mf", "mechanism.stl",
    "summary.json"], "geometry": {"parts": {"P1": {"volume_mm3": 1500.0, "overhang_area_mm2": 250.0}}, "drives": [{"part": "P1", "kind": "handle",
    "built": true}, {"part": "P9", "kind": "handle", "built": false, "reason": "x"}]}, "chassis": {"present": true,
    "volume_mm3": 2500.0, "overhang_area_mm2": 50.0}, "verification": {"min_clearance_mm": 0.3951, "footprint_mm": [120.4, 80.6]}})";
  const std::string html = report_html(d);
  EXPECT_EQ(count(html, "<section id=\"print\">"), 1u);
  EXPECT_NE(html.find("<a href=\"#print\">"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"mechanism.3mf\" download>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"mechanism.stl\" download>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"parts/P1.stl\" download>P1.stl</a>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"parts/chassis.stl\" download>chassis.stl</a>"), std::string::npos);
  EXPECT_NE(html.find("Turn it by the knob on P1"), std::string::npos);
  EXPECT_EQ(html.find("knob on P9"), std::string::npos) << "a drive that was not built is not offered";
  EXPECT_NE(html.find("Size: 120 × 81 mm on the bed, 10.0 mm high."), std::string::npos);  // the boxes are 10 mm high
  EXPECT_NE(html.find("Filament: 4.0 cm³ of plastic (1.7 m of 1.75 mm filament)."), std::string::npos);
  EXPECT_NE(html.find("Smallest gap between moving solids: 0.40 mm."), std::string::npos);
  EXPECT_NE(html.find("Supports: 3.0 cm² of faces above the bed look down more than 45°; your slicer holds them up "
                      "while printing (most: P1 2.5 cm², chassis 0.5 cm²)."),
            std::string::npos);
  // The card comes before the warnings.
  EXPECT_LT(html.find("<section id=\"print\">"), html.find("<section id=\"warnings\">"));
  // With a preview of the assembled mechanism (issue 18, item 1).
  EXPECT_NE(html.find("<img class=\"preview\" width=\"480\" height=\"320\""), std::string::npos);
  EXPECT_LT(html.find("data:image/png;base64,", html.find("<section id=\"print\">")), html.find("<ul>", html.find("<section id=\"print\">")));
}

// The preview draws every part in its colour, shaded, over the background; the chassis is
// see-through (the red bar shows through it from above), and nothing means the background only.
TEST(ReportHtml, ThePreviewDrawsThePartsInTheirColours) {
  const ReportData d = test::moving_boxes_report();
  std::vector<Color> colours;
  for (const ReportPart& p : d.parts) colours.push_back(p.color);
  const Image img = render_preview(d.parts, colours, 240, 160);
  ASSERT_EQ(img.rgb.size(), 3u * 240u * 160u);
  int red = 0, blue = 0, grey = 0, background = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) {
    const int r = img.rgb[i], g = img.rgb[i + 1], b = img.rgb[i + 2];
    if (r == 0xf3 && g == 0xf4 && b == 0xf6) ++background;
    else if (r > 2 * g && r > 2 * b) ++red;
    else if (b > 2 * r && b > g) ++blue;
    else if (std::abs(r - g) < 12 && std::abs(g - b) < 12) ++grey;
  }
  EXPECT_GT(red, 200);
  EXPECT_GT(blue, 200);
  EXPECT_GT(grey, 200) << "the chassis plate";
  EXPECT_GT(background, 2000);
  const Image none = render_preview({}, {}, 40, 30);
  EXPECT_TRUE(std::all_of(none.rgb.begin(), none.rgb.end(), [](std::uint8_t v) { return v >= 0xf3; }));
}

// `--print kit`: a card with the kit's files and every assembly step, its picture and the
// pieces it adds; framed on the whole kit, a step showing less draws less.
TEST(ReportHtml, AKitGetsItsStepsWithAPictureEach) {
  ReportData d = test::moving_boxes_report();
  d.summary_json = R"({"status": "done", "outputs": ["mechanism.3mf", "kit.json", "kit/P1.1.stl", "kit/P1.2.stl",
    "kit/chassis.stl", "kit/plate-1.3mf", "kit/plate-2.3mf", "kit.3mf", "summary.json"]})";
  std::vector<Color> colours;
  for (const ReportPart& p : d.parts) colours.push_back(p.color);
  const Image all = render_preview(d.parts, colours, 120, 80);
  const Image first = render_preview({d.parts.front()}, {colours.front()}, 120, 80, d.parts);
  auto drawn = [](const Image& img) {
    int n = 0;
    for (std::size_t i = 0; i < img.rgb.size(); i += 3) n += !(img.rgb[i] == 0xf3 && img.rgb[i + 1] == 0xf4 && img.rgb[i + 2] == 0xf6);
    return n;
  };
  EXPECT_GT(drawn(first), 0);
  EXPECT_LT(drawn(first), drawn(all)) << "framed on the whole kit, one piece covers less of the picture";
  d.kit_steps = {{{"chassis"}, {}, png_bytes(all), {}}, {{"P1.1", "P1.2"}, {"chassis"}, png_bytes(first), {"chassis"}}};
  const std::string html = report_html(d);
  EXPECT_EQ(count(html, "<section id=\"kit\">"), 1u);
  EXPECT_NE(html.find("<a href=\"#kit\">Kit</a>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"kit.3mf\" download>kit.3mf</a>: the 3 pieces"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"kit/plate-2.3mf\" download>plate-2.3mf</a>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"kit/P1.2.stl\" download>P1.2.stl</a>"), std::string::npos);
  EXPECT_EQ(count(html, "<img class=\"step\""), 2u);
  EXPECT_NE(html.find("<p>chassis (on the bed)</p>"), std::string::npos);
  EXPECT_NE(html.find("<p>P1.1, P1.2 onto chassis; glue it to chassis (no room for a peg there)</p>"), std::string::npos);
  // No kit: no card.
  EXPECT_EQ(report_html(test::moving_boxes_report()).find("id=\"kit\""), std::string::npos);
}

TEST(ReportHtml, EmptyDataSaysNotProduced) {
  const std::string html = report_html({});
  for (const char* what : {"The 2D scene: not produced.", "The mechanism graph: not produced.",
                           "The depth chart: not produced.", "The chassis outline: not produced.",
                           "Verification results: not produced.", "summary.json: not produced.", "No parts."})
    EXPECT_NE(html.find(what), std::string::npos) << what;
  ReportData bad;
  bad.summary_json = "{not json";
  EXPECT_NE(report_html(bad).find("summary.json could not be read"), std::string::npos);
}

TEST(ReportHtml, DensityPngIsADataUri) {
  ReportData d;
  d.chassis_density_png = std::string("\x89PNG\r\n\x1a\n\0\0", 10);
  const std::string html = report_html(d);
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw0KGgoAAA==\""), std::string::npos);
}

TEST(ReportHtml, HostileNamesCannotBreakThePage) {
  ReportData d = test::moving_boxes_report();
  const std::string script = "</script><script>alert(1)</script>";
  d.title = "\"><script>alert(2)</script>";
  d.parts[0].name = script;
  d.parts[1].name = "a\" onmouseover=\"alert(3)' <!-- x \xff\xfe";
  d.warnings = {"</SCRIPT ><img src=x onerror=alert(4)>", "<!--"};
  d.verification = {script};
  d.summary_json = R"({"stages": [{"name": "</script>", "status": "<b>", "message": "<!--"}], "timings_ms": {}})";
  d.scene_svg = "<svg><script>alert(5)</script></svg></section>";
  const std::string html = report_html(d);
  EXPECT_TRUE(valid_utf8(html));
  const std::string l = lower(html);
  // The four script elements open and close once each; nothing else opens or closes one,
  // and no HTML comment starts anywhere.
  EXPECT_EQ(count(l, "<script"), 4u);
  EXPECT_EQ(count(l, "</script"), 4u);
  EXPECT_EQ(count(l, "<!--"), 0u);
  EXPECT_EQ(count(l, "<img src=x"), 0u);
  EXPECT_EQ(count(html, "onmouseover=\""), 0u);
  EXPECT_EQ(count(html, "<section"), 9u);
  EXPECT_EQ(count(html, "</section>"), 9u);
  EXPECT_NE(html.find("<span class=\"part-name\">&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt;</span>"),
            std::string::npos);
  EXPECT_NE(html.find("a&quot; onmouseover=&quot;alert(3)&#39; &lt;!-- x \xEF\xBF\xBD\xEF\xBF\xBD"), std::string::npos);
  // The names reach the viewer intact (JSON escapes decode back to the same text).
  const json j = embedded_data(html);
  EXPECT_EQ(j["parts"][0]["name"], script);
  EXPECT_EQ(j["title"], d.title);
}

TEST(ReportHtml, MeshesAndPosesRoundTrip) {
  ReportData d = test::moving_boxes_report();
  d.parts[0].mesh.triangles.push_back({0, 1, 99});  // out of range: left out
  // Past 65536 vertices the indices need 32 bits.
  Mesh big = test::box_mesh(10, 10, 0, 1);
  big.vertices.resize(70000, Vec3{1.5, -2.25, 3.0});
  big.triangles.push_back({69999, 69998, 7});
  d.parts.push_back({"big", {0.2, 0.8, 0.2, 0.5}, big, {{1.0, 2.0, 0.5}}, false});
  const json j = embedded_data(report_html(d));
  ASSERT_EQ(j["parts"].size(), 4u);
  EXPECT_EQ(j["frames"].size(), 120u);
  for (std::size_t p = 0; p < 4; ++p) {
    const ReportPart& part = d.parts[p];
    const json& q = j["parts"][p];
    const std::string pos = test::unbase64(q["positions"]);
    ASSERT_EQ(pos.size(), part.mesh.vertices.size() * 12) << p;
    for (std::size_t v = 0; v < part.mesh.vertices.size(); v += 997) {
      EXPECT_EQ(f32_at(pos, 3 * v), static_cast<float>(part.mesh.vertices[v].x));
      EXPECT_EQ(f32_at(pos, 3 * v + 1), static_cast<float>(part.mesh.vertices[v].y));
      EXPECT_EQ(f32_at(pos, 3 * v + 2), static_cast<float>(part.mesh.vertices[v].z));
    }
    const std::string idx = test::unbase64(q["indices"]);
    const std::size_t width = q["index_bytes"];
    EXPECT_EQ(width, p == 3 ? 4u : 2u);
    const std::size_t kept = p == 0 ? part.mesh.triangles.size() - 1 : part.mesh.triangles.size();
    ASSERT_EQ(idx.size(), kept * 3 * width);
    EXPECT_EQ(q["triangles"], kept);
    for (std::size_t t = 0; t < kept; ++t)
      for (std::size_t k = 0; k < 3; ++k)
        EXPECT_EQ(width == 2 ? u16_at(idx, 3 * t + k) : u32_at(idx, 3 * t + k),
                  static_cast<std::uint32_t>(part.mesh.triangles[t][k]));
    const std::string poses = test::unbase64(q["poses"]);
    ASSERT_EQ(poses.size(), part.poses.size() * 12);
    for (std::size_t f = 0; f < part.poses.size(); ++f) {
      EXPECT_EQ(f32_at(poses, 3 * f), static_cast<float>(part.poses[f].x_m));
      EXPECT_EQ(f32_at(poses, 3 * f + 2), static_cast<float>(part.poses[f].angle_rad));
    }
  }
  EXPECT_EQ(j["parts"][0]["color"], "#d91f1a");
  EXPECT_EQ(j["parts"][3]["opacity"], 0.5);
  EXPECT_TRUE(j["parts"][2]["fixed"]);
}

}  // namespace
}  // namespace mechfab
