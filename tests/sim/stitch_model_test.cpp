// The stitch tracker and scoring on analytic stitches: a needle swept along its own circle
// through the fabric at a known slot of an analytic ring (sim_fixtures.hpp). Expected
// entry/exit points and sizes come from the circle-line intersection, not from the code.
#include "sim/stitch_model.hpp"

#include <gtest/gtest.h>

#include <random>

#include "sim/fabric_model.hpp"
#include "sim_fixtures.hpp"

namespace stentsew::sim {
namespace {

struct Sweep {
  StitchRecord record;
  int records = 0;
  bool complete = false;
};

// Sweeps the tip from behind (psi = -pi/2) to 1.6 pi, until the whole needle is out.
Sweep sweep(const FabricModel& fabric, const vision::NeedleModel& needle, int slot, double a0,
            double b, double h) {
  StitchTracker tracker(fabric, needle);
  const geom::Pose& T_m_s = fabric.slots()[fabric.slotIndex(slot)].T_m_s;
  const int n = 4000;
  for (int k = 0; k <= n; ++k) {
    const double psi = -M_PI / 2 + (2.1 * M_PI) * k / n;
    tracker.update(k * 1e-3, T_m_s * test::T_s_n_sweep(a0, b, h, psi, needle.arc));
  }
  Sweep s;
  s.records = static_cast<int>(tracker.records().size());
  if (s.records) s.record = tracker.records().back();
  s.complete = s.records > 0 && s.record.through;
  return s;
}

class StitchModelTest : public ::testing::Test {
 protected:
  test::RingGeometry ring;
  design::DesignTruth truth = test::analyticTruth(ring);
  FabricModel fabric{truth};
  vision::NeedleModel needle;
};

TEST_F(StitchModelTest, CentredStitchesHaveTheCircleGeometry) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> size(0.003, 0.006), b(-0.0008, 0.0008);
  for (int trial = 0; trial < 20; ++trial) {
    const int slot = trial % 10;
    const double s = size(rng), bb = b(rng);
    const double h = std::sqrt(needle.radius * needle.radius - s * s / 4);
    const Sweep sw = sweep(fabric, needle, slot, 0.0, bb, h);
    ASSERT_EQ(sw.records, 1);
    ASSERT_TRUE(sw.complete);
    const StitchRecord& r = sw.record;
    const geom::Pose& T = fabric.slots()[fabric.slotIndex(slot)].T_m_s;
    // Expected crossing points of the circle with the cylinder r = R in the shifted plane.
    const double drop = ring.R - std::sqrt(ring.R * ring.R - bb * bb);  // surface below z_s = 0
    const double half = std::sqrt(needle.radius * needle.radius - (h + drop) * (h + drop));
    const Eigen::Vector3d entry = T * Eigen::Vector3d(-half, bb, -drop);
    const Eigen::Vector3d exit = T * Eigen::Vector3d(half, bb, -drop);
    EXPECT_EQ(r.slot, slot);
    EXPECT_LT((r.entry_m - entry).norm(), 2e-6) << trial;
    EXPECT_LT((r.exit_m - exit).norm(), 2e-6) << trial;
    EXPECT_NEAR(r.geometric_size, 2 * half, 2e-6);
    EXPECT_TRUE(r.entry_in_slot);
    EXPECT_TRUE(r.straddles);
    EXPECT_FALSE(r.misses_slot);
    EXPECT_FALSE(r.touches) << "clearance " << r.wire_clearance;
    // The wire's centreline is at height wire_radius above the fabric at a = 0; the needle's
    // lowest point is h - radius below the centre: clearance from the circle to the wire.
    const double wire_r = ring.wire_diameter / 2;
    const double centre_to_wire = std::hypot(h - wire_r, 0.0);
    const double expected = std::abs(needle.radius - centre_to_wire) - wire_r - needle.wire_diameter / 2;
    EXPECT_NEAR(r.wire_clearance, expected, 3e-5);
    const StitchScore score = scoreStitch(&r, 1, false);
    EXPECT_TRUE(score.success) << score.detail;
    EXPECT_EQ(score.cause, FailureCause::None);
  }
}

TEST_F(StitchModelTest, StitchShiftedAcrossTheWireMissesTheStent) {
  // A 3 mm stitch shifted by a0 along x: entry at a0 - 1.5 mm, exit at a0 + 1.5 mm, both on
  // one side of the wire (a = 0) and inside the slot (|a| <= 5 mm); the circle keeps more
  // than 0.45 mm from the wire (|c - w| = hypot(a0, h - wire_r) > r + 0.45 mm).
  const double s = 0.003;
  const double h = std::sqrt(needle.radius * needle.radius - s * s / 4);
  for (double shift : {0.0031, 0.0033, -0.0032}) {
    const Sweep sw = sweep(fabric, needle, 3, shift, 0.0, h);
    ASSERT_TRUE(sw.complete);
    EXPECT_FALSE(sw.record.straddles) << shift;
    EXPECT_FALSE(sw.record.misses_slot) << shift;
    EXPECT_FALSE(sw.record.touches) << shift;
    EXPECT_NEAR(sw.record.geometric_size, s, 1e-5);
    const StitchScore score = scoreStitch(&sw.record, 1, false);
    EXPECT_FALSE(score.success);
    EXPECT_EQ(score.cause, FailureCause::StitchStentMissing) << score.detail;
  }
}

TEST_F(StitchModelTest, NeedlePiercingAtTheWireTouchesIt) {
  const double s = 0.004;
  const double h = std::sqrt(needle.radius * needle.radius - s * s / 4);
  // Entry (a0 - 2 mm) or exit (a0 + 2 mm) within 0.2 mm of the wire at a = 0: the needle's
  // axis passes within wire radius + needle radius (0.45 mm) of the wire's axis.
  for (double shift : {0.0018, -0.0019, 0.0021, -0.00205}) {
    const Sweep sw = sweep(fabric, needle, 5, shift, 0.0, h);
    ASSERT_TRUE(sw.complete);
    EXPECT_TRUE(sw.record.touches) << shift;
    EXPECT_LT(sw.record.wire_clearance, 0);
    const StitchScore score = scoreStitch(&sw.record, 1, false);
    EXPECT_FALSE(score.success);
    const FailureCause expected =
        sw.record.straddles ? FailureCause::NeedleStentTouching : FailureCause::StitchStentMissing;
    EXPECT_EQ(score.cause, expected) << score.detail;
  }
  // Straddling with the entry 0.2 mm from the wire: the touching cause.
  const Sweep sw = sweep(fabric, needle, 5, 0.0018, 0.0, h);
  EXPECT_TRUE(sw.record.straddles);
  EXPECT_EQ(scoreStitch(&sw.record, 1, false).cause, FailureCause::NeedleStentTouching);
}

TEST_F(StitchModelTest, NeedleOutsideTheSlotMissesIt) {
  const double s = 0.004;
  const double h = std::sqrt(needle.radius * needle.radius - s * s / 4);
  // Beyond the slot's end along x (exit at a = 6 mm > 5 mm), beside it along y (|b| > 1 mm),
  // and entirely outside it.
  struct Case {
    double a0, b;
    bool entry_in_slot;
  };
  for (const Case c : {Case{0.004, 0.0, true}, Case{0.0, 0.0013, false}, Case{0.0, -0.0015, false},
                       Case{-0.009, 0.0, false}}) {
    const Sweep sw = sweep(fabric, needle, 7, c.a0, c.b, h);
    ASSERT_TRUE(sw.complete);
    EXPECT_TRUE(sw.record.misses_slot) << c.a0 << " " << c.b;
    EXPECT_EQ(sw.record.entry_in_slot, c.entry_in_slot);
    const StitchScore score = scoreStitch(&sw.record, 1, false);
    EXPECT_EQ(score.cause, FailureCause::NeedleHandling) << score.detail;
  }
  // Just inside the slot's width: no miss.
  const Sweep sw = sweep(fabric, needle, 7, 0.0, 0.0009, h);
  EXPECT_FALSE(sw.record.misses_slot);
}

TEST_F(StitchModelTest, ScoringOrderFollowsThePaper) {
  StitchRecord r;
  r.exited = r.through = r.straddles = true;
  r.entry_in_slot = true;
  r.size = 0.004;
  EXPECT_TRUE(scoreStitch(&r, 1, false).success);
  EXPECT_EQ(scoreStitch(&r, 1, true).cause, FailureCause::NeedleHandling);
  EXPECT_EQ(scoreStitch(nullptr, 0, false).cause, FailureCause::StitchStentMissing);
  r.entangled = true;
  EXPECT_EQ(scoreStitch(&r, 1, false).cause, FailureCause::NeedleThreadEntangling);
  r.touches = true;
  EXPECT_EQ(scoreStitch(&r, 1, false).cause, FailureCause::NeedleStentTouching);
  r.straddles = false;
  EXPECT_EQ(scoreStitch(&r, 1, false).cause, FailureCause::StitchStentMissing);
  r.through = false;
  EXPECT_EQ(scoreStitch(&r, 1, false).cause, FailureCause::NeedleHandling);
  EXPECT_STREQ(toString(FailureCause::NeedleStentTouching), "needle-stent touching");
}

TEST_F(StitchModelTest, NeedleRetractedThroughItsEntryIsNoStitch) {
  StitchTracker tracker(fabric, needle);
  const geom::Pose& T_m_s = fabric.slots()[0].T_m_s;
  const double h = std::sqrt(needle.radius * needle.radius - 4e-6);
  int k = 0;
  for (double psi = -M_PI / 2; psi < 0.2; psi += 0.001) tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(0, 0, h, psi, needle.arc));
  EXPECT_TRUE(tracker.inFabric());
  for (double psi = 0.2; psi > -M_PI / 2; psi -= 0.001) tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(0, 0, h, psi, needle.arc));
  ASSERT_EQ(tracker.records().size(), 1u);
  const StitchRecord& r = tracker.records()[0];
  EXPECT_TRUE(r.withdrawn);
  EXPECT_FALSE(r.through);
  EXPECT_LT((r.entry_m - r.exit_m).norm(), 1e-5);
  EXPECT_FALSE(r.straddles);
  EXPECT_EQ(scoreStitch(&r, 1, false).cause, FailureCause::StitchStentMissing);
}

