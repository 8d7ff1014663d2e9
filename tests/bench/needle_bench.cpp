// Needle detection on rendered 640 x 480 images of the cell's driver A holding the needle
// (tests/support/needle_scenes.hpp): the line filter on its region of interest alone, and
// the whole detection (ROI, filter, coarse grid, NLopt refinement, centreline fit) mono and
// stereo. Eight seeded scenes are cycled through.
// Run: build/tests/bench/bench_needle --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "support/needle_scenes.hpp"
#include "vision/needle_detector.hpp"

namespace {

using namespace stentsew;

// One core: OpenCV's own threads off.
const bool kSingleThreaded = (cv::setNumThreads(1), true);

struct Case {
  std::vector<vision::NeedleView> stereo;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> all = [] {
    const vision::StereoCamera cam = test::cellStereoCamera();
    const sim::StereoRenderer renderer(cam);
    std::mt19937 rng(7);
    std::vector<Case> out;
    for (int i = 0; i < 8; ++i) {
      const test::NeedleCase c = test::randomNeedleCase(rng, true);
      const sim::StereoFrame f = renderer.render(c.scene, geom::Pose::Identity(), i);
      out.push_back({{{f.left.image, cam.left, c.T_l_d},
                      {f.right.image, cam.right, cam.T_l_r.inverse() * c.T_l_d}}});
    }
    return out;
  }();
  return all;
}

void BM_LineFilterRoi(benchmark::State& state) {
  const vision::NeedleModel needle;
  const vision::NeedleDetectorOptions opt;
  std::size_t i = 0;
  double area = 0;
  for (auto _ : state) {
    const vision::NeedleView& v = cases()[i++ % cases().size()].stereo[0];
    const cv::Rect roi = vision::needleSearchRoi(v.camera, v.T_c_d, needle, opt.range, opt.roi_margin);
    area += roi.area();
    benchmark::DoNotOptimize(vision::lineFilter(v.image, roi, opt.filter));
  }
  state.counters["roi_px"] = area / state.iterations();
}

void BM_DetectNeedleMono(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    const std::vector<vision::NeedleView> views{cases()[i++ % cases().size()].stereo[0]};
    benchmark::DoNotOptimize(vision::detectNeedle(views, {}, {}));
  }
}

void BM_DetectNeedleStereo(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(vision::detectNeedle(cases()[i++ % cases().size()].stereo, {}, {}));
}

}  // namespace

BENCHMARK(BM_LineFilterRoi)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectNeedleMono)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectNeedleStereo)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
