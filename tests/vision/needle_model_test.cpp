#include "vision/needle_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "vision/marker_body.hpp"

namespace stentsew::vision {
namespace {

TEST(NeedleModel, NominalGripHoldsTheWireAcrossTheJawsAtTheGripAngle) {
  const NeedleModel needle;
  const geom::Pose T = needle.T_d_n_nominal();
  const Eigen::Vector3d grip_d = T * needle.point(needle.grip_angle);
  EXPECT_LT(grip_d.norm(), 1e-12);  // the grip point is d's origin
  const Eigen::Vector3d tangent_d = T.linear() * needle.tangent(needle.grip_angle);
  EXPECT_NEAR(tangent_d.z(), 1.0, 1e-12);                              // along z_d
  EXPECT_NEAR((T.linear().col(2) - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);  // plane _|_ jaws
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
  const auto pts = needle.arcPoints(10);
  EXPECT_NEAR((pts.front() - needle.swage()).norm(), 0, 1e-15);
  EXPECT_NEAR((pts.back() - needle.tip()).norm(), 0, 1e-15);
  EXPECT_NEAR((pts.back() - pts.front()).norm(), 2 * needle.radius, 1e-12);  // half circle
}

TEST(NeedleModel, OffsetRoundTripsOverTheSearchRange) {
  const NeedleModel needle;
  const NeedleSearchRange range;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 500; ++i) {
    const NeedleOffset o{range.tx * u(rng), range.rx * u(rng), range.ry * u(rng),
                         range.rz * u(rng)};
    const NeedleOffset back = needleOffset(needle, T_d_n(needle, o));
    EXPECT_NEAR(back.tx, o.tx, 1e-12);
    EXPECT_NEAR(back.rx, o.rx, 1e-12);
    EXPECT_NEAR(back.ry, o.ry, 1e-12);
    EXPECT_NEAR(back.rz, o.rz, 1e-12);
  }
}

// A grip that is the expected one slid along the arc by phi, then moved off the needle's
// circle by a small pose delta (applied in d): the slide comes back as phi, and the
// residual is the pose delta's own (its twist about z_n aside: zero when the delta has no
// rotation, so the residual is exactly its translation).
// A search box holds its own faces (at(+-1, ...), as a search clamped to them returns) and
// nothing beyond them; seed 500 + 12 of the detector's narrow-box test once returned a face
// that contains() rejected by one rounding step.
TEST(NeedleSearchRange, ContainsItsFacesAndNothingBeyond) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1, 1), h(1e-4, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    vision::NeedleSearchRange r;
    r.tx = 0.01 * h(rng), r.rx = h(rng), r.ry = h(rng), r.rz = h(rng);
    r.centre = {0.01 * u(rng), u(rng), u(rng), u(rng)};
    const double a = u(rng) > 0 ? 1.0 : -1.0, b = u(rng) > 0 ? 1.0 : -1.0;
    EXPECT_TRUE(r.contains(r.at(a, b, -a, -b))) << trial;
    EXPECT_TRUE(r.contains(r.at(u(rng), u(rng), u(rng), u(rng)))) << trial;
    EXPECT_FALSE(r.contains(r.at(a * (1 + 1e-6), 0, 0, 0))) << trial;
    EXPECT_FALSE(r.contains(r.at(0, 0, b * (1 + 1e-6), 0))) << trial;
  }
}

TEST(NeedleModel, GripDeviationSeparatesTheSlideAlongTheArcFromTheRest) {
  const NeedleModel needle;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 300; ++i) {
    const geom::Pose expected = T_d_n(needle, {0.003 * u(rng), 0.1 * u(rng), 0.5 * u(rng), 0.3 * u(rng)});
    const double phi = 1.2 * u(rng);
    geom::Pose slid = expected;
    slid.linear() = expected.linear() * Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const GripDeviation pure = gripDeviation(slid, expected);
    EXPECT_NEAR(pure.slide, phi, 1e-12);
    EXPECT_NEAR(pure.residual.translation, 0, 1e-12);
    EXPECT_NEAR(pure.residual.rotation, 0, 1e-7);
    // A slide leaves the circle where it was: the centre and the plane's normal.
    EXPECT_NEAR((slid.translation() - expected.translation()).norm(), 0, 1e-15);
    const Eigen::Vector3d t(0.001 * u(rng), 0.001 * u(rng), 0.001 * u(rng));
    geom::Pose moved = slid;
    moved.translation() += t;
    const GripDeviation off = gripDeviation(moved, expected);
    EXPECT_NEAR(off.slide, phi, 1e-12);
    EXPECT_NEAR(off.residual.translation, t.norm(), 1e-12);
    // A tilt of the needle's plane (about x_n) is residual rotation, not slide.
    const double tilt = 0.2 * u(rng);
    geom::Pose tilted = slid;
    tilted.linear() = slid.linear() * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const GripDeviation tl = gripDeviation(tilted, expected);
    EXPECT_NEAR(tl.residual.rotation, std::abs(tilt), 1e-7);
    EXPECT_GT(geom::poseError(tilted, expected).rotation + 1e-12, tl.residual.rotation);
  }
}

TEST(MarkerBody, PrismMarkersSitOnTheFacesFacingOutwards) {
  for (int faces : {5, 8}) {
    std::vector<int> ids(faces);
    for (int i = 0; i < faces; ++i) ids[i] = 10 + i;
    const double af = faces == 5 ? 0.036 : 0.060, L = faces == 5 ? 0.015 : 0.020;
    const MarkerBody body = prismMarkerBody("b", "DICT_4X4_50", faces, af, ids, L);
    ASSERT_EQ(static_cast<int>(body.markers.size()), faces);
    for (const BodyMarker& m : body.markers) {
      const Eigen::Vector3d n = m.T_b_mk.linear().col(2), c = m.T_b_mk.translation();
      EXPECT_NEAR(n.dot(c), af / 2, 1e-12);            // on the face plane
      EXPECT_NEAR(n.dot(c.normalized()), 1.0, 1e-12);  // facing outwards
      EXPECT_NEAR(m.T_b_mk.linear().col(1).z(), 1.0, 1e-12);  // marker up = prism axis
      const auto k = m.corners();
      EXPECT_NEAR((k[1] - k[0]).norm(), L, 1e-12);
      // Seen from outside (looking along -n) TL -> TR -> BR runs clockwise: (TR-TL)x(BR-TR) = -n L^2.
      EXPECT_NEAR(((k[1] - k[0]).cross(k[2] - k[1])).dot(n), -L * L, 1e-12);
    }
    EXPECT_EQ(body.find(10 + faces - 1), &body.markers.back());
    EXPECT_EQ(body.find(99), nullptr);
  }
  EXPECT_THROW(prismMarkerBody("b", "DICT_4X4_50", 5, 0.036, {1, 2, 3}, 0.015),
               std::invalid_argument);
  EXPECT_THROW(prismMarkerBody("b", "DICT_4X4_50", 5, 0.036, {1, 2, 3, 4, 5}, 0.03),
               std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::vision
