// The report in a real browser: report.html written to a temporary folder, opened from disk
// (file://) in headless Chromium with WebGL on SwiftShader, driven by
// report_browser_driver.cjs (playwright-core from report/node_modules). Chromium is
// required: without it these tests fail, they never skip.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mechfab/report.hpp"
#include "report_fixture.hpp"
#include "../test_support.hpp"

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

// The report `mechfab build` writes for a real example, in the real browser.
TEST(ReportBrowser, ABuiltExampleReportShowsItsMotion) {
  const fs::path out = fs::temp_directory_path() / fmt::format("mechfab-browser-build-{}", getpid());
  fs::remove_all(out);
  const std::string cmd = fmt::format("'{}' build '{}' -o '{}' >'{}.log' 2>&1", MECHFAB_CLI,
                                      (test::source_dir() / "examples" / "three-leg.phn").string(), out.string(),
                                      out.string());
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_text(out.string() + ".log");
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

}  // namespace
}  // namespace mechfab
