// The simulated camera: frames exposed at the camera rate, delivered one latency later,
// showing the world's true state at their exposure; lost frames, dropouts, occlusions.
#include "sim/sim_camera.hpp"

#include <gtest/gtest.h>

#include <map>
#include <opencv2/core.hpp>

#include "cell/io.hpp"
#include "sim/sim_cell.hpp"
#include "sim_fixtures.hpp"
#include "vision/io.hpp"

namespace stentsew::sim {
namespace {

class SimCameraTest : public ::testing::Test {
 protected:
  cell::CellConfig cell = cell::readCellConfig(test::defaultCellFile());
  design::DesignTruth truth = test::analyticTruth();
  vision::StereoCamera stereo = vision::readStereoCalibration(cell.camera.calibration);
  SimCell make(const SimNoise& noise, unsigned seed = 1) {
    return makeSimCell(cell, noise, truth, seed, {}, stereo);
  }
};

TEST_F(SimCameraTest, FramesArriveOneLatencyAfterTheirExposure) {
  SimCell sim = make(SimNoise());
  cell::CameraDriver& cam = *sim.drivers.camera;
  const double period = 1.0 / cell.camera.rate, latency = SimNoise().camera_latency;
  cell::StereoFrame f;
  ASSERT_TRUE(cam.nextFrame(-1, 1.0, f).ok());
  EXPECT_EQ(f.sequence, 0);
  EXPECT_NEAR(f.t_exposure, 0.0, 1e-12);
  EXPECT_NEAR(sim.world->time(), latency, 1e-9);  // waited for its arrival
  EXPECT_EQ(f.left.cols, stereo.left.width);
  EXPECT_EQ(f.left.rows, stereo.left.height);
  EXPECT_EQ(f.left.type(), CV_8UC1);
  EXPECT_FALSE(f.right.empty());
  ASSERT_TRUE(cam.nextFrame(0, 1.0, f).ok());
  EXPECT_EQ(f.sequence, 1);
  EXPECT_NEAR(sim.world->time(), period + latency, 1e-9);
  sim.drivers.clock->sleepUntil(0.33);
  ASSERT_TRUE(cam.nextFrame(1, 1.0, f).ok());
  // The newest arrived: exposed at 0.25 (arrived 0.30); 0.30's arrives at 0.35.
  EXPECT_EQ(f.sequence, 5);
  EXPECT_NEAR(f.t_exposure, 0.25, 1e-12);
  EXPECT_NEAR(sim.world->time(), 0.33, 1e-9);  // no wait
  cv::Scalar mean, sd;
  cv::meanStdDev(f.left, mean, sd);
  EXPECT_GT(sd[0], 5.0);  // something is in the picture
  // Nothing newer within a short timeout.
  EXPECT_EQ(cam.nextFrame(5, 0.01, f).fault, cell::FaultKind::Timeout);
}

TEST_F(SimCameraTest, FramesShowTheTruePosesAtExposure) {
  SimCell sim = make(SimNoise(), 2);
  SimWorld& w = *sim.world;
  std::map<long, geom::Pose> T_w_dB;  // the world's true jaw pose at every step
  w.addObserver([&](const SimWorld& s) { T_w_dB[s.steps()] = s.T_w_d(1); });
  const geom::Pose T_w_dB0 = w.T_w_d(1);
  // Arm B moves while frames are taken.
  Eigen::VectorXd q = cell.armB().q_home;
  q[0] += 0.3;
  ASSERT_TRUE(sim.drivers.arm('B').commandJoints(q, 1.0).ok());
  auto& cam = static_cast<SimCamera&>(*sim.drivers.camera);
  cell::StereoFrame f;
  long seq = -1;
  for (int k = 0; k < 6; ++k) {
    ASSERT_TRUE(cam.nextFrame(seq, 1.0, f).ok());
    seq = f.sequence;
    const long step = std::lround(f.t_exposure / w.options().step);
    ASSERT_TRUE(T_w_dB.count(step) || step == 0);
    const geom::Pose expected = cell.camera.T_w_c.inverse() * (step ? T_w_dB[step] : T_w_dB0);
    const StereoFrame* truth_frame = cam.lastRender();
    ASSERT_NE(truth_frame, nullptr);
    const DriverTruth* d = nullptr;
    for (const auto& dt : truth_frame->left.drivers)
      if (dt.name == "B") d = &dt;
    ASSERT_NE(d, nullptr);
    EXPECT_LT(geom::poseError(d->T_c_d, expected).translation, 1e-9) << k;
    // And not the pose at arrival, one latency later, while the arm moves.
    if (k > 1) {
      EXPECT_GT(geom::poseError(d->T_c_d, cell.camera.T_w_c.inverse() * w.T_w_d(1)).translation, 1e-4);
    }
  }
}

TEST_F(SimCameraTest, LostFramesAndDropoutsAreReported) {
  SimNoise noise;
  noise.frame_drop_rate = 0.3;
  SimCell sim = make(noise, 3);
  cell::CameraDriver& cam = *sim.drivers.camera;
  cell::StereoFrame f;
  long seq = -1, received = 0, lost_reports = 0;
  while (sim.world->time() < 10.0) {
    const cell::Status s = cam.nextFrame(seq, 1.0, f);
    ASSERT_TRUE(s.ok() || s.fault == cell::FaultKind::LostFrame) << s.message;
    if (s.fault == cell::FaultKind::LostFrame) {
      ++lost_reports;
      EXPECT_GT(f.sequence - seq, 1);
    } else if (seq >= 0) {
      EXPECT_EQ(f.sequence - seq, 1);
    }
    seq = f.sequence;
    ++received;
  }
  // ~200 frames in 10 s, 30 % lost: 140 received (binomial sd ~6.5).
  EXPECT_NEAR(received, 140, 25);
  EXPECT_GT(lost_reports, 20);
  // A dropout: after the frames in flight, nothing arrives for its duration.
  auto& w = *sim.world;
  w.faults().camera_dropout = {w.time(), w.time() + 0.5};
  sim.drivers.clock->sleepUntil(w.time() + 0.1);
  const cell::Status in_flight = cam.nextFrame(seq, 0.0, f);
  if (in_flight.ok() || in_flight.fault == cell::FaultKind::LostFrame) seq = f.sequence;
  const cell::Status s = cam.nextFrame(seq, 0.3, f);
  EXPECT_EQ(s.fault, cell::FaultKind::Timeout);
}

TEST_F(SimCameraTest, OccludedMarkerIsCovered) {
  SimCell a = make(SimNoise::none(), 4), b = make(SimNoise::none(), 4);
  cell::StereoFrame fa, fb;
  ASSERT_TRUE(a.drivers.camera->nextFrame(-1, 1.0, fa).ok());
  const StereoFrame* truth_frame = static_cast<SimCamera&>(*a.drivers.camera).lastRender();
  const MarkerTruth* visible = nullptr;
  for (const auto& m : truth_frame->left.markers)
    if (m.visibility > 0.9 && (!visible || m.visibility > visible->visibility)) visible = &m;
  ASSERT_NE(visible, nullptr);
  b.world->faults().occlusions.push_back({{visible->id}, {0.0, 1.0}});
  ASSERT_TRUE(b.drivers.camera->nextFrame(-1, 1.0, fb).ok());
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : visible->corners) c += p / 4;
  const cv::Point px(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y())));
  EXPECT_EQ(fb.left.at<std::uint8_t>(px), 110);
  EXPECT_GT(cv::norm(fa.left, fb.left, cv::NORM_L1), 0.0);
  // Outside the marker's region the images are the same.
  EXPECT_EQ(fa.left.at<std::uint8_t>(5, 5), fb.left.at<std::uint8_t>(5, 5));
}

TEST_F(SimCameraTest, SameSeedSameImages) {
  SimCell a = make(SimNoise(), 5), b = make(SimNoise(), 5), c = make(SimNoise(), 6);
  cell::StereoFrame fa, fb, fc;
  ASSERT_TRUE(a.drivers.camera->nextFrame(-1, 1.0, fa).ok());
  ASSERT_TRUE(b.drivers.camera->nextFrame(-1, 1.0, fb).ok());
  ASSERT_TRUE(c.drivers.camera->nextFrame(-1, 1.0, fc).ok());
  EXPECT_EQ(cv::norm(fa.left, fb.left, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(fa.left, fc.left, cv::NORM_L1), 0.0);
}

}  // namespace
}  // namespace stentsew::sim
