// Cost of the simulated cell per control tick (10 ms = 10 world steps of 1 ms) on design
// A: arms tracking streamed joint set-points; the same with the needle passing through the
// fabric (stitch tracking, wire-distance checks every step); a Cartesian set-point per tick
// (the controller's IK); one rendered stereo frame (640 x 480, supersample 2).
// items_per_second = ticks (or frames) per second of wall time.
#include <benchmark/benchmark.h>

#include <cmath>

#include "cell/io.hpp"
#include "design/io.hpp"
#include "design/mandrel.hpp"
#include "sim/sim_cell.hpp"
#include "sim/sim_fixtures.hpp"  // T_s_n_sweep
#include "vision/io.hpp"

namespace {

using namespace stentsew;
using namespace stentsew::sim;

const cell::CellConfig& cellConfig() {
  static const cell::CellConfig c = cell::readCellConfig(std::string(STENTSEW_SOURCE_DIR) + "/share/cell/default.yaml");
  return c;
}
const design::DesignTruth& truthA() {
  static const design::DesignTruth t =
      design::designTruth(design::readDesignSpec(std::string(STENTSEW_SOURCE_DIR) + "/designs/A.yaml"));
  return t;
}

void BM_SimTickStreamingJoints(benchmark::State& state) {
  SimCell sim = makeSimCell(cellConfig(), SimNoise(), truthA(), 1);
  double phase = 0;
  for (auto _ : state) {
    for (int i = 0; i < 3; ++i) {
      Eigen::VectorXd q = cellConfig().arms[i].q_home;
      q[0] += 0.1 * std::sin(phase);
      sim.drivers.arms[i]->commandJoints(q, 0.01);
    }
    phase += 0.01;
    sim.drivers.clock->sleepUntil(sim.drivers.clock->now() + 0.01);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimTickStreamingJoints)->Unit(benchmark::kMicrosecond);

void BM_SimTickNeedleInFabric(benchmark::State& state) {
  SimCell sim = makeSimCell(cellConfig(), SimNoise(), truthA(), 2);
  SimWorld& w = *sim.world;
  const geom::Pose T_m_s = w.fabric().slots()[0].T_m_s;
  const double r = w.options().needle.radius, h = std::sqrt(r * r - 4e-6);
  // Sweep the needle along its circle, keeping it below the fabric (tip from entry to exit).
  double psi = -0.5;
  for (auto _ : state) {
    for (int k = 0; k < 10; ++k) {
      w.placeNeedleOnMandrel(T_m_s * test::T_s_n_sweep(0, 0, h, psi, w.options().needle.arc));
      w.step();
      psi += 0.0005;
      if (psi > 2.5) psi = 0.6;  // stays in the fabric (swage still below)
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimTickNeedleInFabric)->Unit(benchmark::kMicrosecond);

void BM_SimTickCartesianSetPoint(benchmark::State& state) {
  SimCell sim = makeSimCell(cellConfig(), SimNoise(), truthA(), 3);
  cell::ArmDriver& a = sim.drivers.arm('A');
  cell::ArmState st;
  a.state(st);
  const geom::Pose start = st.T_r_ee;
  double phase = 0;
  for (auto _ : state) {
    geom::Pose goal = start;
    goal.translation().x() += 0.01 * std::sin(phase);
    phase += 0.05;
    a.commandPose(goal, 0.01);
    sim.drivers.clock->sleepUntil(sim.drivers.clock->now() + 0.01);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimTickCartesianSetPoint)->Unit(benchmark::kMicrosecond);

void BM_SimCameraFrame(benchmark::State& state) {
  const vision::StereoCamera stereo = vision::readStereoCalibration(cellConfig().camera.calibration);
  SimCell sim = makeSimCell(cellConfig(), SimNoise(), truthA(), 4, {}, stereo);
  cell::StereoFrame f;
  long seq = -1;
  for (auto _ : state) {
    sim.drivers.camera->nextFrame(seq, 1.0, f);
    seq = f.sequence;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimCameraFrame)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
