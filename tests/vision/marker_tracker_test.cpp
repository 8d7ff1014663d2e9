// MarkerTracker's behaviours on rendered frames (lib/sim renderer, default noise model):
// the forward-backward check under local image perturbations, loss and recovery under
// occlusion, re-detection after jumps (including a jump by exactly one face of the prism,
// where KLT alone would lock onto the neighbouring marker), and invalid input.
#include "vision/marker_tracker.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "vision/tracking_scenes.hpp"

namespace stentsew::vision {
namespace {

constexpr double kDeg = M_PI / 180;

double maxCornerError(const TrackedMarker& m, const sim::MarkerTruth& t) {
  double e = 0;
  for (int i = 0; i < 4; ++i) e = std::max(e, (m.observation.corners[i] - t.corners[i]).norm());
  return e;
}

// Only the mandrel adaptor, moving slowly enough that its front face stays in view.
std::vector<test::AdaptorMotion> mandrelOnly(double speed = 0.02, double rate = 5 * kDeg) {
  return {test::cellMotions(speed, rate).front()};
}

// Paints the marker's quad grown by `grow` px with a flat grey (an occluder of the face's
// colour): no texture left to track or detect.
void blankMarker(cv::Mat& image, const sim::MarkerTruth& t, double grow, int grey = 140) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : t.corners) c += p / 4;
  std::vector<cv::Point> poly;
  for (const auto& p : t.corners) {
    const Eigen::Vector2d q = p + grow * (p - c).normalized();
    poly.emplace_back(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
  }
  cv::fillConvexPoly(image, poly, cv::Scalar(grey), cv::LINE_AA);
}

class MarkerTrackerTest : public ::testing::Test {
 protected:
  CameraModel cam = test::cellCamera();
  sim::Renderer renderer{cam};
  sim::Frame render(const std::vector<test::AdaptorMotion>& m, double t, std::uint64_t seed) {
    return renderer.render(test::sceneAt(m, t), geom::Pose::Identity(), seed);
  }
};

// Mirroring the 15 x 15 neighbourhood of one corner in the current frame (a corner of the
// opposite handedness in its place): the forward and backward passes no longer agree, the
// FB check rejects that corner and only that one.
TEST_F(MarkerTrackerTest, ForwardBackwardCheckRejectsALocallyPerturbedCorner) {
  const auto motion = mandrelOnly();
  const sim::Frame f0 = render(motion, 0, 1);
  const int id = 0;  // the face towards the camera
  for (int trial = 0; trial < 8; ++trial) {
    sim::Frame f1 = render(motion, 0.05, 10 + trial);
    const sim::MarkerTruth& truth = *f1.marker(id);
    const int corner = trial % 4;
    const cv::Rect patch(static_cast<int>(truth.corners[corner].x()) - 7,
                         static_cast<int>(truth.corners[corner].y()) - 7, 15, 15);
    cv::Mat mirrored;
    cv::flip(f1.image(patch), mirrored, 1);
    mirrored.copyTo(f1.image(patch));
    for (int min_inliers : {4, 3}) {
      MarkerTrackerOptions opt;
      opt.min_inlier_corners = min_inliers;
      opt.redetect_every = 0;
      MarkerTracker tracker(test::cellBodies(), cam, opt);
      ASSERT_EQ(tracker.update(f0.image, 0).marker(id)->state, TrackState::Detected);
      const TrackerOutput o1 = tracker.update(f1.image, 0.05);
      const TrackedMarker& m = *o1.marker(id);
      EXPECT_GT(m.fb_errors[corner], opt.fb_threshold) << "trial " << trial;
      for (int i = 0; i < 4; ++i)
        if (i != corner) {
          EXPECT_LT(m.fb_errors[i], 0.05) << "trial " << trial;
        }
      EXPECT_EQ(m.fb_inliers, 3);
      if (min_inliers == 4) {
        // Lost by the FB check; or, when the region-of-interest re-detection finds the
        // damaged marker again, by the body pose its bad corner disagrees with.
        EXPECT_EQ(m.state, TrackState::Lost) << "trial " << trial;
        EXPECT_TRUE(m.reason == LostReason::ForwardBackward || m.reason == LostReason::PoseOutlier)
            << "trial " << trial << ": " << toString(m.reason);
      } else {
        // Three inliers suffice: the fourth corner from their affine map, then refined.
        EXPECT_EQ(m.state, TrackState::Tracked) << "trial " << trial << ": " << toString(m.reason);
        if (m.state == TrackState::Tracked) {
          EXPECT_LT(maxCornerError(m, truth), 1.0) << "trial " << trial;
        }
      }
    }
  }
}

// Other local perturbations of a corner (flat grey, random texture, a straight edge, of
// two sizes) do not always move the backward pass by more than tau, but they always stand
// out against the unperturbed corners' FB error, and the perturbed marker is never
// reported with a wrong corner: what the FB check lets through, the id check at the tracked
// corners or the rigid-body consistency rejects.
TEST_F(MarkerTrackerTest, PerturbedCornersAreNeverReportedWrong) {
  const auto motion = mandrelOnly();
  const sim::Frame f0 = render(motion, 0, 1);
  const int id = 0;
  int fb_rejections = 0, cases = 0;
  for (int kind = 0; kind < 3; ++kind)
    for (int half : {7, 12})
      for (int corner = 0; corner < 4; ++corner) {
        sim::Frame f1 = render(motion, 0.05, 20 + corner);
        const sim::MarkerTruth& truth = *f1.marker(id);
        const cv::Rect patch(static_cast<int>(truth.corners[corner].x()) - half,
                             static_cast<int>(truth.corners[corner].y()) - half, 2 * half + 1, 2 * half + 1);
        cv::Mat p = f1.image(patch);
        if (kind == 0) p.setTo(cv::Scalar(128));
        if (kind == 1) cv::RNG(corner + 10 * half).fill(p, cv::RNG::UNIFORM, 0, 256);
        if (kind == 2) {
          const double a = 0.7 + corner;
          for (int r = 0; r < p.rows; ++r)
            for (int c = 0; c < p.cols; ++c)
              p.at<uchar>(r, c) = (c - half) * std::cos(a) + (r - half) * std::sin(a) > 0 ? 200 : 40;
        }
        MarkerTrackerOptions opt;
        opt.redetect_every = 0;
        MarkerTracker tracker(test::cellBodies(), cam, opt);
        tracker.update(f0.image, 0);
        const TrackedMarker& m = *tracker.update(f1.image, 0.05).marker(id);
        ++cases;
        fb_rejections += m.reason == LostReason::ForwardBackward;
        double others = 0;
        for (int i = 0; i < 4; ++i)
          if (i != corner) others = std::max(others, m.fb_errors[i]);
        EXPECT_LT(others, 0.05);
        EXPECT_GT(m.fb_errors[corner], 2 * others) << kind << " " << half << " " << corner;
        if (m.state != TrackState::Lost) {
          // Only a re-detection of the marker can report it, and with the right corners.
          EXPECT_EQ(m.state, TrackState::Detected);
          EXPECT_LT(maxCornerError(m, truth), 1.0) << kind << " " << half << " " << corner;
        }
      }
  std::printf("FB check rejected %d of %d perturbed markers\n", fb_rejections, cases);
  EXPECT_GE(fb_rejections, cases / 4);
}

TEST_F(MarkerTrackerTest, UnperturbedCornersPassWithSmallForwardBackwardError) {
  const auto motion = mandrelOnly();
  MarkerTrackerOptions opt;
  opt.redetect_every = 0;
  MarkerTracker tracker(test::cellBodies(), cam, opt);
  int tracked = 0;
  for (int k = 0; k < 10; ++k) {
    const sim::Frame f = render(motion, k / 20.0, 40 + k);
    const TrackerOutput o = tracker.update(f.image, k / 20.0);
    for (const TrackedMarker& m : o.markers) {
      if (m.state != TrackState::Tracked) continue;
      ++tracked;
      EXPECT_EQ(m.fb_inliers, 4);
      EXPECT_LT(m.fb_max_error, 0.5);
      EXPECT_LT(maxCornerError(m, *f.marker(m.observation.id)), 0.5);
      EXPECT_EQ(m.frames_tracked, k);  // detected once at frame 0, tracked since
    }
  }
  EXPECT_GE(tracked, 9 * 2);  // at least the front face and one neighbour every frame
}

// A marker fully occluded for frames [15, 30): Lost throughout, then re-detected on
// reappearance (by the ROI around its predicted position: scheduled re-detection is off)
// and tracked again; the body's pose never fails meanwhile.
TEST_F(MarkerTrackerTest, OccludedMarkerIsLostAndRecoveredOnReappearance) {
  const auto motion = mandrelOnly();
  for (int redetect_every : {0, 10}) {
    MarkerTrackerOptions opt;
    opt.redetect_every = redetect_every;
    // Only the body in view (a body out of view makes frames full detections).
    MarkerTracker tracker({test::cellBodies().front()}, cam, opt);
    const int id = 0;
    int recovered_at = -1;
    for (int k = 0; k < 45; ++k) {
      sim::Frame f = render(motion, k / 20.0, 70 + k);
      const bool occluded = k >= 15 && k < 30;
      if (occluded) blankMarker(f.image, *f.marker(id), 6);
      const TrackerOutput o = tracker.update(f.image, k / 20.0);
      const TrackedMarker& m = *o.marker(id);
      const TrackedBody& b = *o.body("mandrel_adaptor");
      ASSERT_TRUE(b.pose.ok) << "frame " << k << ": " << b.reason;
      EXPECT_LT(geom::poseError(b.pose.T_c_b, f.bodies.front().T_c_body).translation, 1e-3) << k;
      if (occluded) {
        EXPECT_EQ(m.state, TrackState::Lost) << "frame " << k;
        EXPECT_NE(m.reason, LostReason::None);
        continue;
      }
      if (k < 15) {
        EXPECT_NE(m.state, TrackState::Lost) << "frame " << k;
        continue;
      }
      if (recovered_at < 0 && m.state != TrackState::Lost) {
        recovered_at = k;
        EXPECT_EQ(m.state, TrackState::Detected);
        if (redetect_every == 0) {
          EXPECT_FALSE(o.full_detection);
          EXPECT_GE(o.roi_detections, 1);
        }
      }
      if (recovered_at >= 0) {
        EXPECT_NE(m.state, TrackState::Lost) << "frame " << k;
        EXPECT_LT(maxCornerError(m, *f.marker(id)), 0.5) << "frame " << k;
        if (k > recovered_at && (redetect_every == 0 || k % redetect_every != 0)) {
          EXPECT_EQ(m.state, TrackState::Tracked) << "frame " << k;
        }
      }
    }
    EXPECT_EQ(recovered_at, 30) << "redetect_every " << redetect_every;
  }
}

// Jumps between two frames: far (beyond KLT's reach) and by exactly one face of the octagon
// (the image barely changes, KLT follows the neighbouring marker with a perfect FB check;
// only the id check at the tracked corners notices). Re-detection gives the right answer.
TEST_F(MarkerTrackerTest, FastJumpCausesRedetectionNotAWrongTrack) {
  const auto base = mandrelOnly(0.01, 2 * kDeg);
  const std::vector<geom::Pose> jumps = {
      geom::makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.04, 0.015, 0)),
      geom::makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.01, -0.05, 0.02)),
  };
  for (std::size_t j = 0; j < jumps.size() + 1; ++j) {
    std::vector<test::AdaptorMotion> after = base;
    if (j < jumps.size()) {
      after[0].T0 = jumps[j] * after[0].T0;
    } else {  // one face: rotate about the prism axis by 45 deg
      after[0].T0 = after[0].T0 * geom::makePose(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                                                 Eigen::Vector3d::Zero());
    }
    for (bool verify : {true, false}) {
      MarkerTrackerOptions opt;
      opt.redetect_every = 0;
      opt.verify_id = verify;
      MarkerTracker tracker(test::cellBodies(), cam, opt);
      for (int k = 0; k < 5; ++k) tracker.update(render(base, k / 20.0, 200 + k).image, k / 20.0);
      const sim::Frame f = render(after, 5 / 20.0, 205);
      const TrackerOutput o = tracker.update(f.image, 5 / 20.0);
      const TrackedBody& b = *o.body("mandrel_adaptor");
      double worst = 0;
      int reported = 0, detected = 0;
      for (const TrackedMarker& m : o.markers) {
        if (m.state == TrackState::Lost) continue;
        ++reported;
        detected += m.state == TrackState::Detected;
        worst = std::max(worst, maxCornerError(m, *f.marker(m.observation.id)));
      }
      if (verify || j < jumps.size()) {
        EXPECT_GE(reported, 2) << "jump " << j;
        EXPECT_EQ(detected, reported) << "jump " << j;
        EXPECT_TRUE(o.full_detection) << "jump " << j;
        EXPECT_LT(worst, 0.5) << "jump " << j;
        ASSERT_TRUE(b.pose.ok) << b.reason;
        const geom::PoseError e = geom::poseError(b.pose.T_c_b, f.bodies.front().T_c_body);
        EXPECT_LT(e.translation, 1e-3);
        EXPECT_LT(e.rotation, 1 * kDeg);
      } else {
        // Without the id check, the one-face jump is tracked as if nothing had happened:
        // every marker sits on its neighbour, 45 deg off. The check above is what prevents it.
        EXPECT_GT(worst, 10.0);
        ASSERT_TRUE(b.pose.ok);
        EXPECT_GT(geom::poseError(b.pose.T_c_b, f.bodies.front().T_c_body).rotation, 30 * kDeg);
      }
    }
  }
}

