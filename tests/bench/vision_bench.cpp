// Vision benchmarks per 640 x 480 frame, one core: ArUco detection, corner refinement, and
// the full detection (detection + refinement + every marker's IPPE pose + the rigid-body
// poses of all three adaptors), mono and stereo. The frame is rendered (lib/sim, default
// noise model) with the mandrel adaptor and both driver adaptors in view.
// Run: build/tests/bench/bench_vision --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <random>

#include "vision/rendered_adaptors.hpp"
#include "vision/marker_pose.hpp"
#include "vision/rigid_body_pose.hpp"
#include "vision/stereo.hpp"

namespace {

using namespace stentsew;

struct Fixture {
  std::vector<vision::MarkerBody> bodies;
  sim::StereoFrame frames;
  Fixture() {
    cv::setNumThreads(1);
    const auto& c = test::defaultCell();
    bodies = cell::markerBodies(c);
    std::mt19937_64 rng(7);
    sim::Scene scene;
    const Eigen::Vector3d where[3] = {{0.0, 0.035, 0.45}, {-0.075, -0.04, 0.45}, {0.075, -0.04, 0.45}};
    const cell::PrismAdaptor* adaptors[3] = {&c.mandrel_adaptor, &c.needle_drivers[0].adaptor,
                                             &c.needle_drivers[1].adaptor};
    for (int i = 0; i < 3; ++i) {
      geom::Pose T = test::randomAdaptorPose(rng, 0.45);
      T.translation() = where[i];
      scene.adaptors.push_back(sim::adaptorItem(*adaptors[i], bodies[i].name, T));
    }
    frames = sim::StereoRenderer(test::defaultStereo()).render(scene, geom::Pose::Identity(), 8);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_ArucoDetectMarkers(benchmark::State& state) {
  const auto& f = fixture();
  vision::MarkerDetectorOptions o;
  o.refinement = vision::CornerRefinement::None;
  const vision::MarkerDetector det("DICT_4X4_50", o, &test::defaultStereo().left);
  std::size_t n = 0;
  for (auto _ : state) {
    auto m = det.detect(f.frames.left.image);
    n = m.size();
    benchmark::DoNotOptimize(m);
  }
  state.counters["markers"] = static_cast<double>(n);
}
BENCHMARK(BM_ArucoDetectMarkers)->Unit(benchmark::kMillisecond);

void BM_EdgeLineRefinement(benchmark::State& state) {
  const auto& f = fixture();
  vision::MarkerDetectorOptions o;
  o.refinement = vision::CornerRefinement::None;
  const vision::MarkerDetector raw("DICT_4X4_50", o, &test::defaultStereo().left);
  const vision::MarkerDetector det("DICT_4X4_50", {}, &test::defaultStereo().left);
  const auto start = raw.detect(f.frames.left.image);
  for (auto _ : state) {
    auto m = start;
    det.refineCorners(f.frames.left.image, m);
    benchmark::DoNotOptimize(m);
  }
  state.counters["markers"] = static_cast<double>(start.size());
}
BENCHMARK(BM_EdgeLineRefinement)->Unit(benchmark::kMillisecond);

// Issue 5's "full detection": ArUco + refinement + marker poses + the poses of all adaptors.
void BM_FullDetectionMono(benchmark::State& state) {
  const auto& f = fixture();
  const auto& cam = test::defaultStereo().left;
  const vision::MarkerDetector det("DICT_4X4_50", {}, &cam);
  int found = 0;
  for (auto _ : state) {
    const auto m = det.detect(f.frames.left.image);
    for (const auto& o : m) benchmark::DoNotOptimize(vision::estimateMarkerPose(o, 0.02, cam));
    found = 0;
    for (const auto& b : f.bodies) found += vision::estimateBodyPose(b, m, cam).ok;
  }
  state.counters["bodies"] = found;
}
BENCHMARK(BM_FullDetectionMono)->Unit(benchmark::kMillisecond);

void BM_FullDetectionStereo(benchmark::State& state) {
  const auto& f = fixture();
  const auto& s = test::defaultStereo();
  const vision::MarkerDetector left("DICT_4X4_50", {}, &s.left), right("DICT_4X4_50", {}, &s.right);
  int found = 0;
  for (auto _ : state) {
    const auto l = left.detect(f.frames.left.image), r = right.detect(f.frames.right.image);
    found = 0;
    for (const auto& b : f.bodies) found += vision::estimateBodyPoseStereo(b, l, r, s).ok;
  }
  state.counters["bodies"] = found;
}
BENCHMARK(BM_FullDetectionStereo)->Unit(benchmark::kMillisecond);

void BM_BodyPosesFromMarkers(benchmark::State& state) {
  const auto& f = fixture();
  const auto& cam = test::defaultStereo().left;
  const auto m = vision::MarkerDetector("DICT_4X4_50", {}, &cam).detect(f.frames.left.image);
  for (auto _ : state)
    for (const auto& b : f.bodies) benchmark::DoNotOptimize(vision::estimateBodyPose(b, m, cam));
}
BENCHMARK(BM_BodyPosesFromMarkers)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
