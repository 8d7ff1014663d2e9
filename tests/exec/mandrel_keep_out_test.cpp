// The executor's keep-out: a straight mandrel is one cylinder over its whole length (past its
// slots), a bent one follows its centreline, a program without the body falls back to the
// slots' extent, and the adaptor's cylinder reaches its prism's corners.
#include "exec/mandrel_keep_out.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace stentsew::exec {
namespace {

cell::PrismAdaptor hexAdaptor() {
  cell::PrismAdaptor a;
  a.faces = 6;
  a.across_flats = 0.03;
  a.length = 0.02;
  return a;
}

const geom::Pose kT_m_a = geom::makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -0.012));

program::Program slotsOnARing(double z0, double z1, double radius) {
  program::Program p;
  for (int i = 0; i < 8; ++i) {
    program::Stitch st;
    const double phi = 2 * M_PI * i / 8, z = z0 + (z1 - z0) * i / 7;
    st.T_m_s = geom::makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(radius * std::cos(phi), radius * std::sin(phi), z));
    p.stitches.push_back(st);
  }
  return p;
}

double distance(const std::vector<geom::Cylinder>& ks, const Eigen::Vector3d& x) {
  double d = INFINITY;
  for (const geom::Cylinder& k : ks) d = std::min(d, k.distance(x));
  return d;
}

TEST(MandrelKeepOut, AStraightBodyCoversItsLengthPastTheSlots) {
  program::Program p = slotsOnARing(0.017, 0.070, 0.022);
  p.mandrel.known = true;
  p.mandrel.length = 0.09;
  p.mandrel.outer_diameter = 0.044;
  const auto ks = mandrelKeepOut(p, hexAdaptor(), kT_m_a);
  ASSERT_EQ(ks.size(), 2u);
  EXPECT_NEAR(distance(ks, Eigen::Vector3d(0.0215, 0, 0.086)), -0.0005, 1e-12);  // past the last slot, inside
  EXPECT_NEAR(distance(ks, Eigen::Vector3d(0.03, 0, 0.05)), 0.008, 1e-12);
  EXPECT_GT(distance(ks, Eigen::Vector3d(0, 0, 0.095)), 0.004);
  // Without the body, the far end is not guarded.
  const auto fallback = mandrelKeepOut(slotsOnARing(0.017, 0.070, 0.022), hexAdaptor(), kT_m_a);
  ASSERT_EQ(fallback.size(), 2u);
  EXPECT_GT(distance(fallback, Eigen::Vector3d(0.0215, 0, 0.086)), 0.01);
  EXPECT_NEAR(distance(fallback, Eigen::Vector3d(0.0215, 0, 0.05)), -0.0005, 1e-12);
  // ... from the adaptor's near end (z = -0.002) to the highest slot.
  EXPECT_NEAR(distance(fallback, Eigen::Vector3d(0.0215, 0, 0.005)), -0.0005, 1e-12);
  EXPECT_NEAR(fallback[0].a.z(), -0.002, 1e-12);
  EXPECT_NEAR(fallback[0].b.z(), 0.070, 1e-12);
}

TEST(MandrelKeepOut, TheAdaptorReachesItsCorners) {
  const auto ks = mandrelKeepOut(program::Program{}, hexAdaptor(), kT_m_a);
  ASSERT_EQ(ks.size(), 1u);
  EXPECT_NEAR(ks[0].radius, 0.015 / std::cos(M_PI / 6), 1e-12);
  EXPECT_NEAR(ks[0].a.z(), -0.022, 1e-12);
  EXPECT_NEAR(ks[0].b.z(), -0.002, 1e-12);
}

TEST(MandrelKeepOut, ABentBodyFollowsItsCentreline) {
  program::Program p = slotsOnARing(0.01, 0.05, 0.01);
  p.mandrel.known = true;
  p.mandrel.length = 0.1;
  p.mandrel.outer_diameter = 0.02;
  // A quarter circle of radius 0.05 m from the origin, bending towards +x.
  for (int i = 0; i <= 16; ++i) {
    const double t = M_PI / 2 * i / 16;
    p.mandrel.centreline.emplace_back(0.05 * (1 - std::cos(t)), 0, 0.05 * std::sin(t));
  }
  const auto ks = mandrelKeepOut(p, hexAdaptor(), kT_m_a);
  ASSERT_EQ(ks.size(), 17u);  // 16 spans and the adaptor
  // Within the radius of the arc, inside (the chords stray 0.06 mm from it); beyond 11 mm,
  // outside; past the arc's end, where a straight axis along z would reach, outside too.
  for (int i = 1; i < 100; ++i) {
    const double t = M_PI / 2 * i / 100;
    const Eigen::Vector3d on(0.05 * (1 - std::cos(t)), 0, 0.05 * std::sin(t));
    const Eigen::Vector3d normal(std::cos(t), 0, -std::sin(t));  // in the bend's plane
    for (const Eigen::Vector3d& off : {normal, Eigen::Vector3d(-normal), Eigen::Vector3d(Eigen::Vector3d::UnitY())}) {
      EXPECT_LT(distance(ks, on + 0.0099 * off), 0) << "t = " << t;
      EXPECT_GT(distance(ks, on + 0.011 * off), 0) << "t = " << t;
    }
  }
  EXPECT_GT(distance(ks, Eigen::Vector3d(0, 0, 0.1)), 0.02);
}

}  // namespace
}  // namespace stentsew::exec
