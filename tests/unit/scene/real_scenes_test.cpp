// All 51 real Algodoo scenes in ../shared and all bundled examples: read without error,
// counts as in the golden file, and phn -> model -> json -> model (and -> phn) unchanged.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mechfab_support/test_support.hpp"
#include "mechfab/pipeline.hpp"
#include "mechfab/scene_json.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> real_scenes() {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(test::shared_dir() / "scenes" / "algodoo", ec)) return out;  // CorpusIsPresent fails
  for (const auto& e : fs::recursive_directory_iterator(test::shared_dir() / "scenes" / "algodoo"))
    if (e.path().extension() == ".phz") out.push_back(fs::relative(e.path(), test::shared_dir()).string());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> examples() {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(test::source_dir() / "examples", ec)) return out;  // TheNamedExamplesExist fails
  for (const auto& e : fs::directory_iterator(test::source_dir() / "examples"))
    if (e.path().extension() == ".phn") out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

void expect_round_trips(const Scene& scene) {
  auto from_json = scene_from_json(scene_to_json(scene), "rt.json");
  ASSERT_TRUE(from_json.has_value()) << to_string(from_json.error());
  EXPECT_TRUE(*from_json == scene) << "phn -> model -> json -> model changed the scene";
  Diagnostics d;
  auto from_phn = scene_from_thyme(scene_to_thyme(scene), "rt.phn", d);
  ASSERT_TRUE(from_phn.has_value()) << to_string(from_phn.error());
  Scene expected = scene;
  expected.excluded.clear();     // settings and unsupported kinds do not travel in .phn
  expected.unsupported.clear();
  EXPECT_TRUE(*from_phn == expected) << "model -> phn -> model changed the scene";
  EXPECT_TRUE(validate_scene(*from_phn).has_value());
}

TEST(RealScenes, CorpusIsPresent) { EXPECT_EQ(real_scenes().size(), 51u); }

class RealScene : public ::testing::TestWithParam<std::string> {};

TEST_P(RealScene, ReadsWithGoldenCountsAndRoundTrips) {
  static const nlohmann::json golden =
      nlohmann::json::parse(test::read_text(test::source_dir() / "tests" / "golden" / "algodoo_scenes.json"));
  Diagnostics d;
  auto scene = read_scene(test::shared_dir() / GetParam(), ReadOptions{}, d);
  ASSERT_TRUE(scene.has_value()) << to_string(scene.error());
  const SceneSummary s = summarize_scene(*scene, 150.0);
  const auto& g = golden.at("scenes").at(GetParam());
  EXPECT_EQ(s.boxes, g.at("boxes").get<int>());
  EXPECT_EQ(s.circles, g.at("circles").get<int>());
  EXPECT_EQ(s.polygons, g.at("polygons").get<int>());
  EXPECT_EQ(s.hinges, g.at("hinges").get<int>());
  EXPECT_EQ(s.fixjoints, g.at("fixjoints").get<int>());
  EXPECT_EQ(s.motors, g.at("motors").get<int>());
  if (s.parts + s.background_geoms > 0) {
    EXPECT_NEAR(std::max(s.size_mm.x, s.size_mm.y), 150.0, 1e-9);
  }
  expect_round_trips(*scene);
}

INSTANTIATE_TEST_SUITE_P(Corpus, RealScene, ::testing::ValuesIn(real_scenes()),
                         [](const auto& p) {
                           std::string n = p.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(Examples, TheNamedExamplesExist) {
  for (const char* name : {"gear-pair.phn", "gear-train.phn", "wheel.phn", "three-leg.phn", "rack-slider.phn",
                           "scissor.phn", "erase.phn", "detach.phn", "four-bars.phn", "eagle.phn", "frogger.phn"})
    EXPECT_TRUE(fs::exists(test::source_dir() / "examples" / name)) << name;
}

class Example : public ::testing::TestWithParam<std::string> {};

TEST_P(Example, ReadsCleanlyWithMovingPartsAndRoundTrips) {
  LoadOptions o;
  o.input = test::source_dir() / "examples" / GetParam();
  Diagnostics d;
  auto loaded = load_scene(o, d);
  ASSERT_TRUE(loaded.has_value()) << to_string(loaded.error());
  EXPECT_TRUE(d.warnings.empty()) << "examples are written by the team and must read without warnings: "
                                  << d.warnings.front().message;
  const SceneSummary s = summarize_scene(loaded->scene, 150.0);
  EXPECT_GE(s.parts, 2);
  EXPECT_GE(s.hinges, 1);
  EXPECT_GE(s.motors, 1);
  // The first lines say what the example shows.
  EXPECT_NE(test::read_text(o.input).find("// mechfab example:"), std::string::npos);
  expect_round_trips(loaded->scene);
}

INSTANTIATE_TEST_SUITE_P(Bundled, Example, ::testing::ValuesIn(examples()), [](const auto& p) {
  std::string n = p.param;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
});

TEST(Examples, SizesAndExclusions) {
  auto summary_of = [](const char* name) {
    LoadOptions o;
    o.input = test::source_dir() / "examples" / name;
    Diagnostics d;
    auto loaded = load_scene(o, d);
    EXPECT_TRUE(loaded.has_value());
    return loaded ? summarize_scene(loaded->scene, 150.0) : SceneSummary{};
  };
  EXPECT_GE(summary_of("eagle.phn").parts, 15);
  EXPECT_GE(summary_of("frogger.phn").parts, 25);
  const SceneSummary scissor = summary_of("scissor.phn");
  EXPECT_GE(scissor.excluded, 1) << "scissor.mechfab.json marks the driver parts";
}

}  // namespace
}  // namespace mechfab
