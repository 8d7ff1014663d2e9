#include "exec/arm_history.hpp"

#include <gtest/gtest.h>

namespace stentsew::exec {
namespace {

TEST(ArmHistory, InterpolatesLinearlyAndClampsOutside) {
  ArmHistory h(1.0);
  EXPECT_FALSE(h.at(0.0).has_value());
  // q(t) = (t, 2t): linear, so interpolation is exact.
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k;
    h.add(t, Eigen::Vector2d(t, 2 * t));
  }
  for (double t : {0.005, 0.333, 0.9999}) {
    const Eigen::VectorXd q = *h.at(t);
    EXPECT_NEAR(q[0], t, 1e-12);
    EXPECT_NEAR(q[1], 2 * t, 1e-12);
  }
  EXPECT_NEAR((*h.at(-5.0))[0], 0.0, 1e-12);
  EXPECT_NEAR((*h.at(7.0))[0], 1.0, 1e-12);
  // Older samples than `keep` are dropped; out-of-order ones ignored.
  h.add(3.0, Eigen::Vector2d(3, 6));
  h.add(2.5, Eigen::Vector2d(-1, -1));
  EXPECT_NEAR((*h.at(0.5))[0], 1.0, 1e-12);  // clamped to the oldest kept sample (t = 1)
  EXPECT_NEAR((*h.at(2.0))[0], 2.0, 1e-12);  // between t = 1 and t = 3
}

}  // namespace
}  // namespace stentsew::exec
