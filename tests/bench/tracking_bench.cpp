// Per-frame cost of the marker tracking path on 640 x 480 rendered frames of the cell's three
// adaptors (mandrel adaptor, driver A and driver B, all in view, moving at 20 mm/s and
// 20 deg/s), on one core (OpenCV's threads off), against full detection on the same frames,
// and the double-rate filter's update and prediction.
// Run: build/tests/bench/bench_tracking --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

#include "vision/marker_tracker.hpp"
#include "vision/pose_filter.hpp"
#include "vision/tracking_scenes.hpp"

namespace {

using namespace stentsew;
using namespace stentsew::vision;

constexpr int kFrames = 40;

// Frames 0..kFrames-1 then back (a smooth ping-pong sequence, no jump at the wrap).
const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> f = [] {
    const sim::Renderer renderer(test::cellCamera());
    const auto motions = test::cellMotions();
    std::vector<cv::Mat> out;
    for (int k = 0; k < kFrames; ++k)
      out.push_back(renderer.render(test::sceneAt(motions, k / 20.0), geom::Pose::Identity(), 500 + k).image);
    for (int k = kFrames - 2; k > 0; --k) out.push_back(out[k]);
    return out;
  }();
  return f;
}

void runTracker(benchmark::State& state, MarkerTrackerOptions options) {
  const auto& f = frames();
  MarkerTracker tracker(test::cellBodies(), test::cellCamera(), options);
  tracker.update(f[0], 0);
  std::size_t k = 1;
  int bodies_ok = 0, updates = 0;
  for (auto _ : state) {
    const TrackerOutput out = tracker.update(f[k], k / 20.0);
    for (const auto& b : out.bodies) bodies_ok += b.pose.ok;
    ++updates;
    benchmark::DoNotOptimize(out.bodies.data());
    k = (k + 1) % f.size();
  }
  state.counters["bodies_ok_per_frame"] = static_cast<double>(bodies_ok) / updates;
}

// KLT + FB check + corner refinement + id check + body poses; no scheduled re-detection.
void BM_TrackingPath(benchmark::State& state) {
  MarkerTrackerOptions o;
  o.redetect_every = 0;
  runTracker(state, o);
}
BENCHMARK(BM_TrackingPath)->Unit(benchmark::kMillisecond);

// The same with the default schedule (a full detection every 10th frame), amortised.
void BM_TrackingDefaultSchedule(benchmark::State& state) { runTracker(state, {}); }
BENCHMARK(BM_TrackingDefaultSchedule)->Unit(benchmark::kMillisecond);

// The tracking path without the extras beyond the paper (no refinement, no id check).
void BM_TrackingPathKltOnly(benchmark::State& state) {
  MarkerTrackerOptions o;
  o.redetect_every = 0;
  o.refine_corners = false;
  o.verify_id = false;
  runTracker(state, o);
}
BENCHMARK(BM_TrackingPathKltOnly)->Unit(benchmark::kMillisecond);

// The tracking path up to the observations (no body poses), for the breakdown.
void BM_TrackingPathNoPose(benchmark::State& state) {
  MarkerTrackerOptions o;
  o.redetect_every = 0;
  o.estimate_body_poses = false;
  runTracker(state, o);
}
BENCHMARK(BM_TrackingPathNoPose)->Unit(benchmark::kMillisecond);

// Full detection (ArUco + edge-line refinement) and the three body poses, every frame.
void BM_FullDetection(benchmark::State& state) {
  const auto& f = frames();
  const std::vector<MarkerBody> bodies = test::cellBodies();
  const CameraModel cam = test::cellCamera();
  const MarkerDetector detector(bodies.front().dictionary, {}, &cam);
  std::size_t k = 0;
  for (auto _ : state) {
    const std::vector<MarkerObservation> obs = detector.detect(f[k]);
    for (const MarkerBody& b : bodies) benchmark::DoNotOptimize(estimateBodyPose(b, obs, cam).ok);
    k = (k + 1) % f.size();
  }
}
BENCHMARK(BM_FullDetection)->Unit(benchmark::kMillisecond);

void BM_Pyramid(benchmark::State& state) {
  const auto& f = frames();
  std::vector<cv::Mat> pyr;
  std::size_t k = 0;
  for (auto _ : state) {
    cv::buildOpticalFlowPyramid(f[k], pyr, cv::Size(15, 15), 2, true);
    benchmark::DoNotOptimize(pyr.data());
    k = (k + 1) % f.size();
  }
}
BENCHMARK(BM_Pyramid)->Unit(benchmark::kMicrosecond);

void BM_FilterUpdateAtCameraRate(benchmark::State& state) {
  PoseKalmanFilter filter;
  const test::AdaptorMotion m = test::cellMotions().front();
  double t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter.updateCaptured(m.at(t), t).mahalanobis2);
    t += 0.05;
  }
}
BENCHMARK(BM_FilterUpdateAtCameraRate)->Unit(benchmark::kMicrosecond);

void BM_FilterPredictAtControlRate(benchmark::State& state) {
  PoseKalmanFilter filter;
  const test::AdaptorMotion m = test::cellMotions().front();
  for (int k = 0; k < 20; ++k) filter.updateCaptured(m.at(k * 0.05), k * 0.05);
  double t = 0.95;
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter.predict(t).T_c_b.data());
    t += 0.002;
    if (t > 1.0) t = 0.95;
  }
}
BENCHMARK(BM_FilterPredictAtControlRate)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
