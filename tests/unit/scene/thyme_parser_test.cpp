// The Thyme parser on every construct seen in real saves, and on broken text.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "mechfab/thyme.hpp"

namespace mechfab {
namespace {

ThymeDocument parse_ok(std::string_view text) {
  auto doc = parse_thyme(text, "t.phn");
  EXPECT_TRUE(doc.has_value()) << (doc ? "" : to_string(doc.error()));
  return doc ? *doc : ThymeDocument{};
}

Error parse_error(std::string_view text) {
  auto doc = parse_thyme(text, "t.phn");
  EXPECT_FALSE(doc.has_value());
  return doc ? Error{} : doc.error();
}

const ThymeValue& field(const ThymeStatement& st, std::string_view name) {
  const ThymeField* f = find_field(st.value, name);
  if (!f) throw std::runtime_error("missing field " + std::string(name));
  return f->value;
}

TEST(ThymeParser, StatementKindsBomAndComments) {
  const auto doc = parse_ok(
      "\xEF\xBB\xBF// FileVersion 21\n/* block\ncomment */\nSim -> {\n  gravityStrength = 9.8;\n  x = 1\n};\n"
      "Scene.my.counter := 3;\nScene.addBox {\n  size := [1, 2]\n}");
  ASSERT_EQ(doc.statements.size(), 3u);
  EXPECT_EQ(doc.statements[0].kind, ThymeStatement::Kind::Settings);
  EXPECT_EQ(doc.statements[0].path, "sim");
  EXPECT_EQ(doc.statements[0].line, 4);
  EXPECT_EQ(doc.statements[1].kind, ThymeStatement::Kind::Assign);
  EXPECT_EQ(doc.statements[1].path, "scene.my.counter");
  EXPECT_EQ(doc.statements[2].kind, ThymeStatement::Kind::Call);
  EXPECT_EQ(doc.statements[2].path, "scene.addbox");  // missing final ';' accepted
  EXPECT_EQ(field(doc.statements[2], "size").items.size(), 2u);
}

TEST(ThymeParser, NumberForms) {
  const auto doc = parse_ok(
      "S -> { a = 9.; b = 1.0e-006; c = +inf; d = NaN; e = -0; f = -9.9e+9; g = -inf; h = .5; i = 9.9e-009 }");
  const auto& st = doc.statements.at(0);
  EXPECT_DOUBLE_EQ(field(st, "a").number, 9.0);
  EXPECT_DOUBLE_EQ(field(st, "b").number, 1e-6);
  EXPECT_TRUE(std::isinf(field(st, "c").number) && field(st, "c").number > 0);
  EXPECT_TRUE(std::isnan(field(st, "d").number));
  EXPECT_EQ(field(st, "e").number, 0.0);
  EXPECT_TRUE(std::signbit(field(st, "e").number));
  EXPECT_DOUBLE_EQ(field(st, "f").number, -9.9e9);
  EXPECT_TRUE(std::isinf(field(st, "g").number) && field(st, "g").number < 0);
  EXPECT_DOUBLE_EQ(field(st, "h").number, 0.5);
  EXPECT_DOUBLE_EQ(field(st, "i").number, 9.9e-9);
}

TEST(ThymeParser, StringsWithEscapes) {
  const auto doc = parse_ok(R"(S -> { t = "a \"q\" \n b \\ }; c" })");
  EXPECT_EQ(field(doc.statements.at(0), "t").text, "a \"q\" \n b \\ }; c");
}

TEST(ThymeParser, ClosuresAndReactiveValuesAreSkippedRespectingStrings) {
  const auto doc = parse_ok(
      "Scene.addCircle {\n  onCollide := (e)=>{ x = \"};{\"; if (a) { b } };\n  color := { [1, 0, 0, 1] };\n"
      "  text := Scene.my.t + \"!\";\n  radius := 0.5\n};");
  const auto& st = doc.statements.at(0);
  EXPECT_EQ(field(st, "oncollide").kind, ThymeValue::Kind::Code);
  EXPECT_EQ(field(st, "color").kind, ThymeValue::Kind::Code);
  EXPECT_EQ(field(st, "text").kind, ThymeValue::Kind::Code);
  EXPECT_EQ(field(st, "text").text, "Scene.my.t + \"!\"");
  EXPECT_DOUBLE_EQ(field(st, "radius").number, 0.5);
}

TEST(ThymeParser, NamesAreCaseInsensitive) {
  const auto doc = parse_ok("SCENE.ADDBOX { GeomID := 4; SIZE := [1, 1]; Glued := TRUE }");
  const auto& st = doc.statements.at(0);
  EXPECT_EQ(st.path, "scene.addbox");
  EXPECT_EQ(field(st, "geomid").number, 4.0);
  EXPECT_TRUE(field(st, "glued").boolean);
}

TEST(ThymeParser, PhunEraForms) {
  const auto doc = parse_ok(
      "Scene.Camera.pan = [1, 2];\nScene.addPolygon { vecs = [[0, 0], [1, 0], [0, 1]]; collide = false; body = 1 };");
  ASSERT_EQ(doc.statements.size(), 2u);
  EXPECT_EQ(doc.statements[0].kind, ThymeStatement::Kind::Assign);
  EXPECT_EQ(field(doc.statements[1], "vecs").items.size(), 3u);
  EXPECT_FALSE(field(doc.statements[1], "collide").boolean);
}

TEST(ThymeParser, ErrorsCarryLineAndColumn) {
  Error e = parse_error("S -> {\n  t = \"never closed\n}");
  EXPECT_EQ(e.code, ErrorCode::BadInput);
  EXPECT_EQ(e.location.line, 2);
  EXPECT_EQ(e.location.column, 7);
  EXPECT_NE(e.message.find("unterminated string"), std::string::npos);

  e = parse_error("Scene.addBox {\n  size := [1, 2]\n");
  EXPECT_NE(e.message.find("unterminated '{'"), std::string::npos) << e.message;

  e = parse_error("Scene.addBox {\n  size [1, 2]\n};");
  EXPECT_EQ(e.location.line, 2);
  EXPECT_NE(e.message.find("expected ':=' or '='"), std::string::npos) << e.message;

  e = parse_error("/* never closed");
  EXPECT_NE(e.message.find("unterminated comment"), std::string::npos);

  e = parse_error("S -> { a = (1, 2]; };");
  EXPECT_NE(e.message.find("does not close"), std::string::npos) << e.message;

  e = parse_error("42;");
  EXPECT_NE(e.message.find("expected a statement"), std::string::npos);
}

TEST(ThymeParser, DeepNestingIsAnErrorNotAStackOverflow) {
  for (const char* open : {"[", "{", "("}) {
    std::string text = "S -> { a = ";
    for (int i = 0; i < 100000; ++i) text += open;
    const Error e = parse_error(text);
    EXPECT_NE(e.message.find("nesting too deep"), std::string::npos) << open << ": " << e.message;
  }
}

TEST(ThymeParser, BinaryDataIsRefused) {
  const std::string text("Scene.addBox {\n\0\x01\x02", 18);
  const Error e = parse_error(text);
  EXPECT_EQ(e.location.line, 2);
}

}  // namespace
}  // namespace mechfab
