// The two scene generators behind the mechfab-scenes tool.  Each writes its
// .phn files (and sidecars, README) into out_dir, prints one line per scene
// and returns the process exit status: 0, or 1 when a scene failed its checks
// (a failed scene's file is removed, never left behind).
#pragma once

#include <set>
#include <string>

namespace mechfab::scenes {

// The example scenes (examples.cpp).  'only' empty =
// all scenes (and the README); 'quiet' suppresses the per-check log.
int generate_examples(const std::string& out_dir, const std::set<std::string>& only, bool quiet);

// The zoo (zoo.cpp).  'golden' is tests/golden/zoo.json,
// read for the README's last column (empty: the copy in the source tree).
int generate_zoo(const std::string& out_dir, const std::set<std::string>& only,
                 const std::string& golden = "");

}  // namespace mechfab::scenes