// The puncture task's withdrawal: a complete stitch, then the tip poked in near its entry
// and drawn back out through that hole. The poke is a record of its own, withdrawn; the
// attempt is scored by the stitch.
TEST_F(StitchModelTest, PokeWithdrawnAfterAStitchLeavesTheStitchScored) {
  StitchTracker tracker(fabric, needle);
  const geom::Pose& T_m_s = fabric.slots()[0].T_m_s;
  const double h = std::sqrt(needle.radius * needle.radius - 4e-6);
  int k = 0;
  for (double psi = -M_PI / 2; psi < 1.6 * M_PI; psi += 0.001)
    tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(0, 0, h, psi, needle.arc));
  ASSERT_EQ(tracker.records().size(), 1u);
  ASSERT_TRUE(tracker.records()[0].through);
  for (double psi = -M_PI / 2; psi < 0.1; psi += 0.001)
    tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(0, 0, h, psi, needle.arc));
  for (double psi = 0.1; psi > -M_PI / 2; psi -= 0.001)
    tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(0, 0, h, psi, needle.arc));
  ASSERT_EQ(tracker.records().size(), 2u);
  const StitchRecord& stitch = tracker.records()[0];
  const StitchRecord& poke = tracker.records()[1];
  EXPECT_TRUE(poke.withdrawn);
  EXPECT_EQ(scoredRecord({&stitch, &poke}), &stitch);
  EXPECT_TRUE(scoreStitch(scoredRecord({&stitch, &poke}), 2, false).success);
  // Withdrawn records only: the last one (no stitch); none: nothing.
  EXPECT_EQ(scoredRecord({&poke}), &poke);
  EXPECT_EQ(scoredRecord({&poke, &poke}), &poke);
  EXPECT_EQ(scoredRecord({}), nullptr);
  // A withdrawn touch before the stitch: the stitch.
  EXPECT_EQ(scoredRecord({&poke, &stitch}), &stitch);
}

