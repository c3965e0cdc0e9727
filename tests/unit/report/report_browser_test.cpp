// The report in a real browser: report.html written to a temporary folder, opened from disk
// (file://) in headless Chromium with WebGL on SwiftShader, driven by
// report_browser_driver.cjs (playwright-core from report/node_modules). Chromium is
// required: without it these tests fail, they never skip.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mechfab/report.hpp"
#include "report_fixture.hpp"
#include "mechfab_support/test_support.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// The first executable called `name` on PATH (the way a shell finds it), or "".
fs::path on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, end - start)) / name;
    std::error_code ec;
    if (end > start && fs::is_regular_file(candidate, ec) && access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return {};
}

std::string quoted(const fs::path& p) {
  std::string out = "'";
  for (const char c : p.string()) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

json open_file_in_browser(const fs::path& given, const std::string& name, const ReportData* data);

// Writes `data` as report.html into a fresh folder, runs the driver on it and returns its
// result.json; fails the test (with the driver's stderr) when the browser run fails.
json open_in_browser(const ReportData& data, const std::string& name) { return open_file_in_browser({}, name, &data); }

// The same for a report already on disk (`given`), or for `data` written out.
json open_file_in_browser(const fs::path& given, const std::string& name, const ReportData* data) {
  const fs::path chromium = on_path("chromium");
  const fs::path node = on_path("node");
  const fs::path modules = test::source_dir() / "report" / "node_modules";
  const fs::path driver = test::source_dir() / "tests" / "unit" / "report" / "report_browser_driver.cjs";
  if (chromium.empty()) {
    ADD_FAILURE() << "Chromium is required for the browser tests: apt-get install chromium "
                     "(scripts/test installs it, MECHFAB_TEST_PACKAGES in scripts/deps.sh)";
    return {};
  }
  if (node.empty()) {
    ADD_FAILURE() << "Node.js is required for the browser tests (it runs playwright-core)";
    return {};
  }
  if (!fs::exists(modules / "playwright-core" / "package.json")) {
    ADD_FAILURE() << "playwright-core is missing from " << modules << ": run npm ci --prefix report (the build does)";
    return {};
  }
  const fs::path dir = fs::temp_directory_path() / fmt::format("mechfab-browser-{}-{}", name, getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path html = data ? dir / "report.html" : given;
  if (data) {
    std::ofstream out(html, std::ios::binary);
    out << report_html(*data);
  }
  const fs::path log = dir / "driver.log";
  const std::string cmd = fmt::format("{} {} {} {} {} {} >{} 2>&1", quoted(node), quoted(driver), quoted(html),
                                      quoted(dir), quoted(modules), quoted(chromium), quoted(log));
  const int rc = std::system(cmd.c_str());
  if (rc != 0 || !fs::exists(dir / "result.json")) {
    ADD_FAILURE() << "the browser driver failed (" << rc << "):\n" << test::read_text(log);
    return {};
  }
  json result = json::parse(test::read_text(dir / "result.json"));
  std::cout << "browser " << result.value("browser", "?") << ", WebGL " << result.value("webgl_renderer", "?")
            << ", timings (ms) " << result["timings_ms"].dump() << ", files in " << dir << "\n";
  return result;
}

void expect_clean_console(const json& r) {
  EXPECT_TRUE(r["console_errors"].empty()) << r["console_errors"].dump(2);
  EXPECT_TRUE(r["page_errors"].empty()) << r["page_errors"].dump(2);
  EXPECT_TRUE(r["dialogs"].empty()) << r["dialogs"].dump(2);
  EXPECT_TRUE(r["network_requests"].empty()) << "the report must need no network: " << r["network_requests"].dump(2);
}

TEST(ReportBrowser, ShowsTheMechanismMovingAndHidesAPart) {
  const json r = open_in_browser(test::moving_boxes_report(), "moving");
  if (r.is_null()) return;
  expect_clean_console(r);
  ASSERT_TRUE(r.contains("stats")) << r.dump(2);
  const json& s = r["stats"];
  const json& d = r["diff"];
  EXPECT_FALSE(r["webgl_renderer"].is_null()) << "no WebGL 2 in this Chromium";

  // The parts are drawn: a good share of saturated pixels, both red (P1) and blue (P2).
  EXPECT_GT(s["playing-1"]["off_background"].get<double>(), 0.05);
  EXPECT_GT(s["playing-1"]["colourful"].get<double>(), 0.01);
  EXPECT_GT(s["paused-1"]["red"].get<double>(), 0.003);
  EXPECT_GT(s["paused-1"]["blue"].get<double>(), 0.003);

  // It plays on its own: two screenshots 0.7 s apart differ; paused, they do not.
  EXPECT_GT(d["playing"].get<double>(), 0.002) << "the mechanism does not move";
  EXPECT_EQ(r["play_button_paused"], "Play");
  EXPECT_LT(d["paused"].get<double>(), 1e-4) << "the view changes while paused";

  // Unticking P1 hides it (its red pixels go, the blue part stays) and ticking it brings it back.
  EXPECT_GT(d["hidden"].get<double>(), 0.002);
  EXPECT_LT(s["hidden-part-0"]["red"].get<double>(), 0.05 * s["paused-1"]["red"].get<double>());
  EXPECT_GT(s["hidden-part-0"]["blue"].get<double>(), 0.5 * s["paused-1"]["blue"].get<double>());
  EXPECT_LT(d["shown_again"].get<double>(), 1e-4);

  // The slider moves the mechanism to the frame it is set to.
  EXPECT_EQ(r["frames"], 120);
  EXPECT_GT(d["scrubbed"].get<double>(), 0.002);
  EXPECT_NE(r["frame_label_scrubbed"].get<std::string>().find(fmt::format("frame {} / 120", r["scrub_target"].get<int>() + 1)),
            std::string::npos)
      << r["frame_label_scrubbed"];

  // Issue 18, item 3: drawn only while something changes; a click on a part names it; preset
  // views and a scale bar; no sideways scroll at phone width.
  EXPECT_EQ(r["renders_while_paused"].get<int>(), 0) << "the view redraws while nothing changes";
  ASSERT_FALSE(r["picked_point"].is_null()) << "P1 shows nowhere in the view";
  EXPECT_EQ(r["picked_name"], r["part_names"][0]);
  EXPECT_EQ(r["view_buttons"], json({"top", "front", "three-quarter"}));
  EXPECT_NE(r["scale_text"].get<std::string>().find(" mm"), std::string::npos) << r["scale_text"];
  EXPECT_LE(r["scroll_width_420"].get<int>(), 420) << "the page scrolls sideways at 420 px";

  // The stage table and the warnings are there in plain words.
  EXPECT_EQ(r["stage_rows"].size(), 5u);  // read, simulate, chassis + export, total
  EXPECT_EQ(r["warnings"], json({"P2 block: a wall is 0.9 mm thin", "Spring: 1 present, not fabricated"}));
  RecordProperty("browser_total_ms", std::to_string(r["timings_ms"]["total"].get<int>()));
}

TEST(ReportBrowser, HostileNamesStayText) {
  ReportData data = test::moving_boxes_report();
  const std::string script = "</script><script>alert('pwned')</script>";
  data.title = "</title><script>alert(1)</script>\".phn";
  data.parts[0].name = script;
  data.parts[1].name = "\"quoted\" & 'single' <b>bold</b> <!-- \xff";
  data.warnings = {"<img src=x onerror=alert(2)> ]]> </section>"};
  data.verification = {script};
  data.scene_svg = "<svg xmlns=\"http://www.w3.org/2000/svg\"><script>alert(3)</script></svg>";
  const json r = open_in_browser(data, "hostile");
  if (r.is_null()) return;
  expect_clean_console(r);
  EXPECT_EQ(r["title"], "mechfab report: " + data.title);
  EXPECT_EQ(r["part_names"], json({script, "\"quoted\" & 'single' <b>bold</b> <!-- \xEF\xBF\xBD", "chassis"}));
  EXPECT_EQ(r["warnings"][0], data.warnings[0]);
  // The 3D view still works after all that.
  EXPECT_GT(r["stats"]["paused-1"]["red"].get<double>(), 0.003);
  EXPECT_GT(r["diff"]["playing"].get<double>(), 0.002);
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

// `mechfab build examples/NAME -o OUT` (its output in OUT.log): the exit code.
int build_example(const std::string& name, const fs::path& out, const std::string& args = "") {
  fs::remove_all(out);
  const std::string cmd = fmt::format("'{}' build '{}' -o '{}' {} >'{}.log' 2>&1", MECHFAB_CLI,
                                      (test::source_dir() / "examples" / name).string(), out.string(), args, out.string());
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The report `mechfab build` writes for a real example, in the real browser.
TEST(ReportBrowser, ABuiltExampleReportShowsItsMotion) {
  const fs::path out = fs::temp_directory_path() / fmt::format("mechfab-browser-build-{}", getpid());
  ASSERT_EQ(build_example("three-leg.phn", out), 0) << test::read_text(out.string() + ".log");
  ASSERT_TRUE(fs::exists(out / "report.html"));
  const json r = open_file_in_browser(out / "report.html", "built", nullptr);
  if (r.is_null()) return;
  expect_clean_console(r);
  EXPECT_EQ(r["title"], "mechfab report: three-leg.phn");
  EXPECT_EQ(r["part_names"].size(), 8u) << "seven parts and the chassis";
  EXPECT_GT(r["stats"]["playing-1"]["off_background"].get<double>(), 0.05) << "the 3D view draws the mechanism";
  EXPECT_GT(r["diff"]["playing"].get<double>(), 0.001) << "the mechanism moves";
  EXPECT_LT(r["diff"]["paused"].get<double>(), 1e-4);
  fs::remove_all(out);
}

// The RGB channels of a CSS "rgb(r, g, b)" or "rgba(...)" colour, in [0, 1].
std::array<double, 3> rgb_of(const std::string& css) {
  std::array<double, 3> c{};
  std::sscanf(css.c_str() + css.find('(') + 1, "%lf, %lf, %lf", &c[0], &c[1], &c[2]);
  for (double& v : c) v /= 255.0;
  return c;
}

// Issue 18, item 3: frogger's 28 parts shared a handful of colours (18 of 24 with another
// part); the viewer spreads the clashing ones, so every moving part can be told apart.
TEST(ReportBrowser, FroggerPartsHaveDistinctColours) {
  const fs::path out = fs::temp_directory_path() / fmt::format("mechfab-browser-frogger-build-{}", getpid());
  ASSERT_EQ(build_example("frogger.phn", out), 0) << test::read_text(out.string() + ".log");
  const json r = open_file_in_browser(out / "report.html", "frogger", nullptr);
  if (r.is_null()) return;
  expect_clean_console(r);
  const json& names = r["part_names"];
  const json& swatches = r["swatches"];
  ASSERT_EQ(names.size(), swatches.size());
  ASSERT_GT(names.size(), 20u);
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t k = i + 1; k < names.size(); ++k) {
      if (names[i] == "chassis" || names[k] == "chassis") continue;
      const auto a = rgb_of(swatches[i]), b = rgb_of(swatches[k]);
      EXPECT_GT(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]), 0.15)
          << names[i] << " " << swatches[i] << " and " << names[k] << " " << swatches[k];
    }
  EXPECT_FALSE(r["picked_point"].is_null());
  EXPECT_EQ(r["picked_name"], names[0]);
  // ... and lights it in every figure that draws it (issue 18, item 3).
  EXPECT_EQ(r["lit_figures"], json({"The 2D scene", "The mechanism graph", "The depth chart"})) << r["lit_figures"];
  EXPECT_EQ(r["renders_while_paused"].get<int>(), 0);
  EXPECT_LE(r["scroll_width_420"].get<int>(), 420);
  fs::remove_all(out);
}

// Issue 18, item 5: `mechfab serve` in the real browser. The page takes an example, builds it
// with its progress, offers the 3MF, which is the very file the CLI makes of the same scene,
// and the report. With its kit box ticked it offers the kit too (issue 19): the CLI's kit.3mf
// of `--print kit`, byte for byte.
TEST(ServeBrowser, AnUploadedExampleBuildsAndItsPrintDownloads) {
  const fs::path chromium = on_path("chromium"), node = on_path("node");
  ASSERT_FALSE(chromium.empty() || node.empty()) << "Chromium and Node.js are required for the browser tests";
  const fs::path dir = fs::temp_directory_path() / fmt::format("mechfab-serve-test-{}", getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = test::source_dir() / "examples" / "gear-pair.phn";
  ASSERT_EQ(build_example("gear-pair.phn", dir / "cli", "--print kit"), 0);
  int out[2];
  ASSERT_EQ(::pipe(out), 0);
  const pid_t server = ::fork();
  ASSERT_GE(server, 0);
  if (server == 0) {
    ::dup2(out[1], 1);
    ::close(out[0]);
    ::execl(MECHFAB_CLI, MECHFAB_CLI, "serve", "--port", "0", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(out[1]);
  std::string line;
  for (char c; line.find('\n') == std::string::npos && ::read(out[0], &c, 1) == 1;) line += c;
  const auto at = line.find("http://127.0.0.1:");
  ASSERT_NE(at, std::string::npos) << line;
  const std::string url = line.substr(at, line.find('/', at + 17) + 1 - at);
  const fs::path driver = test::source_dir() / "tests" / "unit" / "report" / "serve_browser_driver.cjs";
  const std::string cmd = fmt::format("{} {} {} {} {} {} {} {} >{} 2>&1", quoted(node), quoted(driver), quoted(fs::path(url)),
                                      quoted(scene), quoted(dir), quoted(test::source_dir() / "report" / "node_modules"),
                                      quoted(chromium), "kit", quoted(dir / "driver.log"));
  const int rc = std::system(cmd.c_str());
  ::kill(server, SIGTERM);
  int status = 0;
  ::waitpid(server, &status, 0);
  ::close(out[0]);
  ASSERT_EQ(rc, 0) << test::read_text(dir / "driver.log");
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the server stops cleanly on SIGTERM";
  const json r = json::parse(test::read_text(dir / "result.json"));
  EXPECT_TRUE(r["console_errors"].empty()) << r.dump(2);
  EXPECT_TRUE(r["page_errors"].empty()) << r.dump(2);
  EXPECT_TRUE(r["network_requests"].empty()) << "nothing but the local server: " << r["network_requests"].dump();
  EXPECT_EQ(r["progress"], 100);
  EXPECT_EQ(r["stage"], "printable");
  EXPECT_EQ(r["download_name"], "mechanism.3mf");
  EXPECT_EQ(r["report_title"], "mechfab report: gear-pair.phn");
  EXPECT_TRUE(r["report_has_card"].get<bool>());
  const std::string got = test::read_text(dir / "downloaded.3mf"), want = test::read_text(dir / "cli" / "mechanism.3mf");
  EXPECT_FALSE(want.empty());
  EXPECT_TRUE(got == want) << "the downloaded 3MF is the CLI's (" << got.size() << " and " << want.size() << " bytes)";
  EXPECT_EQ(r["kit_download_name"], "kit.3mf");
  const std::string kit = test::read_text(dir / "downloaded-kit.3mf"), cli_kit = test::read_text(dir / "cli" / "kit.3mf");
  EXPECT_FALSE(cli_kit.empty());
  EXPECT_TRUE(kit == cli_kit) << "the downloaded kit is the CLI's (" << kit.size() << " and " << cli_kit.size() << " bytes)";
  fs::remove_all(dir);
}

// Issue 18, item 2: a refused design's report says what to change, once, and still plays
// its simulated motion. four-bars has no layout: the report names the changes that give one,
// and its 3D view moves the outlines as drawn, since no part was built.
TEST(ReportBrowser, ARefusedDesignNamesARepairAndStillMoves) {
  const fs::path out = fs::temp_directory_path() / fmt::format("mechfab-browser-refusal-build-{}", getpid());
  ASSERT_EQ(build_example("four-bars.phn", out), 3) << test::read_text(out.string() + ".log");
  const json r = open_file_in_browser(out / "report.html", "refused", nullptr);
  if (r.is_null()) return;
  expect_clean_console(r);
  ASSERT_FALSE(r["repairs"].empty()) << "the report names a repair";
  bool mesh = false;
  for (const json& t : r["repairs"]) mesh |= t.get<std::string>().find("P7 and P8 no longer touch") != std::string::npos;
  EXPECT_TRUE(mesh) << r["repairs"].dump();
  for (const json& w : r["warnings"])
    EXPECT_EQ(w.get<std::string>().find("no layout exists"), std::string::npos) << "the refusal is said once, at the top";
  EXPECT_NE(r["view_title"].get<std::string>().find("as drawn"), std::string::npos) << r["view_title"];
  EXPECT_EQ(r["part_names"].size(), 5u) << "four parts and the background";
  EXPECT_GT(r["diff"]["playing"].get<double>(), 0.001) << "the simulated motion plays";
  // The conflict's four parts are marked in the 2D scene and in the graph.
  const std::string html = test::read_text(out / "report.html");
  for (const std::string alt : {"The 2D scene", "The mechanism graph"}) {
    const std::string img = "alt=\"" + alt + "\" src=\"data:image/svg+xml;base64,";
    const auto at = html.find(img);
    ASSERT_NE(at, std::string::npos) << alt;
    const auto from = at + img.size();
    const std::string svg = test::unbase64(html.substr(from, html.find('"', from) - from));
    std::size_t marked = 0;
    for (auto k = svg.find("class=\"conflict\""); k != std::string::npos; k = svg.find("class=\"conflict\"", k + 1)) ++marked;
    EXPECT_EQ(marked, 4u) << alt;
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace mechfab
