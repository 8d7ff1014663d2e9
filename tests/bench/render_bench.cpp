// The renderer on the cell's scene: driver A holding the needle near the sewing pose, the
// mandrel adaptor and mandrel on robot C's flange behind it, one 640 x 480 frame (3x
// supersampling, default noise model), a stereo pair, and a stereo pair as the simulated
// cell's camera renders it (2x supersampling, jittered samples); and the image noise alone,
// one 640 x 480 field of N(0, 1) from the renderer's table stream against cv::RNG's.
// The argument of the frame benchmarks: 0 everything drawn in every frame (no static
// layer), 1 the driver moving 0.1 mm per frame in front of the mandrel at rest (as while
// sewing), 2 the whole scene at rest (everything from the layer).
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

// The scene of frame k: the driver (jaws, needle and adaptor) moved along x_c by +-0.1 mm
// on odd frames when it moves.
sim::Scene frameScene(const sim::Scene& scene, bool driver_moves, std::uint64_t k) {
  if (!driver_moves) return scene;
  sim::Scene s = scene;
  const Eigen::Vector3d d(k % 2 ? 1e-4 : 0.0, 0, 0);
  for (auto& a : s.adaptors)
    if (a.body.name.rfind("driver", 0) == 0) a.T_r_a.translation() += d;
  for (auto& dr : s.drivers) dr.T_r_d.translation() += d;
  return s;
}

template <class R>
void renderFrames(benchmark::State& state, const R& renderer) {
  const sim::Scene scene = cellScene();
  const bool moves = state.range(0) == 1;
  renderer.render(scene, geom::Pose::Identity(), 0);  // builds the cached background
  std::vector<sim::Scene> scenes{frameScene(scene, moves, 0), frameScene(scene, moves, 1)};
  for (int k = 1; k < 4; ++k) renderer.render(scenes[k % 2], geom::Pose::Identity(), k);  // the layer
  std::uint64_t seed = 4;
  for (auto _ : state) {
    ++seed;
    benchmark::DoNotOptimize(renderer.render(scenes[seed % 2], geom::Pose::Identity(), seed));
  }
}

sim::RenderOptions layerOptions(const benchmark::State& state, sim::RenderOptions o = {}) {
  o.static_layer = state.range(0) != 0;
  return o;
}

void BM_RenderFrame(benchmark::State& state) {
  renderFrames(state, sim::Renderer(test::cellStereoCamera().left, layerOptions(state)));
}

void BM_RenderStereoPair(benchmark::State& state) {
  renderFrames(state, sim::StereoRenderer(test::cellStereoCamera(), layerOptions(state)));
}

}  // namespace

// As the simulated cell's camera renders (SimCameraOptions: 2x supersampling, jittered).
void BM_RenderStereoPairSimCamera(benchmark::State& state) {
  sim::RenderOptions options;
  options.supersample = 2;
  options.jitter = true;
  renderFrames(state, sim::StereoRenderer(test::cellStereoCamera(), layerOptions(state, options)));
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

BENCHMARK(BM_RenderFrame)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderStereoPairSimCamera)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderStereoPair)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NoiseNormalStream)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NoiseCvRng)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