// A tip that touches the fabric, comes back up through the same hole and then pierces
// there for real (a demonstration's P1 rests the tip on the fabric): one stitch, scored as
// the sweep without the touch.
TEST_F(StitchModelTest, TipTouchingThenPiercingTheSameHoleIsOneStitch) {
  const int slot = 3;
  const geom::Pose& T_m_s = fabric.slots()[fabric.slotIndex(slot)].T_m_s;
  const double h = std::sqrt(needle.radius * needle.radius - 4e-6);
  const Sweep plain = sweep(fabric, needle, slot, 0.0, 0.0, h);
  ASSERT_TRUE(plain.complete);
  for (const double depth : {1e-6, 2e-5, 1e-4}) {  // m: how far the touch dents below the surface
    StitchTracker tracker(fabric, needle);
    int k = 0;
    const auto at = [&](double psi, double dz) {
      tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(0, 0, h + dz, psi, needle.arc));
    };
    // The tip's entry angle: where the circle meets z = 0 (psi measured as in T_s_n_sweep).
    double psi = -M_PI / 2;
    for (; psi < 0.2; psi += 0.0005) {
      at(psi, 0);
      if (tracker.active()) break;
    }
    ASSERT_TRUE(tracker.active());
    // Pressed down a little, lifted clear, then the sweep goes on through the fabric.
    for (double dz = 0; dz > -depth; dz -= depth / 20) at(psi, dz);
    for (double dz = -depth; dz < 2e-4; dz += depth / 20 + 1e-6) at(psi, dz);
    EXPECT_FALSE(tracker.active()) << depth;
    for (; psi < -M_PI / 2 + 2.1 * M_PI; psi += 2.1 * M_PI / 4000) at(psi, 0);
    ASSERT_EQ(tracker.records().size(), 1u) << depth;
    const StitchRecord& r = tracker.records().back();
    EXPECT_TRUE(r.through) << depth;
    EXPECT_FALSE(r.withdrawn) << depth;
    EXPECT_LT((r.entry_m - plain.record.entry_m).norm(), 2e-5) << depth;
    EXPECT_LT((r.exit_m - plain.record.exit_m).norm(), 2e-6) << depth;
    EXPECT_TRUE(r.straddles) << depth;
    EXPECT_TRUE(scoreStitch(&r, 1, false).success) << depth;
  }
  // Withdrawn and pierced elsewhere (2 mm along the slot): two punctures, the second scored.
  StitchTracker tracker(fabric, needle);
  int k = 0;
  for (double psi = -M_PI / 2; psi < 0.2; psi += 0.001) tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(0, 0, h, psi, needle.arc));
  for (double psi = 0.2; psi > -M_PI / 2; psi -= 0.001) tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(0, 0, h, psi, needle.arc));
  for (double psi = -M_PI / 2; psi < -M_PI / 2 + 2.1 * M_PI; psi += 0.001)
    tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(0.002, 0, h, psi, needle.arc));
  ASSERT_EQ(tracker.records().size(), 2u);
  EXPECT_TRUE(tracker.records()[0].withdrawn);
  EXPECT_TRUE(tracker.records()[1].through);
}

