#include "program/needle_circle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/geom_checks.hpp"

namespace stentsew::program {
namespace {

using geom::Pose;
using Eigen::Vector3d;

// A stitch as the demonstration synthesiser sews it (demo/synthesiser.cpp): the needle
// turned by alpha about its centre (0, 0, h) in s0 with z_n = -y_s0; P1 approaches from
// above and turns the tip in and out, P2 turns it on held by B, P3 turns it out and lifts it.
struct Stitch {
  vision::NeedleModel needle;
  double h = 3.4e-3;
  Pose T_n_dB = geom::makePose(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Vector3d::UnitY())), Vector3d(0, 0.004, 0));
  std::vector<Pose> p1, p2, p3;

  Pose needleAt(double alpha) const {
    Eigen::Matrix3d R;
    R.col(0) = Vector3d(std::cos(alpha), 0, std::sin(alpha));
    R.col(1) = Vector3d(-std::sin(alpha), 0, std::cos(alpha));
    R.col(2) = Vector3d(0, -1, 0);
    return geom::makePose(R, Vector3d(0, 0, h));
  }

  explicit Stitch(unsigned seed = 0, double sigma_p = 0, double sigma_r = 0) {
    const double r = needle.radius, half = std::sqrt(r * r - h * h);
    const double a_entry = std::atan2(-h, -half) - needle.arc;
    const double a_tip_out = a_entry + (std::atan2(-h, half) - std::atan2(-h, -half));
    const double a_grasp = a_tip_out + 0.44, a_pull = a_grasp + 0.17, a_out = a_tip_out + needle.arc + 0.26;
    Pose start = needleAt(a_entry - 0.6);
    start.pretranslate(Vector3d(-0.008, 0, 0.012));
    for (int k = 0; k <= 20; ++k) p1.push_back(geom::interpolate(start, needleAt(a_entry - 0.2), k / 20.0));
    for (int k = 1; k <= 60; ++k) p1.push_back(needleAt(a_entry - 0.2 + (a_grasp - a_entry + 0.2) * k / 60.0));
    for (int k = 0; k <= 15; ++k) p2.push_back(needleAt(a_grasp + (a_pull - a_grasp) * k / 15.0) * T_n_dB);
    for (int k = 0; k <= 40; ++k) p3.push_back(needleAt(a_pull + (a_out - a_pull) * k / 40.0));
    for (int k = 1; k <= 20; ++k) {
      Pose T = needleAt(a_out);
      T.pretranslate(Vector3d(0.002, 0, 0.012) * k / 20.0);
      p3.push_back(T);
    }
    if (sigma_p == 0 && sigma_r == 0) return;
    std::mt19937 gen(seed);
    std::normal_distribution<double> n01;
    auto wander = [&](Pose& T) {
      const Vector3d dp(n01(gen), n01(gen), n01(gen)), dr(n01(gen), n01(gen), n01(gen));
      T.pretranslate(sigma_p * dp);
      T.linear() = Eigen::AngleAxisd(sigma_r * dr.norm(), dr.normalized()).toRotationMatrix() * T.linear();
    };
    for (auto* v : {&p1, &p3})
      for (Pose& T : *v) wander(T);
    // B's reach for the needle starts where P1 ends (its grip on the needle is exact).
    const Pose grip = p2.front().inverse() * (needleAt(a_grasp));
    p2.front() = p1.back() * grip.inverse();
    for (std::size_t k = 1; k < p2.size(); ++k) wander(p2[k]);
  }
};

std::vector<Pose> needlePath(const Stitch& s) {
  const Pose grip_B = s.p2.front().inverse() * s.p1.back();
  std::vector<Pose> S = s.p1;
  for (const Pose& T : s.p2) S.push_back(T * grip_B);
  S.insert(S.end(), s.p3.begin(), s.p3.end());
  return S;
}

double turn(const Pose& T, const Vector3d& a, const Eigen::Matrix3d& E) {
  const Vector3d x = T.linear().col(0) - T.linear().col(0).dot(a) * a;
  return std::atan2(x.dot(E.col(1)), x.dot(E.col(0)));
}

