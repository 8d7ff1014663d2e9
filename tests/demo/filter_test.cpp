#include "demo/filter.hpp"

#include <gtest/gtest.h>

#include <complex>
#include <random>

#include "demo/demo_fixtures.hpp"
#include "geom/so3.hpp"
#include "support/geom_checks.hpp"

namespace stentsew::demo {
namespace {

// |H(f)| of the cascade, evaluated from its coefficients.
double magnitude(const Butterworth& f, double hz, double rate) {
  const std::complex<double> z1 = std::polar(1.0, -2 * M_PI * hz / rate);  // z^-1
  std::complex<double> h = 1;
  for (const auto& s : f.sections) h *= (s[0] + s[1] * z1 + s[2] * z1 * z1) / (1.0 + s[4] * z1 + s[5] * z1 * z1);
  return std::abs(h);
}

// The Butterworth response after the bilinear transform with pre-warping.
double analyticMagnitude(int order, double hz, double cutoff, double rate) {
  const double ratio = std::tan(M_PI * hz / rate) / std::tan(M_PI * cutoff / rate);
  return 1 / std::sqrt(1 + std::pow(ratio, 2 * order));
}

// Least-squares amplitude and phase of a sinusoid of frequency hz over samples [a, b).
std::pair<double, double> fitSinusoid(const std::vector<double>& x, double hz, double rate, std::size_t a, std::size_t b) {
  Eigen::MatrixXd A(b - a, 2);
  Eigen::VectorXd y(b - a);
  for (std::size_t i = a; i < b; ++i) {
    A(i - a, 0) = std::sin(2 * M_PI * hz * i / rate);
    A(i - a, 1) = std::cos(2 * M_PI * hz * i / rate);
    y(i - a) = x[i];
  }
  const Eigen::Vector2d c = A.colPivHouseholderQr().solve(y);
  return {c.norm(), std::atan2(c[1], c[0])};
}

TEST(Butterworth, MatchesTheAnalyticResponse) {
  for (int order = 1; order <= 6; ++order)
    for (double cutoff : {1.0, 3.0, 6.0}) {
      const Butterworth f = butterworthLowPass(order, cutoff, 20);
      EXPECT_EQ(f.sections.size(), std::size_t((order + 1) / 2));
      EXPECT_NEAR(magnitude(f, 0, 20), 1, 1e-12);
      EXPECT_NEAR(magnitude(f, cutoff, 20), std::sqrt(0.5), 1e-9) << "order " << order;
      for (double hz : {0.3, 2.0, 4.5, 8.0, 9.9})
        EXPECT_NEAR(magnitude(f, hz, 20), analyticMagnitude(order, hz, cutoff, 20), 1e-9);
    }
  EXPECT_THROW(butterworthLowPass(0, 3, 20), std::invalid_argument);
  EXPECT_THROW(butterworthLowPass(2, 10, 20), std::invalid_argument);
}

TEST(Filtfilt, PassesLowFrequenciesWithZeroPhaseAndAttenuatesHighOnes) {
  const double rate = 20, cutoff = 3;
  const Butterworth f = butterworthLowPass(2, cutoff, rate);
  for (double hz : {0.4, 1.0, 2.0, 3.0, 5.0, 8.0}) {
    for (double phase : {0.0, 0.7}) {
      std::vector<double> x(400);
      for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * M_PI * hz * i / rate + phase);
      const std::vector<double> y = filtfilt(f, x);
      const auto [amp, ph] = fitSinusoid(y, hz, rate, 100, 300);
      const double want = std::pow(analyticMagnitude(2, hz, cutoff, rate), 2);  // two passes
      EXPECT_NEAR(amp, want, 1e-3 + 1e-3 * want) << hz << " Hz";
      if (want > 0.05) {
        EXPECT_NEAR(std::remainder(ph - phase, 2 * M_PI), 0, 1e-3) << hz << " Hz: phase lag";
      }
    }
  }
}

TEST(Filtfilt, EdgesKeepConstantsAndRampsWithoutTransients) {
  const Butterworth f = butterworthLowPass(2, 3, 20);
  std::vector<double> c(50, 0.37), r(50);
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = 0.002 * double(i) - 0.01;
  const auto yc = filtfilt(f, c), yr = filtfilt(f, r);
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_NEAR(yc[i], 0.37, 1e-12);
  // A ramp: odd extension keeps it straight across the ends; the start-up from a
  // constant state leaves a small transient, well below one step of the ramp.
  for (std::size_t i = 0; i < r.size(); ++i) EXPECT_NEAR(yr[i], r[i], 0.1 * 0.002) << i;
  EXPECT_EQ(filtfilt(f, std::vector<double>{1.5}), std::vector<double>{1.5});
}

std::vector<geom::Pose> rotationsAbout(const Eigen::Vector3d& axis, const std::vector<double>& angles) {
  std::vector<geom::Pose> out;
  for (double a : angles) out.push_back(geom::makePose(geom::expSO3(a * axis.normalized()), Eigen::Vector3d::Zero()));
  return out;
}

TEST(LowPassPoses, OrientationThroughThePiWrapStaysUnitAndSmooth) {
  // About a fixed axis, 1.3 turns: relative to any reference the rotation vector jumps at
  // pi (twice here), so the filter only works on the unwrapped tangent path.
  std::vector<double> angles;
  for (int i = 0; i < 160; ++i) angles.push_back(-1.0 + 8.2 * i / 159);
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, -2, 0.5)}) {
    const auto raw = rotationsAbout(axis, angles);
    const auto out = lowPassPoses(raw, 20, {});
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_TRUE(testing::isRotation(out[i].linear(), 1e-9));
      // A rotation linear in time is its own low-pass (up to the edge transient).
      EXPECT_LT(geom::rotationAngle(out[i].linear().transpose() * raw[i].linear()), 1e-3) << i;
    }
  }
}

