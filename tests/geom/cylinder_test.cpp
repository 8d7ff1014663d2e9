// Cylinder distances against the closed forms: beside it the distance to the axis less the
// radius, beyond a flat end the distance to its plane, beyond the rim the distance to the
// rim's circle; invariant under a rigid motion of the cylinder and the point together; and
// the least distance to densely sampled surface points outside.
#include "geom/cylinder.hpp"

#include <gtest/gtest.h>

#include <random>

#include "support/geom_checks.hpp"

namespace stentsew::geom {
namespace {

TEST(Cylinder, DistancesBesideBeyondAndInside) {
  const Cylinder k{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0.09), 0.022};
  EXPECT_NEAR(k.distance(Eigen::Vector3d(0, 0, 0.045)), -0.022, 1e-15);             // on the axis
  EXPECT_NEAR(k.distance(Eigen::Vector3d(0, 0.02, 0.085)), -0.002, 1e-15);          // nearer the side
  EXPECT_NEAR(k.distance(Eigen::Vector3d(0, 0.01, 0.087)), -0.003, 1e-15);          // nearer the end
  EXPECT_NEAR(k.distance(Eigen::Vector3d(0.03, 0.04, 0.02)), 0.05 - 0.022, 1e-15);  // beside
  EXPECT_NEAR(k.distance(Eigen::Vector3d(0, 0.01, 0.095)), 0.005, 1e-15);           // past the end
  EXPECT_NEAR(k.distance(Eigen::Vector3d(0.03, 0, -0.004)), std::hypot(0.008, 0.004), 1e-15);  // past the rim
}

TEST(Cylinder, DistanceIsRigidInvariantAndTheSurfacesNearest) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-0.1, 0.1), w(0, 1);
  for (int i = 0; i < 300; ++i) {
    const Cylinder k{Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng)),
                     0.005 + 0.05 * w(rng)};
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    const Pose T = testing::randomPose(rng, 1.0);
    EXPECT_NEAR((Cylinder{T * k.a, T * k.b, k.radius}.distance(T * x)), k.distance(x), 1e-12);
    if (k.distance(x) <= 0) continue;
    // Outside, the distance is the least over the surface's points (sampled on the side
    // and the two ends).
    const Eigen::Vector3d ax = (k.b - k.a).normalized();
    const Eigen::Vector3d e1 = ax.unitOrthogonal(), e2 = ax.cross(e1);
    double d = INFINITY;
    for (int j = 0; j <= 360; ++j) {
      const double phi = 2 * M_PI * j / 360;
      const Eigen::Vector3d rim = k.radius * (std::cos(phi) * e1 + std::sin(phi) * e2);
      for (int l = 0; l <= 100; ++l) {
        d = std::min(d, (x - (k.a + (l / 100.0) * (k.b - k.a) + rim)).norm());       // side
        for (const Eigen::Vector3d& end : {k.a, k.b}) d = std::min(d, (x - (end + (l / 100.0) * rim)).norm());
      }
    }
    EXPECT_LE(k.distance(x), d + 1e-12);
    EXPECT_NEAR(k.distance(x), d, 2e-3 * (k.radius + (k.b - k.a).norm()));
  }
}

}  // namespace
}  // namespace stentsew::geom
