// The demonstration side of `learn` on the shipped set (demos/: 5 trials): reading, zero-phase
// filtering, segmentation, reference frames and DTW alignment of the five primitives.
// Run: build/tests/bench/bench_demo --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "demo/dtw.hpp"
#include "demo/filter.hpp"
#include "demo/io.hpp"

namespace {

using namespace stentsew::demo;

const std::string kDemos = std::string(STENTSEW_SOURCE_DIR) + "/demos";

std::array<std::vector<PrimitiveSamples>, 5> prepare(const DemoSet& set) {
  std::array<std::vector<PrimitiveSamples>, 5> per;
  for (const Trial& raw : set.trials) {
    const Trial f = lowPass(raw, {});
    const SegmentationResult seg = segmentTrial(f, {});
    for (const Segment& s : seg.segments)
      per[s.primitive - 1].push_back(expressInReferenceFrame(f, s, set.meta, seg.segments.front().begin));
  }
  return per;
}

void BM_ReadDemoSet(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(readDemoSet(kDemos));
}
BENCHMARK(BM_ReadDemoSet)->Unit(benchmark::kMillisecond);

void BM_FilterSegmentFrames(benchmark::State& state) {
  const DemoSet set = readDemoSet(kDemos).set;
  for (auto _ : state) benchmark::DoNotOptimize(prepare(set));
}
BENCHMARK(BM_FilterSegmentFrames)->Unit(benchmark::kMillisecond);

void BM_AlignAllPrimitives(benchmark::State& state) {
  const auto per = prepare(readDemoSet(kDemos).set);
  for (auto _ : state)
    for (const auto& trials : per) benchmark::DoNotOptimize(alignTrials(trials, {}));
}
BENCHMARK(BM_AlignAllPrimitives)->Unit(benchmark::kMillisecond);

void BM_WholeDemoSide(benchmark::State& state) {
  for (auto _ : state) {
    const auto per = prepare(readDemoSet(kDemos).set);
    for (const auto& trials : per) benchmark::DoNotOptimize(alignTrials(trials, {}));
  }
}
BENCHMARK(BM_WholeDemoSide)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