// Two drivers out of view for frames [0, 40), then in view: the whole image is searched
// every frame for the first lost_patience frames, then every lost_redetect_every frames
// only (the mandrel adaptor tracked meanwhile), and the drivers are found within
// lost_redetect_every frames of coming into view.
TEST_F(MarkerTrackerTest, BodyOutOfViewIsSearchedForEveryFewFrames) {
  const std::vector<test::AdaptorMotion> all = test::cellMotions(0.01, 3 * kDeg);
  const std::vector<test::AdaptorMotion> mandrel{all.front()};
  MarkerTrackerOptions opt;
  opt.redetect_every = 0;
  opt.lost_patience = 10;
  opt.lost_redetect_every = 4;
  MarkerTracker tracker(test::cellBodies(), cam, opt);
  int full_while_out = 0, found_at = -1;
  for (int k = 0; k < 50; ++k) {
    const bool in_view = k >= 40;
    const sim::Frame f = render(in_view ? all : mandrel, k / 20.0, 400 + k);
    const TrackerOutput o = tracker.update(f.image, k / 20.0);
    ASSERT_TRUE(o.body("mandrel_adaptor")->pose.ok) << "frame " << k;
    if (k < opt.lost_patience) {
      EXPECT_TRUE(o.full_detection) << "frame " << k;
    }
    if (!in_view) {
      EXPECT_EQ(o.body("driver_A")->state, TrackState::Lost);
      if (k >= opt.lost_patience) full_while_out += o.full_detection;
    } else if (found_at < 0 && o.body("driver_A")->state != TrackState::Lost &&
               o.body("driver_B")->state != TrackState::Lost) {
      found_at = k;
      EXPECT_TRUE(o.full_detection);
    }
  }
  EXPECT_EQ(full_while_out, (40 - opt.lost_patience + opt.lost_redetect_every - 1) / opt.lost_redetect_every);
  ASSERT_GE(found_at, 40);
  EXPECT_LT(found_at, 40 + opt.lost_redetect_every);
}

