// Bad scenes are refused with a clear message (BadInput), good ones pass.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "mechfab_support/test_support.hpp"

namespace mechfab {
namespace {

// Validation error message of a scene text (the text must parse).
std::string refusal(std::string_view text) {
  const Scene s = test::scene_of(text);
  auto r = validate_scene(s);
  if (r) return "";
  EXPECT_EQ(r.error().code, ErrorCode::BadInput);
  return r.error().message;
}

TEST(ValidateScene, AcceptsAPlainMechanism) {
  EXPECT_EQ(refusal("Scene.addCircle { geomID := 1; body := 1; pos := [0, 0]; radius := 1 };\n"
                    "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0] };"),
            "");
}

TEST(ValidateScene, RefusesDegenerateAndAbsurdNumbers) {
  EXPECT_NE(refusal("Scene.addBox { geomID := 1; pos := [0, 0]; size := [0, 1] }").find("size"), std::string::npos);
  EXPECT_NE(refusal("Scene.addCircle { geomID := 1; pos := [0, 0]; radius := -1 }").find("radius"), std::string::npos);
  EXPECT_NE(refusal("Scene.addCircle { geomID := 1; pos := [NaN, 0]; radius := 1 }").find("position"), std::string::npos);
  EXPECT_NE(refusal("Scene.addCircle { geomID := 1; pos := [1e300, 0]; radius := 1 }").find("position"), std::string::npos);
  EXPECT_NE(refusal("Scene.addCircle { geomID := 1; pos := [0, 0]; angle := +inf; radius := 1 }").find("angle"),
            std::string::npos);
  EXPECT_NE(refusal("Scene.addBox { geomID := 1; pos := [0, 0]; size := [1, 1]; density := -2 }").find("density"),
            std::string::npos);
  EXPECT_NE(refusal("Sim -> { gravityStrength = NaN };\nScene.addBox { geomID := 1; pos := [0, 0]; size := [1, 1] }")
                .find("gravity"),
            std::string::npos);
}

TEST(ValidateScene, RefusesBadOutlines) {
  EXPECT_NE(refusal("Scene.addPolygon { geomID := 1; pos := [0, 0]; surfaces := [[[0, 0], [1, 0]]] }").find("at least 3"),
            std::string::npos);
  EXPECT_NE(refusal("Scene.addPolygon { geomID := 1; pos := [0, 0]; surfaces := [[[0, 0], [1, 0], [2, 0]]] }")
                .find("zero area"),
            std::string::npos);
  EXPECT_NE(refusal("Scene.addPolygon { geomID := 1; pos := [0, 0]; surfaces := [[[0, 0], [1, 0], [1, 0], [0, 1]]] }")
                .find("zero-length"),
            std::string::npos);
  EXPECT_NE(refusal("Scene.addPolygon { geomID := 1; pos := [0, 0]; surfaces := [[[-1, -1], [1, -1], [1, 1], [-1, 1]], "
                    "[[5, 5], [5, 6], [6, 6]]] }")
                .find("outside"),
            std::string::npos);
}

TEST(ValidateScene, RefusesBrokenReferences) {
  EXPECT_NE(refusal("Scene.addBox { geomID := 1; pos := [0, 0]; size := [1, 1] };\n"
                    "Scene.addBox { geomID := 1; pos := [3, 0]; size := [1, 1] }")
                .find("duplicate geomID 1"),
            std::string::npos);
  const std::string missing = refusal(
      "Scene.addBox { geomID := 1; pos := [0, 0]; size := [1, 1] };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 42; geom0pos := [0, 0]; geom1pos := [0, 0] }");
  EXPECT_NE(missing.find("geom 42"), std::string::npos) << missing;
  EXPECT_NE(refusal("Scene.addBox { geomID := 1; pos := [0, 0]; size := [1, 1] };\n"
                    "Scene.addFixjoint { geom0 := 1; geom1 := 1; geom0pos := [0, 0]; geom1pos := [0, 0] }")
                .find("to itself"),
            std::string::npos);
}

TEST(ValidateScene, TenThousandVertexPolygonValidates) {
  // 10 000 vertices on a circle: the grid keeps the crossing test near-linear.
  std::string text = "Scene.addPolygon { geomID := 1; pos := [0, 0]; surfaces := [[";
  const int n = 10000;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * 3.14159265358979 * i / n;
    text += (i ? ", [" : "[") + std::to_string(std::cos(a)) + ", " + std::to_string(std::sin(a)) + "]";
  }
  text += "]] }";
  EXPECT_EQ(refusal(text), "");
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

// tests/scenes/: minimal scenes that reproduced bugs.
TEST(RegressionScenes, NonFiniteCrossingPolygonIsRefusedCleanly) {
  Diagnostics d;
  auto s = read_scene(test::source_dir() / "tests/scenes/nonfinite-crossing-polygon.phn", ReadOptions{}, d);
  ASSERT_FALSE(s.has_value());
  EXPECT_EQ(s.error().code, ErrorCode::BadInput);
  EXPECT_NE(s.error().message.find("not a finite coordinate"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace mechfab
