// Every stage dump reads back (issue 13): X_from_json(X_to_json(x)) dumps to the same text,
// on the examples' real stage outputs; and `build`'s own files, read back and dumped again,
// are byte-identical to what it wrote.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "../built_support.hpp"
#include "mechfab/stage_io.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;

class StageDumps : public ::testing::TestWithParam<const char*> {};

TEST_P(StageDumps, ReadBackAndDumpTheSame) {
  const auto& s = test::example(GetParam());
  const std::string t = trajectory_to_json(s.trajectory);
  auto t2 = trajectory_from_json(t);
  ASSERT_TRUE(t2) << to_string(t2.error());
  EXPECT_EQ(t2->frames.size(), s.trajectory.frames.size());
  EXPECT_EQ(trajectory_to_json(*t2), t);

  const std::string o = observations_to_json(s.observations, s.scene);
  auto o2 = observations_from_json(o);
  ASSERT_TRUE(o2) << to_string(o2.error());
  EXPECT_EQ(o2->contacts, s.observations.contacts);
  EXPECT_EQ(o2->detachments, s.observations.detachments);
  EXPECT_EQ(observations_to_json(*o2, s.scene), o);

  const auto& b = test::built_example(GetParam(), test::Through::Layout);
  const std::string l = layout_to_json(b.layout.orientation, b.layout.layout);
  auto l2 = layout_from_json(l);
  ASSERT_TRUE(l2) << to_string(l2.error());
  EXPECT_EQ(l2->second.intervals, b.layout.layout.intervals);
  EXPECT_EQ(layout_to_json(l2->first, l2->second), l);
}

INSTANTIATE_TEST_SUITE_P(Examples, StageDumps,
                         ::testing::Values("gear-pair.phn", "erase.phn", "detach.phn", "wheel.phn", "four-bars.phn",
                                           "scissor.phn", "frogger.phn"),
                         [](const auto& p) { return test::example_test_name(p.param); });

TEST(StageDumps, NotADumpIsBadInput) {
  for (const char* text : {"", "{", "{\"schema\": \"mechfab.trajectory/1\"}", "[1, 2]"}) {
    EXPECT_EQ(trajectory_from_json(text).error().code, ErrorCode::BadInput) << text;
    EXPECT_EQ(observations_from_json(text).error().code, ErrorCode::BadInput) << text;
    EXPECT_EQ(layout_from_json(text).error().code, ErrorCode::BadInput) << text;
  }
  const std::string bad_name = R"({"schema": "mechfab.observations/1", "parts": ["Q5"]})";
  EXPECT_EQ(observations_from_json(bad_name).error().code, ErrorCode::BadInput);
}

// What `build` wrote regenerates byte for byte from its own reading.
TEST(StageDumps, TheBuildsFilesRegenerate) {
  const fs::path out = fs::temp_directory_path() / fmt::format("mechfab-dumps-{}", ::getpid());
  fs::remove_all(out);
  const std::string cmd = fmt::format("'{}' build '{}' -o '{}' --stop-after layout >/dev/null 2>&1", MECHFAB_CLI,
                                      (test::source_dir() / "examples" / "detach.phn").string(), out.string());
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string t = test::read_text(out / "trajectory.json"), o = test::read_text(out / "observations.json"),
                    l = test::read_text(out / "layout.json");
  const auto& s = test::example("detach.phn");
  EXPECT_EQ(trajectory_to_json(trajectory_from_json(t).value()), t);
  EXPECT_EQ(observations_to_json(observations_from_json(o).value(), s.scene), o);
  const auto lay = layout_from_json(l).value();
  EXPECT_EQ(layout_to_json(lay.first, lay.second), l);
  fs::remove_all(out);
}

}  // namespace
}  // namespace mechfab