TEST_F(MarkerTrackerTest, ResetForgetsTracksAndStatesAreReported) {
  const auto motion = mandrelOnly();
  MarkerTracker tracker(test::cellBodies(), cam);
  const TrackerOutput o0 = tracker.update(render(motion, 0, 300).image, 0);
  EXPECT_TRUE(o0.full_detection);
  EXPECT_EQ(o0.body("mandrel_adaptor")->state, TrackState::Detected);
  // Drivers not in the scene: lost, with a reason, and their markers never seen.
  EXPECT_EQ(o0.body("driver_A")->state, TrackState::Lost);
  EXPECT_FALSE(o0.body("driver_A")->reason.empty());
  EXPECT_EQ(o0.marker(10)->state, TrackState::Lost);
  EXPECT_EQ(o0.marker(10)->reason, LostReason::NotSeen);
  const TrackerOutput o1 = tracker.update(render(motion, 0.05, 301).image, 0.05);
  EXPECT_EQ(o1.body("mandrel_adaptor")->state, TrackState::Tracked);
  EXPECT_EQ(o1.marker(0)->state, TrackState::Tracked);
  tracker.reset();
  const TrackerOutput o2 = tracker.update(render(motion, 0.1, 302).image, 0.1);
  EXPECT_TRUE(o2.full_detection);
  EXPECT_EQ(o2.marker(0)->state, TrackState::Detected);
  EXPECT_EQ(o2.frame_index, 0);
}