// A tip that comes out early, 0.7 mm after its entry on the wire's near side, and goes back
// under the fabric while the needle is still through it (the needle lowered by 0.9 mm), then
// out beyond the wire (B, seed 7, slot 23: P1's shallow start): one stitch from the first
// entry to the last exit, across the wire.
TEST_F(StitchModelTest, TipGoingBackInBeforeTheNeedleIsThroughContinuesTheStitch) {
  const int slot = 3;
  const geom::Pose& T_m_s = fabric.slots()[fabric.slotIndex(slot)].T_m_s;
  const double a0 = -0.0016, h1 = std::sqrt(needle.radius * needle.radius - 0.00035 * 0.00035), drop = 0.0009;
  StitchTracker tracker(fabric, needle);
  int k = 0;
  const auto at = [&](double psi, double h) {
    tracker.update(++k * 1e-3, T_m_s * test::T_s_n_sweep(a0, 0, h, psi, needle.arc));
  };
  double psi = -M_PI / 2;
  for (; psi < 0.5 && !(tracker.active() && tracker.records().back().exited); psi += 0.0005) at(psi, h1);
  ASSERT_EQ(tracker.records().size(), 1u);
  const StitchRecord& r = tracker.records().back();
  ASSERT_TRUE(r.exited);
  ASSERT_FALSE(r.withdrawn);
  EXPECT_NEAR((T_m_s.inverse() * r.exit_m).x() - (T_m_s.inverse() * r.entry_m).x(), 0.0007, 2e-6);
  EXPECT_FALSE(r.straddles);
  for (double d = 0; d <= drop; d += drop / 100) at(psi, h1 - d);
  EXPECT_EQ(r.rebites, 1);
  for (; psi < -M_PI / 2 + 2.1 * M_PI && !r.through; psi += 0.0005) at(psi, h1 - drop);
  ASSERT_EQ(tracker.records().size(), 1u);
  EXPECT_TRUE(r.through);
  const double half = std::sqrt(needle.radius * needle.radius - (h1 - drop) * (h1 - drop));
  EXPECT_LT((r.entry_m - T_m_s * Eigen::Vector3d(a0 - 0.00035, 0, 0)).norm(), 2e-6);
  EXPECT_LT((r.exit_m - T_m_s * Eigen::Vector3d(a0 + half, 0, 0)).norm(), 2e-6);
  EXPECT_TRUE(r.straddles);
  EXPECT_FALSE(r.misses_slot);
  EXPECT_NEAR(r.geometric_size, half + 0.00035, 2e-6);
  const StitchScore score = scoreStitch(&r, 1, false);
  EXPECT_TRUE(score.success) << score.detail;
}

