// libFuzzer target: .phz archive bytes -> scene.phn -> scene.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mechfab/read_scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto text = mechfab::unpack_phz(bytes, "fuzz.phz", 8u << 20);
  if (text) {
    mechfab::Diagnostics diagnostics;
    auto scene = mechfab::scene_from_thyme(*text, "fuzz.phz/scene.phn", diagnostics);
    if (scene) (void)mechfab::validate_scene(*scene);
  }
  return 0;
}
