#include "vision/marker_pose.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/calib3d.hpp>
#include <random>

#include "rendered_adaptors.hpp"
#include "vision/marker_body.hpp"

namespace stentsew::vision {
namespace {

CameraModel distortedCamera() {
  CameraModel c = test::defaultStereo().left;
  c.distortion = Eigen::VectorXd(5);
  c.distortion << -0.12, 0.05, 0.001, -0.0005, 0.0;
  return c;
}

MarkerObservation project(int id, double L, const geom::Pose& T_c_mk, const CameraModel& cam) {
  MarkerObservation m;
  m.id = id;
  const auto c = markerCorners(L);
  for (int k = 0; k < 4; ++k) m.corners[k] = cam.project(T_c_mk * c[k]);
  return m;
}

geom::Pose randomMarkerPose(std::mt19937& rng, double max_tilt) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), 0).normalized();
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *  // facing the camera
                             Eigen::AngleAxisd(max_tilt * std::abs(u(rng)), axis))
                                .toRotationMatrix();
  return geom::makePose(R, Eigen::Vector3d(0.08 * u(rng), 0.06 * u(rng), 0.45 + 0.05 * u(rng)));
}

TEST(MarkerPose, ExactCornersGiveTheExactPose) {
  std::mt19937 rng(1);
  const CameraModel cam = distortedCamera();
  for (int i = 0; i < 200; ++i) {
    const geom::Pose T = randomMarkerPose(rng, 70 * M_PI / 180);
    const double L = 0.01 + 0.02 * (i % 3);
    const MarkerPose p = estimateMarkerPose(project(i, L, T, cam), L, cam);
    ASSERT_TRUE(p.ok);
    EXPECT_EQ(p.id, i);
    const auto e = geom::poseError(p.T_c_mk, T);
    // Nearly frontal squares are ambiguous; the best of the two is exact.
    const auto ea = geom::poseError(p.T_c_mk_alt, T);
    EXPECT_LT(std::min(e.translation, ea.translation), 1e-8);
    EXPECT_LT(std::min(e.rotation, ea.rotation), 1e-7);
    EXPECT_LT(p.reprojection_rms, 1e-6);
  }
}

// A small marker seen frontally with realistic corner noise: two poses, tilted opposite
// ways, explain it and the estimator says so; a strongly tilted one is unambiguous and right.
TEST(MarkerPose, AmbiguityIsReported) {
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0, 0.05);  // about our corner accuracy
  const CameraModel cam = test::defaultStereo().left;
  int frontal_ambiguous = 0, tilted_ambiguous = 0, tilted_wrong = 0;
  for (int i = 0; i < 50; ++i) {
    const geom::Pose frontal = geom::makePose(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                                                  Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                                              Eigen::Vector3d(0.01, 0, 0.45));
    MarkerObservation m = project(1, 0.02, frontal, cam);
    for (auto& c : m.corners) c += Eigen::Vector2d(noise(rng), noise(rng));
    frontal_ambiguous += estimateMarkerPose(m, 0.02, cam).ambiguous;

    const geom::Pose tilted = geom::makePose(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                                                 Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix(),
                                             Eigen::Vector3d(0.01, 0, 0.45));
    MarkerObservation mt = project(1, 0.02, tilted, cam);
    for (auto& c : mt.corners) c += Eigen::Vector2d(noise(rng), noise(rng));
    const MarkerPose pt = estimateMarkerPose(mt, 0.02, cam);
    tilted_ambiguous += pt.ambiguous;
    tilted_wrong += geom::poseError(pt.T_c_mk, tilted).rotation > 5 * M_PI / 180;
  }
  EXPECT_GE(frontal_ambiguous, 45);
  EXPECT_EQ(tilted_ambiguous, 0);
  EXPECT_EQ(tilted_wrong, 0);
}

