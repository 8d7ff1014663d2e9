// The settle's verdict: converged on the views; carried on with a small miss; passed by
// the kinematics only when E is established and its gate left the last views out; passed by
// the views fused with the run's rigid fit (the estimate the arm is commanded with) when E
// is established and that fusion is within tolerance; not converged otherwise (a servo that
// cannot reach, views that E accepts and that disagree with the fusion as well).
#include "exec/settle_verdict.hpp"

#include <gtest/gtest.h>

namespace stentsew::exec {
namespace {

constexpr double kDeg = M_PI / 180;

SettleTolerance tolerance() { return {0.0002, 0.5 * kDeg, 5.0, 10, 5}; }

// A settle whose time is up.
SettleState timedOut(geom::PoseError seen, geom::PoseError kinematic, geom::PoseError fused, int samples,
                     int rejected_in_a_row) {
  SettleState s;
  s.seen = seen;
  s.kinematic = kinematic;
  s.fused = fused;
  s.correction_samples = samples;
  s.rejected_in_a_row = rejected_in_a_row;
  s.timed_out = true;
  return s;
}

// The views 1.4 mm off (as at a hand-over where the other driver hides part of A's
// adaptor), the arm at its target by its joints, E established, the last eight views
// rejected; no fusion (as for an arm commanded with E alone).
SettleState outlierViews() {
  return timedOut({0.0014, 0.6 * kDeg}, {0.00001, 0.01 * kDeg}, {INFINITY, INFINITY}, 400, 8);
}

TEST(SettleVerdict, ViewsWithinToleranceConvergeAtOnce) {
  SettleState s;
  s.seen = {0.00019, 0.4 * kDeg};
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::Converged);
  s.seen = {0.00021, 0.4 * kDeg};
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::Waiting);
  s.seen = {0.0001, 0.6 * kDeg};
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::Waiting);
}

TEST(SettleVerdict, ASmallMissIsCarriedOnWithOnlyWhenAllowed) {
  SettleState s;
  s.seen = {0.0009, 2.0 * kDeg};
  s.timed_out = true;
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::CarriedOn);
  SettleTolerance strict = tolerance();
  strict.soft_factor = 0;
  EXPECT_EQ(settleVerdict(s, strict), SettleVerdict::NotConverged);
  s.seen = {0.0011, 2.0 * kDeg};  // beyond 5 x 0.2 mm
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::NotConverged);
}

TEST(SettleVerdict, ViewsThatTheCorrectionRejectsDeferToTheKinematics) {
  EXPECT_EQ(settleVerdict(outlierViews(), tolerance()), SettleVerdict::ByKinematics);
  // Not before the time is up.
  SettleState s = outlierViews();
  s.timed_out = false;
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::Waiting);
}

TEST(SettleVerdict, EveryConditionOfTheKinematicPassIsNeeded) {
  SettleState s = outlierViews();
  s.rejected_in_a_row = 4;  // the views of the last frames were not all left out
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::NotConverged);
  s = outlierViews();
  s.correction_samples = 9;  // E not established
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::NotConverged);
  s = outlierViews();
  s.kinematic = {0.0005, 0.01 * kDeg};  // the servo cannot reach (joints short of the target)
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::NotConverged);
  s = outlierViews();
  s.kinematic = {0.00001, 0.8 * kDeg};
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::NotConverged);
}

// D, seed 107, slot 9 at P1's end: A seen 1.07 mm and 0.55 deg off (views biased in that
// pose, E accepting them), where its joints and the command's blend put it on target.
SettleState biasedViewsAccepted() {
  return timedOut({0.00107, 0.55 * kDeg}, {0.0, 0.0}, {0.00025, 0.2 * kDeg}, 3000, 0);
}

TEST(SettleVerdict, ViewsFusedWithTheRigidFitPassWhenEIsEstablished) {
  EXPECT_EQ(settleVerdict(biasedViewsAccepted(), tolerance()), SettleVerdict::ByFusion);
  SettleState s = biasedViewsAccepted();
  s.fused = {INFINITY, INFINITY};  // an arm without the rigid fit (C)
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::NotConverged);
  s = biasedViewsAccepted();
  s.timed_out = false;
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::Waiting);
  s = biasedViewsAccepted();
  s.correction_samples = 9;
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::NotConverged);
  // Within soft_factor x the tolerance when carrying on is allowed, within it otherwise.
  s = biasedViewsAccepted();
  s.fused = {0.0011, 0.2 * kDeg};
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::NotConverged);
  s.fused = {0.0009, 2.6 * kDeg};
  EXPECT_EQ(settleVerdict(s, tolerance()), SettleVerdict::NotConverged);
  SettleTolerance strict = tolerance();
  strict.soft_factor = 0;
  s = biasedViewsAccepted();
  EXPECT_EQ(settleVerdict(s, strict), SettleVerdict::NotConverged);
  s.fused = {0.00019, 0.4 * kDeg};
  EXPECT_EQ(settleVerdict(s, strict), SettleVerdict::ByFusion);
}

}  // namespace
}  // namespace stentsew::exec
