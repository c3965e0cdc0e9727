// libFuzzer target: Thyme text -> document -> scene -> validation. Must never crash or hang.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mechfab/read_scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  mechfab::Diagnostics diagnostics;
  auto scene = mechfab::scene_from_thyme(text, "fuzz.phn", diagnostics);
  if (scene) {
    (void)mechfab::validate_scene(*scene);
    // What the writer produces must read back.
    (void)mechfab::scene_from_thyme(mechfab::scene_to_thyme(*scene), "fuzz-rt.phn", diagnostics);
  }
  return 0;
}