// Seeded wander of 0.05 mm per axis and 0.3 deg about each axis on every learned pose (the
// shipped demonstrations' GMR mean wanders ~0.1 mm in height in the fabric): every pose in
// the fabric is moved onto one circle, which is the true one within the noise's mean, turns
// only forwards there, and the poses well clear of the fabric stay as they were.
TEST(NeedleCircle, PutsTheInFabricPosesOnOneCircle) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Stitch truth;
    Stitch s(seed, 0.05e-3, 0.3 * M_PI / 180);
    const std::vector<Pose> before = needlePath(s);
    const Pose grip_B = s.p2.front().inverse() * s.p1.back();
    NeedleCircleOptions opt;
    const NeedleCircleResult r = constrainToNeedleCircle(s.needle, s.p1, s.p2, s.p3, opt);
    ASSERT_TRUE(r.constrained()) << r.message;
    EXPECT_NEAR((r.centre_s0 - Vector3d(0, 0, truth.h)).norm(), 0, 0.03e-3) << seed;
    EXPECT_LT(std::acos(std::min(1.0, r.axis_s0.dot(Vector3d(0, -1, 0)))), 0.2 * M_PI / 180) << seed;
    EXPECT_TRUE(testing::posesNear(s.p2.front().inverse() * s.p1.back(), grip_B, 1e-12, 1e-12));
    const std::vector<Pose> after = needlePath(s);
    ASSERT_EQ(after.size(), before.size());
    const Eigen::Matrix3d E = geom::frameFromZX(r.axis_s0, Vector3d::UnitX());
    int in_fabric = 0, kept = 0;
    double prev_turn = NAN;
    for (std::size_t k = 0; k < after.size(); ++k) {
      const double h = lowestArcHeight(s.needle, before[k], opt.arc_samples);
      if (h < 0) {
        ++in_fabric;
        EXPECT_NEAR((after[k].translation() - r.centre_s0).norm(), 0, 1e-12) << k;
        EXPECT_NEAR((after[k].linear().col(2) - r.axis_s0).norm(), 0, 1e-12) << k;
        const double t = turn(after[k], r.axis_s0, E);
        if (!std::isnan(prev_turn)) {
          EXPECT_GE(std::remainder(t - prev_turn, 2 * M_PI), -1e-12) << k;
        }
        prev_turn = t;
      } else if (h >= opt.blend_height) {
        ++kept;
        EXPECT_TRUE(after[k].isApprox(before[k], 0)) << k;
      }
    }
    EXPECT_EQ(in_fabric, r.poses_in_fabric);
    EXPECT_GT(in_fabric, 60);
    EXPECT_GT(kept, 30);
    // The learned poses were ~0.09 mm off the circle (three axes of 0.05 mm); none moved far.
    EXPECT_GT(r.max_shift, 0.05e-3);
    EXPECT_LT(r.max_shift, 0.3e-3);
  }
}

// A needle that already turns on its circle is left where it is.
TEST(NeedleCircle, AnExactCircleIsAFixedPoint) {
  Stitch s;
  const std::vector<Pose> before = needlePath(s);
  const NeedleCircleResult r = constrainToNeedleCircle(s.needle, s.p1, s.p2, s.p3);
  ASSERT_TRUE(r.constrained());
  EXPECT_LT(r.max_shift, 1e-12);
  EXPECT_LT(r.max_turn, 1e-9);
  const std::vector<Pose> after = needlePath(s);
  for (std::size_t k = 0; k < after.size(); ++k)
    EXPECT_TRUE(testing::posesNear(after[k], before[k], 1e-12, 1e-9)) << k;

}

// References that never reach the fabric are reported and left as learned.
TEST(NeedleCircle, ANeedleThatNeverPiercesIsLeftAlone) {
  Stitch s;
  for (auto* v : {&s.p1, &s.p2, &s.p3})
    for (Pose& T : *v) T.pretranslate(Vector3d(0, 0, 0.01));
  const Stitch copy = s;
  const NeedleCircleResult r = constrainToNeedleCircle(s.needle, s.p1, s.p2, s.p3);
  EXPECT_EQ(r.status, NeedleCircleResult::Status::NeverInFabric);
  EXPECT_NE(r.message.find("never enters the fabric"), std::string::npos);
  for (std::size_t k = 0; k < s.p1.size(); ++k) EXPECT_TRUE(s.p1[k].isApprox(copy.p1[k], 0));
  for (std::size_t k = 0; k < s.p3.size(); ++k) EXPECT_TRUE(s.p3[k].isApprox(copy.p3[k], 0));
}

TEST(NeedleCircle, RejectsEmptyReferencesAndBadOptions) {
  Stitch s;
  std::vector<Pose> empty;
  EXPECT_THROW(constrainToNeedleCircle(s.needle, empty, s.p2, s.p3), std::invalid_argument);
  EXPECT_THROW(constrainToNeedleCircle(s.needle, s.p1, empty, s.p3), std::invalid_argument);
  NeedleCircleOptions bad;
  bad.blend_height = 0;
  EXPECT_THROW(constrainToNeedleCircle(s.needle, s.p1, s.p2, s.p3, bad), std::invalid_argument);
  bad = {};
  bad.arc_samples = 1;
  EXPECT_THROW(constrainToNeedleCircle(s.needle, s.p1, s.p2, s.p3, bad), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::program
