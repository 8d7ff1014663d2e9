#include "vision/stereo.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "rendered_adaptors.hpp"

namespace stentsew::vision {
namespace {

TEST(Stereo, TriangulatesExactProjections) {
  StereoCamera s = test::defaultStereo();
  s.left.distortion = Eigen::VectorXd(5);
  s.left.distortion << -0.12, 0.05, 0.001, 0, 0;
  s.right.distortion = Eigen::VectorXd(8);
  s.right.distortion << -0.1, 0.03, 0, 0.001, 0, 0.01, 0, 0;
  s.T_l_r = geom::makePose(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                           Eigen::Vector3d(0.06, 0.002, -0.001));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(0.1 * u(rng), 0.08 * u(rng), 0.45 + 0.1 * u(rng));
    const auto x = triangulate(s, s.left.project(p), s.right.project(s.T_l_r.inverse() * p));
    ASSERT_TRUE(x);
    EXPECT_LT((*x - p).norm(), 1e-9);
  }
}

// Issue 5: stereo better than mono in depth; and the fused pose at least as accurate as
// the rigid-body thresholds. Depth = the body origin's z in the left camera.
TEST(Stereo, RenderedStereoBeatsMonoInDepth) {
  const auto cases = test::renderAdaptors(40, 51, test::scoringOptions());
  const StereoCamera& s = test::defaultStereo();
  const MarkerDetector left("DICT_4X4_50", {}, &s.left), right("DICT_4X4_50", {}, &s.right);
  std::vector<double> mono_depth, stereo_depth, pos, rot, tri;
  int mono_refused = 0;
  for (const auto& c : cases) {
    const auto ol = left.detect(c.frames.left.image), orr = right.detect(c.frames.right.image);
    const BodyPose m = estimateBodyPose(c.body, ol, s.left);
    const BodyPose p = estimateBodyPoseStereo(c.body, ol, orr, s);
    ASSERT_TRUE(p.ok) << p.message;
    if (!m.ok) {  // one face alone, ambiguous in one image: stereo resolves it
      EXPECT_NE(m.message.find("ambiguous"), std::string::npos) << m.message;
      ++mono_refused;
      continue;
    }
    mono_depth.push_back(std::abs(m.T_c_b.translation().z() - c.T_l_b.translation().z()));
    stereo_depth.push_back(std::abs(p.T_c_b.translation().z() - c.T_l_b.translation().z()));
    const auto e = geom::poseError(p.T_c_b, c.T_l_b);
    pos.push_back(e.translation);
    rot.push_back(e.rotation);
    for (const auto& t : triangulateMarkers(s, ol, orr)) {
      const BodyMarker* bm = c.body.find(t.id);
      ASSERT_NE(bm, nullptr);
      tri.push_back((t.p_l - c.T_l_b * bm->corners()[t.corner]).norm());
    }
  }
  std::cout << "depth error median: mono " << 1e3 * test::median(mono_depth) << " mm (p90 "
            << 1e3 * test::percentile(mono_depth, 0.9) << "), stereo " << 1e3 * test::median(stereo_depth)
            << " mm (p90 " << 1e3 * test::percentile(stereo_depth, 0.9) << ")\n"
            << "stereo pose: position median " << 1e3 * test::median(pos) << " mm, p90 "
            << 1e3 * test::percentile(pos, 0.9) << " mm; rotation median " << test::median(rot) * 180 / M_PI
            << " deg, p90 " << test::percentile(rot, 0.9) * 180 / M_PI << " deg\n"
            << "triangulated corners (" << tri.size() << "): median " << 1e3 * test::median(tri) << " mm\n";
  EXPECT_LE(mono_refused, 4);
  EXPECT_LT(test::median(stereo_depth), test::median(mono_depth));
  EXPECT_LT(test::percentile(stereo_depth, 0.9), test::percentile(mono_depth, 0.9));
  EXPECT_LE(test::median(pos), 0.15e-3);
  EXPECT_LE(test::median(rot), 0.2 * M_PI / 180);
  ASSERT_GT(tri.size(), 100u);
  EXPECT_LE(test::median(tri), 0.3e-3);
}

// Markers seen by one camera only still give the pose (the other image is empty), unless a
// single face is all there is and it is ambiguous.
TEST(Stereo, OneCameraSuffices) {
  const auto cases = test::renderAdaptors(6, 52, test::scoringOptions());
  const StereoCamera& s = test::defaultStereo();
  const MarkerDetector right("DICT_4X4_50", {}, &s.right);
  int refused = 0;
  for (const auto& c : cases) {
    const BodyPose p = estimateBodyPoseStereo(c.body, {}, right.detect(c.frames.right.image), s);
    if (!p.ok) {
      EXPECT_NE(p.message.find("ambiguous"), std::string::npos) << p.message;
      ++refused;
      continue;
    }
    EXPECT_LT(geom::poseError(p.T_c_b, c.T_l_b).translation, 1e-3);
  }
  EXPECT_LE(refused, 2);
  const BodyPose none = estimateBodyPoseStereo(cases[0].body, {}, {}, s);
  EXPECT_FALSE(none.ok);
}

}  // namespace
}  // namespace stentsew::vision
