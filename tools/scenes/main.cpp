// mechfab-scenes: writes mechfab's example scenes and the zoo (Algodoo .phn
// files, checked before they are written), from the scene library.  The
// test Examples.AreWhatTheGeneratorsMake checks that the bundled files are
// what it makes.
//
//   mechfab-scenes zoo      [--out DIR] [--only a,b]
//   mechfab-scenes examples [--out DIR] [--only a,b] [--quiet]
#include <set>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "generators.hpp"

#ifndef MECHFAB_SCENES_REPO_ROOT
#define MECHFAB_SCENES_REPO_ROOT "."
#endif

namespace {

// "a,b,,c" -> {a, b, c}
std::set<std::string> split_names(const std::string& s) {
  std::set<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) {
      out.insert(item);
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Generate the mechfab example scenes and the zoo (Algodoo 2.1 .phn text files)"};
  app.require_subcommand(1);
  const std::string root = MECHFAB_SCENES_REPO_ROOT;

  std::string zoo_out = root + "/examples/zoo";
  std::string zoo_only;
  std::string zoo_golden;
  CLI::App* zoo = app.add_subcommand("zoo", "write examples/zoo/*.phn and its README");
  zoo->add_option("--out", zoo_out, "output directory")->capture_default_str();
  zoo->add_option("--only", zoo_only, "comma separated scene names (no README)");
  zoo->add_option("--golden", zoo_golden, "tests/golden/zoo.json for the README's last column");

  std::string ex_out = root + "/examples";
  std::string ex_only;
  bool ex_quiet = false;
  CLI::App* examples = app.add_subcommand("examples", "write examples/*.phn, sidecars and README");
  examples->add_option("--out", ex_out, "output directory")->capture_default_str();
  examples->add_option("--only", ex_only, "comma separated scene names (no README)");
  examples->add_flag("--quiet", ex_quiet, "no per-check log");

  CLI11_PARSE(app, argc, argv);

  if (zoo->parsed()) {
    return mechfab::scenes::generate_zoo(zoo_out, split_names(zoo_only), zoo_golden);
  }
  return mechfab::scenes::generate_examples(ex_out, split_names(ex_only), ex_quiet);
}