TEST(LowPassPoses, AFullTurnAndMoreWithNoise) {
  // 1.1 turns about an oblique axis with a wobble, plus 0.2 deg noise: no single chart holds
  // it without distortion; the result must still be smooth, unit and close to the truth.
  std::mt19937_64 rng(17);
  std::normal_distribution<double> g(0, 1);
  const Eigen::Matrix3d R0 = testing::randomRotation(rng);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  std::vector<geom::Pose> truth, noisy;
  for (int i = 0; i < 240; ++i) {
    const double u = i / 239.0;
    const Eigen::Matrix3d R = R0 * geom::expSO3(1.1 * 2 * M_PI * u * axis) * geom::expSO3(Eigen::Vector3d(0.2 * std::sin(3 * u), 0, 0));
    truth.push_back(geom::makePose(R, Eigen::Vector3d::Zero()));
    noisy.push_back(geom::makePose(R * geom::expSO3(0.0035 * Eigen::Vector3d(g(rng), g(rng), g(rng))), Eigen::Vector3d::Zero()));
  }
  const auto out = lowPassPoses(noisy, 20, {1.5, 2});  // noise energy passed: ~15 %
  double e_raw = 0, e_out = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_TRUE(testing::isRotation(out[i].linear(), 1e-9));
    e_raw += std::pow(geom::rotationAngle(noisy[i].linear().transpose() * truth[i].linear()), 2);
    e_out += std::pow(geom::rotationAngle(out[i].linear().transpose() * truth[i].linear()), 2);
    if (i > 0) {
      EXPECT_LT(geom::rotationAngle(out[i - 1].linear().transpose() * out[i].linear()), 0.06) << i;
    }
  }
  EXPECT_LT(e_out, 0.3 * e_raw);
}

