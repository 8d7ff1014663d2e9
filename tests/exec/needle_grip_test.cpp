// Searching around a non-nominal grip: the decomposition into a model with another grip
// angle (and possibly the arc flipped) reproduces the needle's point set and pose.
#include "exec/needle_grip.hpp"

#include <gtest/gtest.h>

#include <random>

namespace stentsew::exec {
namespace {

TEST(NeedleGrip, FlipMapsTheArcOntoItselfReversed) {
  const vision::NeedleModel needle;
  const geom::Pose F = arcFlip(needle);
  EXPECT_TRUE((F * F).isApprox(geom::Pose::Identity(), 1e-12));
  for (double phi = 0; phi <= needle.arc; phi += 0.1)
    EXPECT_LT((F * needle.point(phi) - needle.point(needle.arc - phi)).norm(), 1e-12);
}

TEST(NeedleGrip, AnyGripAlongTheArcOrFlippedIsRecovered) {
  const vision::NeedleModel needle;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1), g(0.2, needle.arc - 0.2);
  for (int k = 0; k < 200; ++k) {
    vision::NeedleModel m = needle;
    m.grip_angle = g(rng);
    const vision::NeedleOffset o{0.002 * u(rng), 0.1 * u(rng), 0.5 * u(rng), 0.3 * u(rng)};
    geom::Pose T = vision::T_d_n(m, o);
    const bool flip = k % 2 == 1;
    if (flip) T = T * arcFlip(needle);
    const GripSearch s = gripSearch(needle, T);
    EXPECT_EQ(s.flipped, flip);
    // The search model at its expected offset is the same needle (same pose after unflipping).
    const geom::Pose back = gripFromDetection(s, vision::T_d_n(s.model, s.expected));
    EXPECT_TRUE(back.isApprox(T, 1e-9)) << k;
    EXPECT_TRUE(vision::NeedleSearchRange{}.contains(s.expected)) << k;
  }
}

// A given grip angle (detectGrip's candidates along the arc): the fitted search is the
// special case at the fitted angle; at another angle the flip is the same, the angle is
// clamped to the arc, and the expected offset is the model's description of the same pose.
TEST(NeedleGrip, AGivenGripAngleDescribesTheSamePose) {
  const vision::NeedleModel needle;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1), g(0.3, needle.arc - 0.3);
  for (int k = 0; k < 50; ++k) {
    vision::NeedleModel m = needle;
    m.grip_angle = g(rng);
    geom::Pose T = vision::T_d_n(m, {0.001 * u(rng), 0.05 * u(rng), 0.3 * u(rng), 0.2 * u(rng)});
    if (k % 2) T = T * arcFlip(needle);
    const GripSearch fitted = gripSearch(needle, T);
    const GripSearch same = gripSearchAt(needle, T, fitted.model.grip_angle);
    EXPECT_EQ(same.flipped, fitted.flipped) << k;
    EXPECT_DOUBLE_EQ(same.expected.tx, fitted.expected.tx) << k;
    EXPECT_DOUBLE_EQ(same.expected.rz, fitted.expected.rz) << k;
    const GripSearch other = gripSearchAt(needle, T, fitted.model.grip_angle + 0.14);
    EXPECT_EQ(other.flipped, fitted.flipped) << k;
    const geom::Pose T_unflipped = other.flipped ? geom::Pose(T * arcFlip(needle)) : T;
    EXPECT_EQ(vision::needleOffset(other.model, T_unflipped).rx, other.expected.rx) << k;
    EXPECT_LE(gripSearchAt(needle, T, needle.arc + 1).model.grip_angle, needle.arc);
    EXPECT_GE(gripSearchAt(needle, T, -1).model.grip_angle, 0.0);
  }
}

}  // namespace
}  // namespace stentsew::exec
