#include "demo/demonstrated_stitch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "demo/demo_fixtures.hpp"
#include "geom/so3.hpp"

namespace stentsew::demo {
namespace {

// A trial whose needle turns about its fixed centre, `hc` above slot s0's origin along
// z_s0, in the s0 x-z plane (z_n = -y_s0, as the synthesiser pierces): at sample i the tip
// is at s0 (-r cos a_i, 0, hc - r sin a_i) + (0, 0, dz_i). 20 Hz.
Trial needlePath(const DemoMeta& meta, const geom::Pose& T_c_m, double hc, const std::vector<double>& a,
                 const std::vector<double>& dz = {}) {
  Eigen::Matrix3d R_s0_n;
  R_s0_n.col(0) = Eigen::Vector3d::UnitX();
  R_s0_n.col(1) = Eigen::Vector3d::UnitZ();
  R_s0_n.col(2) = -Eigen::Vector3d::UnitY();
  Trial tr;
  tr.file = "trial-turning.csv";
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double z = hc + (i < dz.size() ? dz[i] : 0.0);
    const geom::Pose T_s0_n =
        geom::makePose(R_s0_n * Eigen::AngleAxisd(a[i], Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                       Eigen::Vector3d(0, 0, z));
    const geom::Pose I = geom::Pose::Identity();
    tr.push(i / 20.0, I, true, I, false, T_c_m, 'A', T_c_m * meta.T_m_s0 * T_s0_n);
  }
  return tr;
}

// a from -0.3 to pi + 0.3 rad over `duration` s.
Trial turningNeedle(const DemoMeta& meta, const geom::Pose& T_c_m, double hc, double duration = 3.0) {
  std::vector<double> a;
  const int n = static_cast<int>(duration * 20);
  for (int i = 0; i <= n; ++i) a.push_back(-0.3 + (M_PI + 0.6) * i / n);
  return needlePath(meta, T_c_m, hc, a);
}

TEST(DemonstratedStitch, AlongTheAxisIsTheArcsChordAtTheSurface) {
  const DemoMeta meta = testing::testMeta();  // x_s0 along z_m: no curvature along the stitch
  const double r = meta.needle.radius;
  for (double hc : {0.0030, 0.0034, 0.0037}) {
    const TrialStitch s = measureTrialStitch(turningNeedle(meta, testing::testMandrelPose(), hc), meta);
    ASSERT_TRUE(s.found) << s.message;
    const double half = std::sqrt(r * r - hc * hc);
    EXPECT_NEAR(s.size, 2 * half, 1e-5) << "hc " << hc;
    EXPECT_NEAR(s.entry_s0.x(), -half, 1e-5);
    EXPECT_NEAR(s.exit_s0.x(), half, 1e-5);
    EXPECT_NEAR(s.entry_s0.z(), 0, 1e-9);  // on the cylinder, which the x-y plane touches along x
    EXPECT_NEAR(s.depth, r - hc, 2e-5);
    EXPECT_LT(s.t_entry, s.t_exit);
  }
}

TEST(DemonstratedStitch, AroundTheCircumferenceIsMeasuredAlongTheSurface) {
  // Slot on a 15 mm cylinder with the stitch running around it (x_s0 = y_m): the needle's
  // circle (centre d = R0 + hc from the axis) meets the surface at x = (R0^2 + d^2 - r^2)/2d.
  DemoMeta meta = testing::testMeta();
  const double R0 = 0.015, hc = 0.0034, r = meta.needle.radius;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitY();
  R.col(2) = Eigen::Vector3d::UnitX();
  R.col(1) = R.col(2).cross(R.col(0));
  meta.T_m_s0 = geom::makePose(R, Eigen::Vector3d(R0, 0, 0.02));
  const TrialStitch s = measureTrialStitch(turningNeedle(meta, testing::testMandrelPose(), hc), meta);
  ASSERT_TRUE(s.found) << s.message;
  const double d = R0 + hc, x = (R0 * R0 + d * d - r * r) / (2 * d);
  const double expected = 2 * R0 * std::atan2(std::sqrt(R0 * R0 - x * x), x);
  EXPECT_NEAR(s.size, expected, 1e-5);
  EXPECT_LT(s.size, 2 * std::sqrt(r * r - hc * hc));  // the surface falls away under its tangent plane
  EXPECT_NEAR(s.entry_s0.y(), 0, 1e-9);
}

TEST(DemonstratedStitch, DoesNotDependOnWhereTheCameraSawTheMandrel) {
  const DemoMeta meta = testing::testMeta();
  const TrialStitch ref = measureTrialStitch(turningNeedle(meta, testing::testMandrelPose(), 0.0034), meta);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  for (int k = 0; k < 5; ++k) {
    const geom::Pose T_c_m =
        geom::makePose(geom::expSO3(Eigen::Vector3d(n(rng), n(rng), n(rng))), Eigen::Vector3d(0.1 * n(rng), 0.1 * n(rng), 0.5));
    const TrialStitch s = measureTrialStitch(turningNeedle(meta, T_c_m, 0.0034), meta);
    ASSERT_TRUE(s.found);
    EXPECT_NEAR(s.size, ref.size, 1e-9);
    EXPECT_NEAR((s.entry_s0 - ref.entry_s0).norm(), 0, 1e-9);
  }
}

TEST(DemonstratedStitch, ATipThatFlickersAcrossTheSurfaceIsOneStitch) {
  // The tip comes down onto the fabric, rests there 20 um above it for 1 s while noise
  // takes it 30 um under every 0.2 s, then pierces.
  const DemoMeta meta = testing::testMeta();
  const double r = meta.needle.radius, hc = 0.0034;
  const double a_rest = std::asin((hc - 20e-6) / r);
  std::vector<double> a, dz;
  for (int i = 0; i < 20; ++i) a.push_back(a_rest - 0.5 + 0.5 * i / 20), dz.push_back(0);
  for (int i = 0; i < 20; ++i) a.push_back(a_rest), dz.push_back(i % 4 == 2 ? -50e-6 : 0.0);
  for (int i = 0; i <= 60; ++i) a.push_back(a_rest + (M_PI + 0.3 - a_rest) * i / 60), dz.push_back(0);
  const TrialStitch s = measureTrialStitch(needlePath(meta, testing::testMandrelPose(), hc, a, dz), meta);
  ASSERT_TRUE(s.found) << s.message;
  const double half = std::sqrt(r * r - hc * hc);
  EXPECT_NEAR(s.t_entry, 1.1, 0.05);  // the first dip
  EXPECT_NEAR(s.entry_s0.x(), -half, 0.05e-3);
  EXPECT_NEAR(s.exit_s0.x(), half, 1e-5);
  EXPECT_NEAR(s.size, 2 * half, 0.05e-3);
}

TEST(DemonstratedStitch, SaysWhyWhenThereIsNoStitch) {
  const DemoMeta meta = testing::testMeta();
  const double r = meta.needle.radius;
  const TrialStitch above = measureTrialStitch(turningNeedle(meta, testing::testMandrelPose(), r + 0.0001), meta);
  EXPECT_FALSE(above.found);
  EXPECT_NE(above.message.find("never went"), std::string::npos) << above.message;
  // Only grazing: 0.1 mm under, below min_depth (0.2 mm).
  const TrialStitch grazing = measureTrialStitch(turningNeedle(meta, testing::testMandrelPose(), r - 0.0001), meta);
  EXPECT_FALSE(grazing.found);
  // Already in the fabric when the recording starts.
  Trial tr = turningNeedle(meta, testing::testMandrelPose(), 0.0034);
  const auto cut_head = [](auto& v) { v.erase(v.begin(), v.begin() + 30); };  // a = 1.57 rad: deepest
  cut_head(tr.t);
  cut_head(tr.T_c_n);
  cut_head(tr.T_c_m);
  cut_head(tr.T_c_dA);
  cut_head(tr.T_c_dB);
  const TrialStitch cut = measureTrialStitch(tr, meta);
  EXPECT_FALSE(cut.found);
  EXPECT_NE(cut.message.find("start"), std::string::npos) << cut.message;

  DemoMeta on_axis = meta;
  on_axis.T_m_s0.translation() = Eigen::Vector3d(0, 0, 0.03);
  EXPECT_THROW(measureTrialStitch(tr, on_axis), std::invalid_argument);
}

// The synthesiser's trials as recorded: per trial the stitch of the same trial recorded
// without measurement noise (its per-trial stitch offset, which moves the stitch by
// ~0.1-0.2 mm sd, kept), and near the length they were made with. Over 72 trials of 12
// sets the per-trial error is 0.08 mm RMS and the mean's 0.02 mm (0.11 and 0.06 mm, and
// biased +0.04 mm, after the learner's low-pass filter).
TEST(DemonstratedStitch, RecoversTheSynthesisersStitchThroughTheRecordingNoise) {
  for (double length : {0.0036, 0.0041, 0.0046}) {
    for (unsigned seed : {1u, 2u}) {
      SynthOptions o;
      o.stitch_length = length;
      o.seed = seed;
      o.trials = 6;
      SynthOptions exact = o;
      exact.position_noise = exact.rotation_noise = 0;
      const DemoMeta meta = testing::synthSet(o).set.meta;
      std::vector<Trial> noisy, clean;
      for (const Trial& t : testing::synthSet(o).set.trials) noisy.push_back(t);
      for (const Trial& t : testing::synthSet(exact).set.trials) clean.push_back(t);
      const DemonstratedStitch d = measureDemonstratedStitch(noisy, meta);
      const DemonstratedStitch truth = measureDemonstratedStitch(clean, meta);
      ASSERT_EQ(d.found, 6) << d.trials[0].message;
      ASSERT_EQ(truth.found, 6);
      for (int k = 0; k < 6; ++k) {
        EXPECT_NEAR(d.trials[k].size, truth.trials[k].size, 0.3e-3) << "length " << length << " seed " << seed << " trial " << k;
        EXPECT_NEAR((d.trials[k].entry_s0 - truth.trials[k].entry_s0).norm(), 0, 0.25e-3);
        EXPECT_NEAR((d.trials[k].exit_s0 - truth.trials[k].exit_s0).norm(), 0, 0.25e-3);
      }
      EXPECT_NEAR(d.size_mean, truth.size_mean, 0.06e-3);
      EXPECT_NEAR(d.size_mean, length, 0.2e-3);
      EXPECT_GT(d.size_sd, 0);
    }
  }
  // Without the per-trial offsets either, every trial is the nominal stitch.
  SynthOptions nominal;
  nominal.position_noise = nominal.rotation_noise = nominal.contact_position = nominal.contact_rotation = 0;
  const SynthResult synth = testing::synthSet(nominal);
  const DemonstratedStitch d = measureDemonstratedStitch(synth.set.trials, synth.set.meta);
  EXPECT_NEAR(d.size_mean, nominal.stitch_length, 1e-6);
  EXPECT_LT(d.size_sd, 1e-6);
}

}  // namespace
}  // namespace stentsew::demo
