// Rendering time of the simulated scenes at the rig's full 1280x1024 and at the demo's size (the
// simulator's speed target, "seconds, not minutes", is a benchmark, not a timed test).
#include <benchmark/benchmark.h>

#include "msstereo/scene.hpp"

namespace {

void BM_RenderScene(benchmark::State& state, const char* name) {
  const msstereo::SceneSpec spec = msstereo::namedScene(name);
  for (auto _ : state) benchmark::DoNotOptimize(msstereo::renderScene(spec).rgb.data);
}

// What `msstereo demo` renders: post-hedge at 640x512 without the gray card.
void BM_RenderDemoSize(benchmark::State& state) {
  msstereo::SceneSpec spec = msstereo::namedScene("post-hedge");
  msstereo::resizeSceneRig(spec, 640, 512);
  spec.rig.gray_card_rows = 0;
  for (auto _ : state) benchmark::DoNotOptimize(msstereo::renderScene(spec).rgb.data);
}

}  // namespace

BENCHMARK_CAPTURE(BM_RenderScene, rod_hedge, "rod-hedge")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RenderScene, tall_vegetation, "tall-vegetation")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderDemoSize)->Unit(benchmark::kMillisecond);
