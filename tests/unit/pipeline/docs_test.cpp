// docs/ARCHITECTURE.md against the tree (issue 17, item 6): its table of rooms names each
// folder of src/ once, and its table of files names every file of src/ and include/, and
// nothing that is not there.
#include <filesystem>
#include <regex>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "mechfab_support/test_support.hpp"

namespace mechfab {
namespace {

namespace fs = std::filesystem;

// The text of the section that starts with the heading `title` (up to the next "## ").
std::string section(const std::string& doc, const std::string& title) {
  const auto at = doc.find("\n## " + title + "\n");
  if (at == std::string::npos) return "";
  const auto end = doc.find("\n## ", at + 4);
  return doc.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

// The paths in backquotes that begin with one of `roots` (`src/`, `include/`).
std::set<std::string> quoted_paths(const std::string& text) {
  std::set<std::string> out;
  const std::regex path("`((src|include)/[^`]*)`");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), path); it != std::sregex_iterator(); ++it)
    out.insert((*it)[1].str());
  return out;
}

std::string architecture() { return test::read_text(test::source_dir() / "docs" / "ARCHITECTURE.md"); }

TEST(Docs, TheRoomsTableMatchesTheTree) {
  const std::string rooms = section(architecture(), "Rooms");
  ASSERT_FALSE(rooms.empty()) << "docs/ARCHITECTURE.md has no \"## Rooms\" section";
  std::set<std::string> listed;
  const std::regex row(R"(\n\| `src/([a-z_]+)/` \| ([^|\n]+) \|)");
  for (auto it = std::sregex_iterator(rooms.begin(), rooms.end(), row); it != std::sregex_iterator(); ++it) {
    EXPECT_TRUE(listed.insert((*it)[1].str()).second) << "room listed twice: src/" << (*it)[1].str();
    EXPECT_GT((*it)[2].str().size(), 10u) << "src/" << (*it)[1].str() << " has no purpose";
  }
  std::set<std::string> tree;
  for (const auto& e : fs::directory_iterator(test::source_dir() / "src"))
    if (e.is_directory()) tree.insert(e.path().filename().string());
  EXPECT_EQ(listed, tree) << "the rooms of docs/ARCHITECTURE.md are not the folders of src/";
}

TEST(Docs, TheFilesTableNamesEveryFileOfTheTree) {
  const std::set<std::string> listed = quoted_paths(section(architecture(), "Files"));
  ASSERT_FALSE(listed.empty()) << "docs/ARCHITECTURE.md has no \"## Files\" table";
  for (const char* root : {"src", "include"})
    for (const auto& e : fs::recursive_directory_iterator(test::source_dir() / root)) {
      if (!e.is_regular_file()) continue;
      const std::string rel = fs::relative(e.path(), test::source_dir()).generic_string();
      EXPECT_TRUE(listed.contains(rel)) << rel << " is not in the Files table of docs/ARCHITECTURE.md";
    }
  for (const std::string& p : listed) {
    if (p.find('<') != std::string::npos || p.find('*') != std::string::npos) continue;  // a pattern
    EXPECT_TRUE(fs::exists(test::source_dir() / p)) << p << " is in the Files table but not in the tree";
  }
}

}  // namespace
}  // namespace mechfab
