#include "program/timing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace stentsew::program {
namespace {

TEST(ScaledTimes, ConstantRatioScalesTime) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> dt(0.01, 0.2), ratio(0.3, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double R = ratio(rng);
    std::vector<double> t{1.5};  // need not start at 0: durations are scaled
    for (int k = 1; k < 40; ++k) t.push_back(t.back() + dt(rng));
    const std::vector<double> s = scaledTimes(t, std::vector<double>(t.size(), R));
    for (std::size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(s[k], R * (t[k] - t[0]), 1e-12);
  }
}

// R piecewise constant over [t_k, t_k+1): t'(T) = sum of R over the intervals, i.e. the
// integral of a step function; for R(t) = 2 on [0, 1), 0.5 on [1, 3): t'(3) = 2 + 1 = 3.
TEST(ScaledTimes, IntegratesAStepFunction) {
  std::vector<double> t, R;
  const int n = 300;
  for (int k = 0; k <= n; ++k) {
    t.push_back(3.0 * k / n);
    R.push_back(t.back() < 1.0 - 1e-12 ? 2.0 : 0.5);
  }
  const std::vector<double> s = scaledTimes(t, R);
  EXPECT_NEAR(s[n / 3], 2.0, 1e-12);
  EXPECT_NEAR(s.back(), 3.0, 1e-12);
  for (int k = 0; k <= n; ++k) {
    const double expected = t[k] < 1.0 ? 2.0 * t[k] : 2.0 + 0.5 * (t[k] - 1.0);
    EXPECT_NEAR(s[k], expected, 1e-12) << k;
  }
}

// A smooth R(t) sampled finely converges to the integral: R = 1 + sin(t) on [0, pi]:
// t'(pi) = pi + 2.
TEST(ScaledTimes, ConvergesToTheIntegralOfASmoothRatio) {
  for (int n : {100, 1000, 10000}) {
    std::vector<double> t, R;
    for (int k = 0; k <= n; ++k) {
      t.push_back(M_PI * k / n);
      R.push_back(1 + std::sin(t.back()));
    }
    const double err = std::abs(scaledTimes(t, R).back() - (M_PI + 2));
    EXPECT_LT(err, 2.0 * M_PI / n) << n;  // first-order rule: error ~ h * |R'| * T / 2
  }
}

TEST(ScaledTimes, RejectsBadInput) {
  EXPECT_THROW(scaledTimes({}, {}), std::invalid_argument);
  EXPECT_THROW(scaledTimes({0, 1}, {1}), std::invalid_argument);
  EXPECT_THROW(scaledTimes({0, 1, 1}, {1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(scaledTimes({0, 1}, {1, 0}), std::invalid_argument);
  EXPECT_THROW(scaledTimes({0, 1}, {1, NAN}), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::program
