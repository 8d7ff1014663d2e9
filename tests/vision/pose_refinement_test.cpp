// Levenberg-Marquardt on SE(3) over reprojection errors: exact from exact pixels, and the
// per-point weights act as inverse variances (a down-weighted biased point stops biasing
// the pose; uniform weights change nothing).
#include "vision/pose_refinement.hpp"

#include <gtest/gtest.h>

#include <random>

#include "rendered_adaptors.hpp"

namespace stentsew::vision {
namespace {

struct Problem {
  std::vector<RefinementView> views;
  geom::Pose truth;
};

// Two 20 mm squares 30 mm apart on a body 0.45 m in front of the stereo pair.
Problem problem(std::mt19937& rng) {
  const StereoCamera& s = test::defaultStereo();
  std::uniform_real_distribution<double> u(-1, 1);
  Problem p;
  p.truth = geom::makePose(Eigen::AngleAxisd(0.4 * u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized())
                               .toRotationMatrix(),
                           Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), 0.45));
  std::vector<Eigen::Vector3d> pts;
  for (const double x0 : {-0.025, 0.015})
    for (const auto& c : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.02, 0), Eigen::Vector2d(0.02, 0.02),
                          Eigen::Vector2d(0, 0.02)})
      pts.emplace_back(x0 + c.x(), c.y() - 0.01, 0.002 * (x0 > 0));
  for (int side = 0; side < 2; ++side) {
    RefinementView v{side ? &s.right : &s.left, side ? s.T_l_r.inverse() : geom::Pose::Identity(), pts, {}, {}};
    for (const auto& b : pts) v.pixels.push_back(v.camera->project(v.T_v_c * p.truth * b));
    p.views.push_back(std::move(v));
  }
  return p;
}

geom::Pose start(const geom::Pose& truth) {
  geom::Vector6d xi;
  xi << 0.01, -0.02, 0.01, 0.002, -0.001, 0.003;
  return geom::poseExp(xi) * truth;
}

TEST(PoseRefinement, ExactPixelsGiveTheExactPose) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 10; ++trial) {
    const Problem p = problem(rng);
    geom::Pose T = start(p.truth);
    const RefinementResult r = refinePose(p.views, T);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.rms, 1e-6);
    EXPECT_LT(geom::poseError(T, p.truth).translation, 1e-9);
  }
}

TEST(PoseRefinement, WeightsAreInverseVariances) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    Problem p = problem(rng);
    // The second square's corners biased by 1.5 px in both images.
    for (auto& v : p.views)
      for (std::size_t i = 4; i < 8; ++i) v.pixels[i] += Eigen::Vector2d(1.5, -1.0);
    geom::Pose plain = start(p.truth);
    refinePose(p.views, plain);
    const double biased = geom::poseError(plain, p.truth).translation;
    EXPECT_GT(biased, 1e-4);
    // Uniform weights: the same minimum.
    Problem uniform = p;
    for (auto& v : uniform.views) v.weights.assign(v.points_b.size(), 2.5);
    geom::Pose T_uniform = start(p.truth);
    refinePose(uniform.views, T_uniform);
    EXPECT_LT(geom::poseError(T_uniform, plain).translation, 1e-9);
    // The biased square weighted 1e-8: the pose of the other one, exact to ~1e-8 of the bias.
    Problem down = p;
    for (auto& v : down.views) {
      v.weights.assign(v.points_b.size(), 1.0);
      for (std::size_t i = 4; i < 8; ++i) v.weights[i] = 1e-8;
    }
    geom::Pose T_down = start(p.truth);
    const RefinementResult r = refinePose(down.views, T_down);
    EXPECT_LT(geom::poseError(T_down, p.truth).translation, 1e-3 * biased);
    EXPECT_LT(r.rms, 1e-3);  // weighted RMS: the biased corners hardly count
  }
}

}  // namespace
}  // namespace stentsew::vision