geom::Pose fromCv(const cv::Vec3d& r, const cv::Vec3d& t) {
  cv::Mat R;
  cv::Rodrigues(r, R);
  Eigen::Matrix3d Re;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) Re(a, b) = R.at<double>(a, b);
  return geom::makePose(Re, Eigen::Vector3d(t[0], t[1], t[2]));
}

// Issue 5: single-marker pose (median) <= 0.3 mm and <= 0.5 deg on rendered images at the
// working distance. OpenCV's estimatePoseSingleMarkers (SOLVEPNP_ITERATIVE) is measured on
// the same images beside it: on OpenCV's own corners (CORNER_REFINE_SUBPIX) and on ours.
TEST(MarkerPose, RenderedSingleMarkerAccuracy) {
  const auto cases = test::renderAdaptors(40, 31, test::scoringOptions());
  const CameraModel& cam = test::defaultStereo().left;
  const MarkerDetector ours("DICT_4X4_50", {}, &cam);
  std::vector<double> pos, rot, cv_pos, cv_rot, cvours_pos, cvours_rot;
  const auto cvParams = [] {
    auto p = cv::aruco::DetectorParameters::create();
    p->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    return p;
  }();
  const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  for (const auto& c : cases) {
    const sim::Frame& f = c.frames.left;
    for (const auto& o : ours.detect(f.image)) {
      const sim::MarkerTruth* t = f.marker(o.id);
      ASSERT_NE(t, nullptr);
      const double L = c.body.find(o.id)->length;
      const MarkerPose p = estimateMarkerPose(o, L, cam);
      ASSERT_TRUE(p.ok);
      const auto e = geom::poseError(p.T_c_mk, t->T_c_marker);
      pos.push_back(e.translation);
      rot.push_back(e.rotation);
      std::vector<std::vector<cv::Point2f>> corners(1);
      for (const auto& q : o.corners) corners[0].emplace_back(float(q.x()), float(q.y()));
      std::vector<cv::Vec3d> rv, tv;
      cv::aruco::estimatePoseSingleMarkers(corners, float(L), cam.cvK(), cam.cvDistortion(), rv, tv);
      const auto ec = geom::poseError(fromCv(rv[0], tv[0]), t->T_c_marker);
      cvours_pos.push_back(ec.translation);
      cvours_rot.push_back(ec.rotation);
    }
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(f.image, dict, corners, ids, cvParams);
    std::vector<cv::Vec3d> rv, tv;
    if (!ids.empty()) cv::aruco::estimatePoseSingleMarkers(corners, 0.02f, cam.cvK(), cam.cvDistortion(), rv, tv);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const sim::MarkerTruth* t = f.marker(ids[i]);
      if (!t || !c.body.find(ids[i]) || test::viewAngle(t->T_c_marker) > 70 * M_PI / 180) continue;
      ASSERT_DOUBLE_EQ(c.body.find(ids[i])->length, 0.02);
      const auto e = geom::poseError(fromCv(rv[i], tv[i]), t->T_c_marker);
      cv_pos.push_back(e.translation);
      cv_rot.push_back(e.rotation);
    }
  }
  const auto report = [](const char* what, const std::vector<double>& p, const std::vector<double>& r) {
    std::cout << what << " (" << p.size() << " markers): position median " << 1e3 * test::median(p)
              << " mm, p90 " << 1e3 * test::percentile(p, 0.9) << " mm; rotation median "
              << test::median(r) * 180 / M_PI << " deg, p90 " << test::percentile(r, 0.9) * 180 / M_PI << " deg\n";
  };
  report("ours (edge lines + IPPE + LM)", pos, rot);
  report("OpenCV estimatePoseSingleMarkers on our corners", cvours_pos, cvours_rot);
  report("OpenCV detectMarkers(SUBPIX) + estimatePoseSingleMarkers", cv_pos, cv_rot);
  ASSERT_GT(pos.size(), 60u);
  EXPECT_LE(test::median(pos), 0.3e-3);
  EXPECT_LE(test::median(rot), 0.5 * M_PI / 180);
}

}  // namespace
}  // namespace stentsew::vision
