// libFuzzer target: native JSON scene text -> scene -> validation -> JSON again.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mechfab/read_scene.hpp"
#include "mechfab/scene_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto scene = mechfab::scene_from_json(text, "fuzz.json");
  if (scene && mechfab::validate_scene(*scene)) (void)mechfab::scene_to_json(*scene);
  (void)mechfab::settings_from_json(text, "fuzz.mechfab.json");
  return 0;
}