// A straight tip path descending obliquely at a slot, off its centre line by b: it enters
// where it meets the cylinder, ring.R - sqrt(R^2 - b^2) below the slot frame's x-y plane
// (the frame's y runs round the axis here), not where it crosses z_s = 0.
TEST_F(StitchModelTest, PathEntryIsOnTheCurvedSurface) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> a(-0.003, 0.003), b(-0.0009, 0.0009), slope(0.3, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int slot = trial % 10;
    const geom::Pose& T_m_s = fabric.slots()[fabric.slotIndex(slot)].T_m_s;
    const double a0 = a(rng), bb = b(rng), k = slope(rng), h0 = 0.002;
    std::vector<Eigen::Vector3d> path_s;
    for (int i = 0; i <= 400; ++i) {
      const double t = 0.004 * i / 400;  // m of descent
      path_s.emplace_back(a0 + t / k, bb, h0 - t);
    }
    const double drop = ring.R - std::sqrt(ring.R * ring.R - bb * bb);
    const Eigen::Vector3d expected(a0 + (h0 + drop) / k, bb, -drop);
    const std::optional<Eigen::Vector3d> entry = pathEntry(fabric, T_m_s, path_s);
    ASSERT_TRUE(entry) << trial;
    EXPECT_LT((*entry - expected).norm(), 1e-7) << trial;
    EXPECT_NEAR(fabric.height(T_m_s * *entry), 0.0, 1e-7);
  }
  // A path that stays above the fabric, and one that starts below it, never enter.
  const geom::Pose& T_m_s = fabric.slots()[0].T_m_s;
  EXPECT_FALSE(pathEntry(fabric, T_m_s, {{0, 0, 0.003}, {0.002, 0, 0.001}}));
  EXPECT_FALSE(pathEntry(fabric, T_m_s, {{0, 0, -0.001}, {0.002, 0, -0.002}}));
  EXPECT_FALSE(pathEntry(fabric, T_m_s, {}));
}

}  // namespace
}  // namespace stentsew::sim
