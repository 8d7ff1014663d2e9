// The thread's tension from its geometry (anchor -> entry -> exit -> swage), tightening,
// locking and entanglement, against hand-computed lengths.
#include "sim/thread_model.hpp"

#include <gtest/gtest.h>

#include <random>

namespace stentsew::sim {
namespace {

TEST(ThreadModel, TensionIsElasticStretchPastTheFreeLength) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (int trial = 0; trial < 20; ++trial) {
    ThreadOptions o;
    o.free_length = 0.05 + 0.01 * (trial % 5);
    o.stiffness = 100 + 20 * trial;
    ThreadModel t(o);
    const Eigen::Vector3d entry(u(rng), u(rng), 0), exit = entry + Eigen::Vector3d(0.004, 0, 0);
    t.stitchThrough(entry, exit, exit + Eigen::Vector3d(0, 0, 0.01), false);
    EXPECT_EQ(t.tension(), 0);  // the first stitch's entry is the anchor: path 14 mm
    // Pull the swage straight up from the exit: path = 4 mm + d.
    for (double d : {0.02, 0.04, o.free_length - 0.004 + 0.002, o.free_length + 0.01}) {
      const Eigen::Vector3d swage = exit + Eigen::Vector3d(0, 0, d);
      t.update(swage);
      const double path = 0.004 + d;
      EXPECT_NEAR(t.pathLength(), path, 1e-12);
      const double expected = o.stiffness * std::max(0.0, path - o.free_length) / o.free_length;
      EXPECT_NEAR(t.tension(), expected, 1e-9);
      if (expected > 0) {
        EXPECT_NEAR((t.force_m() - expected * Eigen::Vector3d::UnitZ()).norm(), 0, 1e-9);
        EXPECT_EQ(t.contact_m(), exit);
      }
    }
  }
}

TEST(ThreadModel, StitchTightensThenLocksAndTheAnchorMoves) {
  ThreadOptions o;
  ThreadModel t(o);
  const Eigen::Vector3d e1(0, 0, 0), x1(0.004, 0, 0);
  t.stitchThrough(e1, x1, x1 + Eigen::Vector3d(0, 0, 0.01), false);
  // Pull until tight: tension >= tight_tension at path = L (1 + T / EA).
  const double d_tight = o.free_length * (1 + o.tight_tension / o.stiffness) - 0.004 + 1e-4;
  EXPECT_FALSE(t.update(x1 + Eigen::Vector3d(0, 0, d_tight - 2e-4)));
  EXPECT_TRUE(t.update(x1 + Eigen::Vector3d(0, 0, d_tight)));
  EXPECT_TRUE(t.pending());
  EXPECT_FALSE(t.update(x1 + Eigen::Vector3d(0, 0, d_tight + 0.001)));  // once
  // Release: the stitch locks, its exit is the new anchor, no tension near it.
  t.update(x1 + Eigen::Vector3d(0, 0, 0.02));
  EXPECT_FALSE(t.pending());
  ASSERT_TRUE(t.anchor().has_value());
  EXPECT_EQ(*t.anchor(), x1);
  EXPECT_EQ(t.tension(), 0);
  // Beyond the free length from the new anchor, the locked thread pulls on it.
  t.update(x1 + Eigen::Vector3d(0, 0, o.free_length * 1.01));
  EXPECT_NEAR(t.tension(), o.stiffness * 0.01, 1e-9);
}

TEST(ThreadModel, EntangledThreadStopsShortAndNeverTightens) {
  ThreadOptions o;
  ThreadModel t(o);
  const Eigen::Vector3d e1(0, 0, 0), x1(0.004, 0, 0);
  const Eigen::Vector3d swage0 = x1 + Eigen::Vector3d(0, 0, 0.01);
  t.stitchThrough(e1, x1, swage0, true);
  const double path0 = 0.004 + 0.01;
  const double L = path0 + o.entangled_fraction * (o.free_length - path0);
  bool tight = false;
  for (double d = 0.01; d < 0.2; d += 0.0005) {
    tight = tight || t.update(x1 + Eigen::Vector3d(0, 0, d));
    const double expected = o.stiffness * std::max(0.0, 0.004 + d - L) / L;
    if (t.pending()) {
      EXPECT_NEAR(t.tension(), expected, 1e-9);
    }
  }
  EXPECT_FALSE(tight);
  EXPECT_GT(t.tension(), 10.0);  // the knot holds: the thread pulls hard on the mandrel
}

}  // namespace
}  // namespace stentsew::sim