TEST(LowPass, BringsSynthesisedTrialsCloserToTheirNoiseFreeTruth) {
  demo::SynthOptions o;
  o.trials = 2;
  const SynthResult noisy = testing::synthSet(o);
  o.position_noise = o.rotation_noise = 0;
  const SynthResult clean = testing::synthSet(o);
  for (int k = 0; k < 2; ++k) {
    const Trial f = lowPass(noisy.set.trials[k], {});
    const Trial &raw = noisy.set.trials[k], &truth = clean.set.trials[k];
    double pr = 0, pf = 0, rr = 0, rf = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      pr += (raw.T_c_n[i].translation() - truth.T_c_n[i].translation()).squaredNorm();
      pf += (f.T_c_n[i].translation() - truth.T_c_n[i].translation()).squaredNorm();
      rr += std::pow(geom::rotationAngle(raw.T_c_n[i].linear().transpose() * truth.T_c_n[i].linear()), 2);
      rf += std::pow(geom::rotationAngle(f.T_c_n[i].linear().transpose() * truth.T_c_n[i].linear()), 2);
    }
    EXPECT_LT(pf, 0.5 * pr);
    EXPECT_LT(rf, 0.5 * rr);
  }
}

TEST(LowPassPoses, RecoversASmoothMotionFromNoise) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 1);
  for (int rep = 0; rep < 5; ++rep) {
    const Eigen::Matrix3d R0 = testing::randomRotation(rng);
    std::vector<geom::Pose> truth, noisy;
    for (int i = 0; i < 200; ++i) {
      const double t = i / 20.0;
      const Eigen::Vector3d w(1.2 * std::sin(0.5 * t), 0.8 * std::cos(0.3 * t), 2.5 * std::sin(0.2 * t + rep));
      const Eigen::Vector3d p(0.01 * std::sin(0.6 * t), 0.02 * t, -0.005 * std::cos(0.9 * t));
      truth.push_back(geom::makePose(R0 * geom::expSO3(w), p));
      const Eigen::Vector3d dw(noise(rng), noise(rng), noise(rng)), dp(noise(rng), noise(rng), noise(rng));
      geom::Pose n = truth.back();
      n.linear() = n.linear() * geom::expSO3(0.01 * dw);
      n.translation() += 0.0005 * dp;
      noisy.push_back(n);
    }
    const auto out = lowPassPoses(noisy, 20, {2.0, 2});
    double e_raw = 0, e_out = 0, p_raw = 0, p_out = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      ASSERT_TRUE(testing::isRotation(out[i].linear(), 1e-9));
      e_raw += std::pow(geom::rotationAngle(noisy[i].linear().transpose() * truth[i].linear()), 2);
      e_out += std::pow(geom::rotationAngle(out[i].linear().transpose() * truth[i].linear()), 2);
      p_raw += (noisy[i].translation() - truth[i].translation()).squaredNorm();
      p_out += (out[i].translation() - truth[i].translation()).squaredNorm();
    }
    EXPECT_LT(e_out, 0.25 * e_raw) << "rotation error energy";
    EXPECT_LT(p_out, 0.25 * p_raw) << "position error energy";
  }
}

TEST(LowPass, FiltersEveryPoseStreamAndKeepsTheRest) {
  demo::SynthOptions o;
  o.trials = 1;
  const Trial raw = testing::synthSet(o).set.trials[0];
  const Trial f = lowPass(raw, {});
  ASSERT_EQ(f.size(), raw.size());
  EXPECT_EQ(f.t, raw.t);
  EXPECT_EQ(f.jaw_A, raw.jaw_A);
  EXPECT_EQ(f.jaw_B, raw.jaw_B);
  EXPECT_EQ(f.holder, raw.holder);
  // The mandrel is static: filtering shrinks its measured scatter.
  auto scatter = [](const std::vector<geom::Pose>& v) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& T : v) mean += T.translation();
    mean /= double(v.size());
    double s = 0;
    for (const auto& T : v) s += (T.translation() - mean).squaredNorm();
    return std::sqrt(s / double(v.size()));
  };
  EXPECT_LT(scatter(f.T_c_m), 0.6 * scatter(raw.T_c_m));
  for (std::size_t i = 0; i < f.size(); ++i) EXPECT_TRUE(testing::isRotation(f.T_c_n[i].linear(), 1e-9));
}

}  // namespace
}  // namespace stentsew::demo
