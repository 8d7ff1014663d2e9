#include "vision/rigid_body_pose.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "rendered_adaptors.hpp"
#include "vision/marker_pose.hpp"

namespace stentsew::vision {
namespace {

// Corners of every marker of `body` facing the camera at T_c_b, projected exactly.
std::vector<MarkerObservation> projectBody(const MarkerBody& body, const geom::Pose& T_c_b,
                                           const CameraModel& cam) {
  std::vector<MarkerObservation> out;
  for (const auto& m : body.markers) {
    const geom::Pose T_c_mk = T_c_b * m.T_b_mk;
    if (test::viewAngle(T_c_mk) > 75 * M_PI / 180) continue;
    MarkerObservation o{m.id, {}};
    const auto c = m.corners();
    for (int k = 0; k < 4; ++k) o.corners[k] = cam.project(T_c_b * c[k]);
    out.push_back(o);
  }
  return out;
}

TEST(RigidBodyPose, ExactCornersGiveTheExactPose) {
  std::mt19937_64 rng(3);
  const auto& cellc = test::defaultCell();
  CameraModel cam = test::defaultStereo().left;
  cam.distortion = Eigen::VectorXd(5);
  cam.distortion << -0.1, 0.04, 0.0005, 0.0002, 0;
  for (int i = 0; i < 50; ++i) {
    const MarkerBody body = cell::markerBody(i % 2 ? cellc.needle_drivers[0].adaptor : cellc.mandrel_adaptor, "b");
    const geom::Pose T = test::randomAdaptorPose(rng, 0.45);
    const auto obs = projectBody(body, T, cam);
    const BodyPose p = estimateBodyPose(body, obs, cam);
    ASSERT_TRUE(p.ok) << p.message;
    EXPECT_EQ(p.markers_used.size(), obs.size());
    EXPECT_TRUE(p.markers_rejected.empty());
    const auto e = geom::poseError(p.T_c_b, T);
    EXPECT_LT(e.translation, 1e-8);
    EXPECT_LT(e.rotation, 1e-7);
    EXPECT_LT(p.reprojection_rms, 1e-5);
  }
}

// Issue 5: rigid-body pose (median) <= 0.15 mm and <= 0.2 deg on rendered images.
TEST(RigidBodyPose, RenderedAccuracy) {
  const auto cases = test::renderAdaptors(40, 41, test::scoringOptions());
  const CameraModel& cam = test::defaultStereo().left;
  const MarkerDetector det("DICT_4X4_50", {}, &cam);
  std::vector<double> pos, rot;
  for (const auto& c : cases) {
    const BodyPose p = estimateBodyPose(c.body, det.detect(c.frames.left.image), cam);
    ASSERT_TRUE(p.ok) << p.message;
    EXPECT_TRUE(p.markers_rejected.empty());
    const auto e = geom::poseError(p.T_c_b, c.T_l_b);
    pos.push_back(e.translation);
    rot.push_back(e.rotation);
  }
  std::cout << "rigid body (mono, " << pos.size() << " images): position median " << 1e3 * test::median(pos)
            << " mm, p90 " << 1e3 * test::percentile(pos, 0.9) << " mm; rotation median "
            << test::median(rot) * 180 / M_PI << " deg, p90 " << test::percentile(rot, 0.9) * 180 / M_PI << " deg\n";
  EXPECT_LE(test::median(pos), 0.15e-3);
  EXPECT_LE(test::median(rot), 0.2 * M_PI / 180);
}

// A wrong marker (one observation's corners moved onto another place, as a misdetection or
// a stray copy of the id would be) or a marker of another body is rejected: the pose is the
// one the remaining markers give.
TEST(RigidBodyPose, WrongMarkerIsRejected) {
  const auto cases = test::renderAdaptors(20, 42, test::scoringOptions());
  const CameraModel& cam = test::defaultStereo().left;
  const MarkerDetector det("DICT_4X4_50", {}, &cam);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  int tested = 0;
  for (const auto& c : cases) {
    auto obs = det.detect(c.frames.left.image);
    if (obs.size() < 3) continue;  // a majority of two must stay
    ++tested;
    const std::size_t victim = tested % obs.size();
    const Eigen::Vector2d shift(15 + 20 * std::abs(u(rng)), 20 * u(rng));
    for (auto& p : obs[victim].corners) p += shift;
    MarkerObservation foreign = obs[(victim + 1) % obs.size()];
    foreign.id = 49;  // not on this body: ignored
    obs.push_back(foreign);
    const BodyPose p = estimateBodyPose(c.body, obs, cam);
    ASSERT_TRUE(p.ok) << p.message;
    EXPECT_EQ(p.markers_rejected, std::vector<int>{obs[victim].id});
    auto clean = obs;
    clean.erase(clean.begin() + victim);
    const BodyPose q = estimateBodyPose(c.body, clean, cam);
    ASSERT_TRUE(q.ok);
    const auto e = geom::poseError(p.T_c_b, q.T_c_b);
    EXPECT_LT(e.translation, 1e-7);
    EXPECT_LT(e.rotation, 1e-6);
  }
  EXPECT_GE(tested, 5);
}

// One face seen alone, tilted 8-20 deg, with noisy corners: when its two IPPE poses (tilted
// either way) both fit and differ by more than max_ambiguity_angle, the body pose is
// refused; when it is accepted it is the right one; with a prior near the truth the right
// one is always taken.
TEST(RigidBodyPose, SingleAmbiguousMarker) {
  const auto& cellc = test::defaultCell();
  const CameraModel& cam = test::defaultStereo().left;
  const MarkerBody body = cell::markerBody(cellc.mandrel_adaptor, "mandrel_adaptor");
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.1);
  std::uniform_real_distribution<double> tilt(8 * M_PI / 180, 20 * M_PI / 180);
  int refused = 0, accepted = 0;
  for (int i = 0; i < 40; ++i) {
    const double sign = i % 2 ? 1 : -1;
    const Eigen::Matrix3d R_c_mk = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                                   Eigen::AngleAxisd(sign * tilt(rng), Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
    const geom::Pose T_c_b = geom::makePose(R_c_mk, Eigen::Vector3d(0.01, -0.01, 0.45)) * body.markers[0].T_b_mk.inverse();
    MarkerObservation o{body.markers[0].id, {}};
    const auto c = body.markers[0].corners();
    for (int k = 0; k < 4; ++k) o.corners[k] = cam.project(T_c_b * c[k]) + Eigen::Vector2d(noise(rng), noise(rng));
    const MarkerPose mp = estimateMarkerPose(o, body.markers[0].length, cam);
    const BodyPose p = estimateBodyPose(body, {o}, cam);
    if (!p.ok) {
      ++refused;
      EXPECT_TRUE(mp.ambiguous);
      EXPECT_NE(p.message.find("ambiguous"), std::string::npos);
    } else {
      ++accepted;
      EXPECT_LT(geom::poseError(p.T_c_b, T_c_b).rotation, 3 * M_PI / 180);
    }
    BodyPoseOptions with_prior;
    geom::Pose prior = T_c_b;
    prior.linear() = prior.linear() * Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 1, 1).normalized()).toRotationMatrix();
    with_prior.prior_T_c_b = &prior;
    const BodyPose q = estimateBodyPose(body, {o}, cam, with_prior);
    ASSERT_TRUE(q.ok);
    EXPECT_LT(geom::poseError(q.T_c_b, T_c_b).rotation, 3 * M_PI / 180);
  }
  EXPECT_GE(refused, 5);   // the ambiguity is exercised
  EXPECT_GE(accepted, 5);
}

TEST(RigidBodyPose, NothingSeen) {
  const MarkerBody body = cell::markerBody(test::defaultCell().mandrel_adaptor, "mandrel_adaptor");
  MarkerObservation foreign{33, {}};
  for (auto& c : foreign.corners) c = Eigen::Vector2d(100, 100);
  const BodyPose p = estimateBodyPose(body, {foreign}, test::defaultStereo().left);
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.message.find("no marker of mandrel_adaptor"), std::string::npos);
}

}  // namespace
}  // namespace stentsew::vision
