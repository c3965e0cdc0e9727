// Speed of the read stage on the two largest real scenes (about 2 MB of Thyme each).
// Run: build/bench/mechfab_bench --benchmark_repetitions=9 --benchmark_report_aggregates_only=true
#include <filesystem>
#include <fstream>
#include <sstream>

#include <benchmark/benchmark.h>

#include "mechfab/read_scene.hpp"
#include "mechfab/thyme.hpp"

namespace {

const char* const kLarge[] = {"scenes/algodoo/phun-js-box2d/rainingmen.phz", "scenes/algodoo/algodoo-stuff/196414_.phz"};

std::filesystem::path scene_path(int i) { return std::filesystem::path(MECHFAB_SHARED_DIR) / kLarge[i]; }

std::string unpacked(int i) {
  std::ifstream in(scene_path(i), std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return *mechfab::unpack_phz(s.str(), "bench.phz", 64u << 20);
}

// Lexing and parsing only.
void BM_ParseThyme(benchmark::State& state) {
  const std::string text = unpacked(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto doc = mechfab::parse_thyme(text, "bench.phn");
    benchmark::DoNotOptimize(doc);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
  state.SetLabel(kLarge[state.range(0)]);
}
BENCHMARK(BM_ParseThyme)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The whole read stage: file, unzip, parse, scene model, validation.
void BM_ReadScene(benchmark::State& state) {
  const auto path = scene_path(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    mechfab::Diagnostics d;
    auto scene = mechfab::read_scene(path, {}, d);
    if (!scene) state.SkipWithError("read failed");
    benchmark::DoNotOptimize(scene);
  }
  state.SetLabel(kLarge[state.range(0)]);
}
BENCHMARK(BM_ReadScene)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
