// libFuzzer target: Thyme text -> document -> scene -> validation. Must never crash or hang.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "mechfab/read_scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  mechfab::Diagnostics diagnostics;
  auto scene = mechfab::scene_from_thyme(text, "fuzz.phn", diagnostics);
  if (scene && mechfab::validate_scene(*scene)) {
    // A valid scene written back as Thyme must read back valid: a writer bug is a crash here.
    auto again = mechfab::scene_from_thyme(mechfab::scene_to_thyme(*scene), "fuzz-rt.phn", diagnostics);
    if (!again || !mechfab::validate_scene(*again)) std::abort();
  }
  return 0;
}
