#include "vision/marker_detector.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <random>
#include <set>

#include "rendered_adaptors.hpp"

namespace stentsew::vision {
namespace {

using test::renderAdaptors;
using test::scoringOptions;

struct CornerStats {
  double sum2 = 0;
  int corners = 0, expected = 0, found = 0, false_ids = 0;
  double rmse() const { return std::sqrt(sum2 / std::max(1, corners)); }
};

// Detected markers against the renderer's truth: every marker fully visible and within
// 60 deg of frontal must be found; no id may be reported that is not (at least partly)
// visible; corner errors over everything reported.
CornerStats score(const MarkerDetector& det, const sim::Frame& frame) {
  CornerStats s;
  const auto obs = det.detect(frame.image);
  std::set<int> reported;
  for (const auto& o : obs) {
    reported.insert(o.id);
    const sim::MarkerTruth* t = frame.marker(o.id);
    if (!t || t->visibility <= 0) {
      ++s.false_ids;
      continue;
    }
    for (int k = 0; k < 4; ++k) s.sum2 += (o.corners[k] - t->corners[k]).squaredNorm();
    s.corners += 4;
  }
  for (const auto& t : frame.markers)
    if (t.fullyVisible() && test::viewAngle(t.T_c_marker) < 60 * M_PI / 180) {
      ++s.expected;
      s.found += reported.count(t.id);
    }
  return s;
}

void accumulate(CornerStats& a, const CornerStats& b) {
  a.sum2 += b.sum2;
  a.corners += b.corners;
  a.expected += b.expected;
  a.found += b.found;
  a.false_ids += b.false_ids;
}

TEST(MarkerDetector, RenderedCornersWithinATenthOfAPixel) {
  const auto cases = renderAdaptors(40, 21, scoringOptions());
  const auto& cam = test::defaultStereo().left;
  std::map<CornerRefinement, CornerStats> stats;
  for (CornerRefinement r : {CornerRefinement::None, CornerRefinement::Subpix, CornerRefinement::EdgeLines}) {
    MarkerDetectorOptions o;
    o.refinement = r;
    const MarkerDetector det("DICT_4X4_50", o, &cam);
    for (const auto& c : cases) accumulate(stats[r], score(det, c.frames.left));
  }
  const CornerStats& ours = stats[CornerRefinement::EdgeLines];
  std::cout << "corner RMSE (px): aruco " << stats[CornerRefinement::None].rmse() << ", aruco + cornerSubPix "
            << stats[CornerRefinement::Subpix].rmse() << ", edge lines " << ours.rmse() << " over "
            << ours.corners << " corners\n";
  EXPECT_GT(ours.expected, 60);
  EXPECT_EQ(ours.found, ours.expected);
  EXPECT_EQ(ours.false_ids, 0);
  EXPECT_LE(ours.rmse(), 0.1);
  // The refinement is what makes it sub-pixel.
  EXPECT_LT(ours.rmse(), 0.5 * stats[CornerRefinement::None].rmse());
  EXPECT_LT(ours.rmse(), 0.5 * stats[CornerRefinement::Subpix].rmse());
}

// Straight edges are fitted in undistorted coordinates, so strong lens distortion does
// not bend the fit.
TEST(MarkerDetector, RenderedCornersUnderLensDistortion) {
  vision::StereoCamera stereo = test::defaultStereo();
  for (auto* c : {&stereo.left, &stereo.right}) {
    c->distortion = Eigen::VectorXd(5);
    c->distortion << -0.15, 0.06, 0.0008, -0.0006, -0.01;
  }
  sim::RenderOptions ro = scoringOptions();
  ro.supersample = 6;  // resampling through the distortion is slow; curved edges average out
  const sim::Renderer renderer(stereo.left, ro);
  std::mt19937_64 rng(5);
  const auto& cellc = test::defaultCell();
  const MarkerDetector det("DICT_4X4_50", {}, &stereo.left);
  CornerStats s;
  for (int i = 0; i < 10; ++i) {
    sim::Scene scene;
    geom::Pose T = test::randomAdaptorPose(rng, test::workingDistance());
    T.translation().head<2>() *= 2.2;  // towards the image corners, where distortion is strong
    scene.adaptors.push_back(sim::adaptorItem(cellc.mandrel_adaptor, "mandrel_adaptor", T));
    accumulate(s, score(det, renderer.render(scene, geom::Pose::Identity(), 100 + i)));
  }
  EXPECT_GT(s.expected, 10);
  EXPECT_EQ(s.found, s.expected);
  EXPECT_EQ(s.false_ids, 0);
  // ~0.11 px measured (6 x 6 supersampling); 0.09 without distortion at the same sampling.
  EXPECT_LE(s.rmse(), 0.12);
}

// Harder imaging (2.5 x the noise, 1.7 x the blur, uneven light): still found, still well
// below a pixel (the thresholds of issue 5 are for the default noise model).
TEST(MarkerDetector, RenderedCornersUnderWorseImaging) {
  sim::RenderOptions o = scoringOptions();
  o.noise.sigma = 5;
  o.noise.blur_sigma = 1.2;
  o.noise.gradient = {0.3, -0.2};
  o.noise.vignetting = 0.3;
  o.noise.gain = 0.8;
  const auto cases = renderAdaptors(16, 22, o);
  const MarkerDetector det("DICT_4X4_50", {}, &test::defaultStereo().left);
  CornerStats s;
  for (const auto& c : cases) accumulate(s, score(det, c.frames.left));
  EXPECT_EQ(s.found, s.expected);
  EXPECT_EQ(s.false_ids, 0);
  EXPECT_LE(s.rmse(), 0.3);
}

// The tracker's use: corners moved by KLT (about a pixel off) are pulled back onto the edges.
TEST(MarkerDetector, RefineCornersFromPerturbedStart) {
  const auto cases = renderAdaptors(12, 23, scoringOptions());
  const MarkerDetector det("DICT_4X4_50", {}, &test::defaultStereo().left);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  double sum2 = 0, before2 = 0;
  int n = 0;
  for (const auto& c : cases)
    for (const auto& t : c.frames.left.markers) {
      if (!t.fullyVisible() || test::viewAngle(t.T_c_marker) > 60 * M_PI / 180) continue;
      MarkerObservation m{t.id, t.corners};
      for (auto& p : m.corners) p += Eigen::Vector2d(u(rng), u(rng));
      const MarkerObservation start = m;
      ASSERT_TRUE(det.refineMarker(c.frames.left.image, m)) << "marker " << t.id;
      for (int k = 0; k < 4; ++k) {
        sum2 += (m.corners[k] - t.corners[k]).squaredNorm();
        before2 += (start.corners[k] - t.corners[k]).squaredNorm();
      }
      n += 4;
    }
  ASSERT_GT(n, 40);
  EXPECT_LE(std::sqrt(sum2 / n), 0.1);
  EXPECT_GT(std::sqrt(before2 / n), 0.4);
}

TEST(MarkerDetector, Dictionaries) {
  EXPECT_EQ(arucoDictionaryId("DICT_4X4_50"), cv::aruco::DICT_4X4_50);
  EXPECT_EQ(arucoDictionaryId("DICT_APRILTAG_36h11"), cv::aruco::DICT_APRILTAG_36h11);
  EXPECT_EQ(arucoDictionaryId("DICT_4X4_51"), -1);
  EXPECT_THROW(MarkerDetector("DICT_NOPE"), std::invalid_argument);
  // A blank image has no markers; a colour image is refused (callers convert it).
  const MarkerDetector det("DICT_4X4_50");
  EXPECT_TRUE(det.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128))).empty());
  EXPECT_THROW(det.detect(cv::Mat(480, 640, CV_8UC3)), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::vision