TEST_F(MarkerTrackerTest, InvalidInputIsRejected) {
  MarkerTracker tracker(test::cellBodies(), cam);
  EXPECT_THROW(tracker.update(cv::Mat(), 0), std::invalid_argument);
  EXPECT_THROW(tracker.update(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), 0), std::invalid_argument);
  EXPECT_THROW(tracker.update(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), 0), std::invalid_argument);
  std::vector<MarkerBody> twice = test::cellBodies();
  twice.push_back(twice.front());
  twice.back().name = "copy";
  EXPECT_THROW(MarkerTracker(twice, cam), std::invalid_argument);
  std::vector<MarkerBody> mixed = test::cellBodies();
  mixed[1].dictionary = "DICT_5X5_50";
  EXPECT_THROW(MarkerTracker(mixed, cam), std::invalid_argument);
  EXPECT_THROW(MarkerTracker({}, cam), std::invalid_argument);
  MarkerTrackerOptions bad;
  bad.window = 14;
  EXPECT_THROW(MarkerTracker(test::cellBodies(), cam, bad), std::invalid_argument);
  bad = {};
  bad.min_inlier_corners = 2;
  EXPECT_THROW(MarkerTracker(test::cellBodies(), cam, bad), std::invalid_argument);
  bad = {};
  bad.lost_redetect_every = -1;
  EXPECT_THROW(MarkerTracker(test::cellBodies(), cam, bad), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::vision
