// The renderer on the cell's scene: driver A holding the needle near the sewing pose, the
// mandrel adaptor and mandrel on robot C's flange behind it, one 640 x 480 frame (3x
// supersampling, default noise model), a stereo pair, and a stereo pair as the simulated
// cell's camera renders it (2x supersampling, jittered samples); and the image noise alone,
// one 640 x 480 field of N(0, 1) from the renderer's table stream against cv::RNG's.
// Run: build/tests/bench/bench_render --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "sim/normal_table.hpp"
#include "support/needle_scenes.hpp"

namespace {

using namespace stentsew;

// One core: OpenCV's own threads off.
const bool kSingleThreaded = (cv::setNumThreads(1), true);

sim::Scene cellScene() {
  std::mt19937 rng(1);
  test::NeedleCase c = test::randomNeedleCase(rng, true);
  // The mandrel on C's flange 0.1 m below the jaws, its axis across the image.
  geom::Pose T_c_ee = geom::Pose::Identity();
  T_c_ee.linear() << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  T_c_ee.translation() = Eigen::Vector3d(-0.12, 0.03, 0.55);
  sim::addMandrelOnFlange(c.scene, test::defaultCell(), T_c_ee);
  return c.scene;
}

void BM_RenderFrame(benchmark::State& state) {
  const sim::Scene scene = cellScene();
  const sim::Renderer renderer(test::cellStereoCamera().left);
  renderer.render(scene, geom::Pose::Identity(), 0);  // builds the cached background
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(scene, geom::Pose::Identity(), ++seed));
}

void BM_RenderStereoPair(benchmark::State& state) {
  const sim::Scene scene = cellScene();
  const sim::StereoRenderer renderer(test::cellStereoCamera());
  renderer.render(scene, geom::Pose::Identity(), 0);
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(scene, geom::Pose::Identity(), ++seed));
}

}  // namespace

// As the simulated cell's camera renders (SimCameraOptions: 2x supersampling, jittered).
void BM_RenderStereoPairSimCamera(benchmark::State& state) {
  const sim::Scene scene = cellScene();
  sim::RenderOptions options;
  options.supersample = 2;
  options.jitter = true;
  const sim::StereoRenderer renderer(test::cellStereoCamera(), options);
  renderer.render(scene, geom::Pose::Identity(), 0);
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(scene, geom::Pose::Identity(), ++seed));
}

void BM_NoiseNormalStream(benchmark::State& state) {
  cv::Mat noise(480, 640, CV_32F);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    sim::NormalStream stream(++seed);
    for (float* p = noise.ptr<float>(), *end = p + noise.total(); p != end; ++p) *p = stream.next();
    benchmark::DoNotOptimize(noise.data);
  }
}

void BM_NoiseCvRng(benchmark::State& state) {
  cv::Mat noise(480, 640, CV_32F);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    cv::RNG rng(++seed);
    rng.fill(noise, cv::RNG::NORMAL, 0, 1);
    benchmark::DoNotOptimize(noise.data);
  }
}

BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderStereoPairSimCamera)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderStereoPair)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NoiseNormalStream)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NoiseCvRng)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
