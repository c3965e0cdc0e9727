// The native JSON scene and the settings sidecar.
#include <cmath>

#include <gtest/gtest.h>

#include "mechfab_support/test_support.hpp"
#include "mechfab/scene_json.hpp"

namespace mechfab {
namespace {

TEST(SceneJson, RoundTripsEveryField) {
  Scene s = test::scene_of(
      "FileInfo -> { title = \"t \\\"q\\\"\" };\nSim -> { gravitySwitch = false };\n"
      "Scene.addPlane { geomID := 3; pos := [0, -1]; angle := 1.5707963; killer := true };\n"
      "Scene.addBox { geomID := 1; body := 2; pos := [0.1, 0.2]; angle := -0; size := [1e-3, 2.5]; collideSet := 7;\n"
      "  heteroCollide := true; glued := true; friction := +inf; color := [0.1, 0.2, 0.3, 0.4] };\n"
      "Scene.addPolygon { geomID := 2; body := 2; pos := [1, 1]; surfaces := [[[-1, -1], [1, -1], [0, 2]]] };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0.1, 0.2]; motor := true;\n"
      "  motorSpeed := 3.25; ccw := true; motorTorque := 12.5; autoBrake := true };\n"
      "Scene.addFixjoint { geom0 := 2; geom1 := 1; geom0pos := [0, 0]; geom1pos := [0.9, 0.8] };\n"
      "Scene.addSpring { length := 1 };");
  s.excluded = {2};
  auto back = scene_from_json(scene_to_json(s), "s.json");
  ASSERT_TRUE(back.has_value()) << to_string(back.error());
  EXPECT_TRUE(*back == s);
  EXPECT_TRUE(std::isinf(back->geoms[0].friction));
  EXPECT_EQ(back->unsupported.at("spring"), 1);
  EXPECT_EQ(scene_to_json(*back), scene_to_json(s)) << "serialization is deterministic";
}

TEST(SceneJson, SyntaxErrorsHaveLineAndColumn) {
  auto r = scene_from_json("{\n  \"schema\": \"mechfab.scene/1\",\n  \"geoms\": [ }\n", "bad.json");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::BadInput);
  EXPECT_EQ(r.error().location.line, 3);
  EXPECT_GT(r.error().location.column, 0);
}

TEST(SceneJson, SchemaAndTypeErrorsNameThePath) {
  auto r = scene_from_json(R"({"schema": "other/2"})", "x.json");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("schema"), std::string::npos);
  r = scene_from_json(R"({"schema": "mechfab.scene/1", "geoms": [{"id": 1, "kind": "box", "pos_m": [0, "a"], "size_m": [1, 1]}]})",
                      "x.json");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("geoms[0].pos_m[1]"), std::string::npos) << r.error().message;
  r = scene_from_json(R"({"schema": "mechfab.scene/1", "geoms": [{"id": 1, "kind": "blob", "pos_m": [0, 0]}]})", "x.json");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("geoms[0].kind"), std::string::npos);
}

TEST(Settings, SidecarParsesAndApplies) {
  auto s = settings_from_json(R"({"schema": "mechfab.settings/1", "exclude": {"geoms": [2], "colors": ["#ff0000"]}})",
                              "s.json");
  ASSERT_TRUE(s.has_value()) << to_string(s.error());
  Scene scene = test::scene_of(
      "Scene.addBox { geomID := 1; pos := [0, 0]; size := [1, 1]; color := [1, 0, 0, 1] };\n"
      "Scene.addBox { geomID := 2; pos := [2, 0]; size := [1, 1] };\n"
      "Scene.addBox { geomID := 3; pos := [4, 0]; size := [1, 1]; color := [1, 0.5, 0, 1] };");
  auto applied = apply_settings(scene, *s);
  ASSERT_TRUE(applied.has_value());
  EXPECT_EQ(applied->excluded, (std::vector<GeomId>{1, 2}));
  auto missing = apply_settings(scene, SceneSettings{.exclude_geoms = {99}, .exclude_colors = {}});
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().message.find("99"), std::string::npos);
  EXPECT_EQ(sidecar_path("dir/scissor.phn"), std::filesystem::path("dir/scissor.mechfab.json"));
  EXPECT_FALSE(parse_hex_color("#12345").has_value());
  EXPECT_FALSE(settings_from_json(R"({"schema": "mechfab.settings/1", "exclude": {"colors": ["red"]}})", "s").has_value());
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

TEST(RegressionScenes, JsonNumberOverflowIsBadInput) {
  Diagnostics d;
  auto s = read_scene(test::source_dir() / "tests/scenes/json-number-overflow.json", ReadOptions{}, d);
  ASSERT_FALSE(s.has_value());
  EXPECT_EQ(s.error().code, ErrorCode::BadInput);
  EXPECT_NE(s.error().message.find("number overflow"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace mechfab
