// Needle detection on rendered images of the cell's driver A at the working distance
// (tests/support/needle_scenes.hpp), needle offsets drawn uniformly over the paper's whole
// search range, default noise model (sigma 2 grey levels, blur 0.7 px); the jaw pose given
// is the true one, except in MeasuredJawPose (from the driver adaptor's markers).
#include "vision/needle_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "cell/marker_bodies.hpp"
#include "support/needle_scenes.hpp"
#include "vision/marker_detector.hpp"
#include "vision/stereo.hpp"

namespace {

using namespace stentsew;

struct Errors {
  std::vector<double> tx, rx, ry, rz;  // mm, deg
  int found = 0, cases = 0;
  double min_objective = 1e9, min_ridge = 1e9;  // over the images with a needle
};

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

void print(const char* name, const std::vector<double>& v, const char* unit) {
  std::printf("  %s: median %.3f, p90 %.3f, worst %.3f %s\n", name, percentile(v, 0.5),
              percentile(v, 0.9), percentile(v, 1.0), unit);
}

void add(Errors& e, const vision::NeedleOffset& found, const vision::NeedleOffset& truth) {
  e.tx.push_back(1000 * std::abs(found.tx - truth.tx));
  e.rx.push_back(180 / M_PI * std::abs(found.rx - truth.rx));
  e.ry.push_back(180 / M_PI * std::abs(found.ry - truth.ry));
  e.rz.push_back(180 / M_PI * std::abs(found.rz - truth.rz));
}

void print(const Errors& e) {
  print("tx", e.tx, "mm");
  print("rx", e.rx, "deg");
  print("ry", e.ry, "deg");
  print("rz", e.rz, "deg");
}

Errors run(int cases, bool stereo, unsigned seed) {
  const vision::StereoCamera cam = test::cellStereoCamera();
  const sim::StereoRenderer renderer(cam);
  const vision::NeedleModel needle;
  const vision::JawModel jaws;
  std::mt19937 rng(seed);
  Errors e;
  for (int i = 0; i < cases; ++i) {
    const test::NeedleCase c = test::randomNeedleCase(rng, true, needle);
    const sim::StereoFrame f = renderer.render(c.scene, geom::Pose::Identity(), seed * 1000 + i);
    std::vector<vision::NeedleView> views{{f.left.image, cam.left, c.T_l_d}};
    if (stereo) views.push_back({f.right.image, cam.right, cam.T_l_r.inverse() * c.T_l_d});
    const vision::NeedleDetection r = vision::detectNeedle(views, needle, jaws);
    ++e.cases;
    if (r.status == vision::NeedleStatus::Found) ++e.found;
    EXPECT_TRUE(vision::NeedleSearchRange{}.contains(r.offset));
    EXPECT_LT(geom::poseError(r.T_d_n, vision::T_d_n(needle, r.offset)).rotation, 1e-9);
    add(e, r.offset, c.offset);
    e.min_objective = std::min(e.min_objective, r.objective);
    e.min_ridge = std::min(e.min_ridge, r.ridge_contrast);
  }
  std::printf("%s, %d images: found %d; lowest objective %.3f, lowest ridge contrast %.1f\n",
              stereo ? "stereo" : "mono", e.cases, e.found, e.min_objective, e.min_ridge);
  print(e);
  return e;
}

// The thresholds: tx <= 0.3 mm and rotations <= 2 deg (median).
TEST(NeedleDetector, StereoAccuracyOverTheWholeSearchRange) {
  const Errors e = run(48, true, 1);
  EXPECT_GE(e.found, e.cases * 9 / 10);
  EXPECT_LE(percentile(e.tx, 0.5), 0.3);
  EXPECT_LE(percentile(e.rx, 0.5), 2.0);
  EXPECT_LE(percentile(e.ry, 0.5), 2.0);
  EXPECT_LE(percentile(e.rz, 0.5), 2.0);
  EXPECT_LE(percentile(e.tx, 0.9), 1.0);
}

TEST(NeedleDetector, MonoAccuracyIsReported) {
  const Errors e = run(32, false, 2);
  EXPECT_GE(e.found, e.cases * 8 / 10);
  EXPECT_LE(percentile(e.tx, 0.5), 0.3);
  EXPECT_LE(percentile(e.rx, 0.5), 3.0);
  EXPECT_LE(percentile(e.ry, 0.5), 3.0);
  EXPECT_LE(percentile(e.rz, 0.5), 3.0);
}

// The centreline fit alone, from the truth perturbed by about the refinement's error (3 deg
// about each axis, 0.3 mm along the jaws): it converges to where it goes from the truth
// (its optimum on the image), which is closer to the truth than the start.
TEST(NeedleDetector, CentrelineFitConvergesFromAPerturbedStart) {
  const vision::StereoCamera cam = test::cellStereoCamera();
  const sim::StereoRenderer renderer(cam);
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> sign(0, 1);
  Errors start, fit, to_optimum;
  for (int i = 0; i < 24; ++i) {
    const test::NeedleCase c = test::randomNeedleCase(rng, true);
    const sim::StereoFrame f = renderer.render(c.scene, geom::Pose::Identity(), 700 + i);
    const std::vector<vision::NeedleView> views{
        {f.left.image, cam.left, c.T_l_d}, {f.right.image, cam.right, cam.T_l_r.inverse() * c.T_l_d}};
    const auto s = [&] { return sign(rng) ? 1.0 : -1.0; };
    const double deg = M_PI / 180;
    vision::NeedleOffset o{c.offset.tx + s() * 0.0003, c.offset.rx + s() * 3 * deg,
                           c.offset.ry + s() * 3 * deg, c.offset.rz + s() * 3 * deg};
    const vision::NeedleSearchRange range;
    o = {std::clamp(o.tx, -range.tx, range.tx), std::clamp(o.rx, -range.rx, range.rx),
         std::clamp(o.ry, -range.ry, range.ry), std::clamp(o.rz, -range.rz, range.rz)};
    add(start, o, c.offset);
    const vision::NeedleOffset from_start = vision::fitNeedleCentreline(views, {}, {}, o);
    add(fit, from_start, c.offset);
    add(to_optimum, from_start, vision::fitNeedleCentreline(views, {}, {}, c.offset));
  }
  std::printf("centreline fit from the perturbed truth, error:\n");
  print(fit);
  std::printf("... difference to the fit from the truth:\n");
  print(to_optimum);
  EXPECT_LE(percentile(to_optimum.tx, 0.5), 0.05);
  EXPECT_LE(percentile(to_optimum.rx, 0.5), 0.5);
  EXPECT_LE(percentile(to_optimum.ry, 0.5), 0.5);
  EXPECT_LE(percentile(to_optimum.rz, 0.5), 0.5);
  EXPECT_LT(percentile(fit.rx, 0.5), percentile(start.rx, 0.5));
  EXPECT_LT(percentile(fit.ry, 0.5), percentile(start.ry, 0.5));
  EXPECT_LT(percentile(fit.rz, 0.5), percentile(start.rz, 0.5));
}

// The jaw frame as the executor gets it: the driver adaptor's pose from its markers in both
// images (stereo rigid-body pose), T_c_d = T_c_adaptor * T_adaptor_d (cli/detect_cmd.cpp).
// The needle is found relative to the measured jaws, so the jaw pose's error enters the
// offset: its translation along the jaws' image direction as tx, across them through the
// rotations about the grip point (1 mm / 8 mm is 7 deg). Measured: the jaw error's median
// 0.14 mm (up to 1.8 mm with one marker seen) gives rotation medians of 1.2-2.3 deg, so the
// issue's 2 deg (met with the true jaws) is checked at 3 deg here.
TEST(NeedleDetector, MeasuredJawPose) {
  const vision::StereoCamera cam = test::cellStereoCamera();
  const sim::StereoRenderer renderer(cam);
  const cell::CellConfig& cellc = test::defaultCell();
  const std::vector<vision::MarkerBody> bodies = cell::markerBodies(cellc);
  const auto body = std::find_if(bodies.begin(), bodies.end(), [](const auto& b) { return b.name == "driver_A"; });
  ASSERT_NE(body, bodies.end());
  const geom::Pose T_a_d = cell::T_adaptor_d(cellc.needle_drivers[0]);
  const vision::MarkerDetector left(body->dictionary, {}, &cam.left), right(body->dictionary, {}, &cam.right);
  std::mt19937 rng(1);
  Errors e;
  std::vector<double> jaw_mm;
  int no_body = 0;
  for (int i = 0; i < 48; ++i) {
    const test::NeedleCase c = test::randomNeedleCase(rng, true);
    const sim::StereoFrame f = renderer.render(c.scene, geom::Pose::Identity(), 1000 + i);
    const vision::BodyPose p =
        vision::estimateBodyPoseStereo(*body, left.detect(f.left.image), right.detect(f.right.image), cam);
    if (!p.ok) {
      ++no_body;
      continue;
    }
    const geom::Pose T_l_d = p.T_c_b * T_a_d;
    jaw_mm.push_back(1000 * geom::poseError(T_l_d, c.T_l_d).translation);
    const vision::NeedleDetection r = vision::detectNeedle(
        {{f.left.image, cam.left, T_l_d}, {f.right.image, cam.right, cam.T_l_r.inverse() * T_l_d}}, {}, {});
    ++e.cases;
    if (r.status == vision::NeedleStatus::Found) ++e.found;
    add(e, r.offset, c.offset);
  }
  std::printf("measured jaws, %d images (%d without the adaptor's pose): found %d; jaw position error "
              "median %.3f, worst %.3f mm\n",
              e.cases, no_body, e.found, percentile(jaw_mm, 0.5), percentile(jaw_mm, 1.0));
  print(e);
  EXPECT_LE(no_body, 4);
  EXPECT_GE(e.found, e.cases * 9 / 10);
  EXPECT_LE(percentile(e.tx, 0.5), 0.3);
  EXPECT_LE(percentile(e.rx, 0.5), 3.0);
  EXPECT_LE(percentile(e.ry, 0.5), 3.0);
  EXPECT_LE(percentile(e.rz, 0.5), 3.0);
}

TEST(NeedleDetector, NoNeedleInTheJawsIsReported) {
  const vision::StereoCamera cam = test::cellStereoCamera();
  const sim::StereoRenderer renderer(cam);
  std::mt19937 rng(3);
  int reported = 0;
  const int cases = 24;
  double max_objective = 0, max_ridge = 0;
  for (int i = 0; i < cases; ++i) {
    const test::NeedleCase c = test::randomNeedleCase(rng, false);
    const sim::StereoFrame f = renderer.render(c.scene, geom::Pose::Identity(), 500 + i);
    const std::vector<vision::NeedleView> views{
        {f.left.image, cam.left, c.T_l_d}, {f.right.image, cam.right, cam.T_l_r.inverse() * c.T_l_d}};
    const vision::NeedleDetection r = vision::detectNeedle(views, {}, {});
    if (r.status == vision::NeedleStatus::NoNeedle) {
      ++reported;
      EXPECT_FALSE(r.message.empty());
    }
    max_objective = std::max(max_objective, r.objective);
    max_ridge = std::max(max_ridge, r.ridge_contrast);
  }
  std::printf("no needle, %d images: reported %d; highest objective %.3f (threshold %.3f), "
              "highest ridge contrast %.1f (threshold %.1f) grey levels\n",
              cases, reported, max_objective, vision::NeedleDetectorOptions{}.min_objective, max_ridge,
              vision::NeedleDetectorOptions{}.min_ridge_contrast);
  EXPECT_EQ(reported, cases);
}

TEST(NeedleDetector, ScoreIsHigherAtTheTruthThanFarOffIt) {
  const vision::StereoCamera cam = test::cellStereoCamera();
  const sim::Renderer renderer(cam.left);
  std::mt19937 rng(4);
  for (int i = 0; i < 6; ++i) {
    const test::NeedleCase c = test::randomNeedleCase(rng, true);
    const sim::Frame f = renderer.render(c.scene, geom::Pose::Identity(), i);
    const std::vector<vision::NeedleView> views{{f.image, cam.left, c.T_l_d}};
    vision::NeedleOffset far = c.offset;
    far.tx = c.offset.tx > 0 ? c.offset.tx - 0.004 : c.offset.tx + 0.004;
    EXPECT_GT(vision::needleScore(views, {}, {}, c.offset), vision::needleScore(views, {}, {}, far) + 0.1);
  }
}

TEST(NeedleDetector, RegionOfInterestCoversTheSearchEnvelopeAndOutOfViewIsReported) {
  const vision::StereoCamera cam = test::cellStereoCamera();
  std::mt19937 rng(5);
  const test::NeedleCase c = test::randomNeedleCase(rng, true);
  const vision::NeedleModel needle;
  const cv::Rect roi = vision::needleSearchRoi(cam.left, c.T_l_d, needle, {}, 4);
  ASSERT_GT(roi.area(), 0);
  // Random offsets in the range project inside it.
  std::uniform_real_distribution<double> u(-1, 1);
  const vision::NeedleSearchRange range;
  for (int i = 0; i < 200; ++i) {
    const vision::NeedleOffset o{range.tx * u(rng), range.rx * u(rng), range.ry * u(rng), range.rz * u(rng)};
    for (const Eigen::Vector3d& p : needle.arcPoints(10)) {
      const Eigen::Vector2d px = cam.left.project(c.T_l_d * vision::T_d_n(needle, o) * p);
      EXPECT_TRUE(roi.contains(cv::Point(static_cast<int>(px.x()), static_cast<int>(px.y()))));
    }
  }
  // Jaws behind the camera: not in view.
  geom::Pose behind = c.T_l_d;
  behind.translation().z() = -0.2;
  const cv::Mat img(480, 640, CV_8UC1, cv::Scalar(80));
  const vision::NeedleDetection r = vision::detectNeedle({{img, cam.left, behind}}, needle, {});
  EXPECT_EQ(r.status, vision::NeedleStatus::NotInView);
  EXPECT_FALSE(r.message.empty());
}

// A search box about an expected grip (NeedleSearchRange::centre): the result lies inside
// it, a box about the truth finds it about as well as the full range does (medians within
// 0.1 mm / 1 deg), and a box that excludes the truth cannot report it.
TEST(NeedleDetector, ANarrowBoxAboutAnExpectedGripSearchesOnlyThere) {
  const vision::StereoCamera cam = test::cellStereoCamera();
  const sim::StereoRenderer renderer(cam);
  const vision::NeedleModel needle;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  Errors inside, full;
  for (int i = 0; i < 16; ++i) {
    const test::NeedleCase c = test::randomNeedleCase(rng, true, needle);
    const sim::StereoFrame f = renderer.render(c.scene, geom::Pose::Identity(), 500 + i);
    const std::vector<vision::NeedleView> views{{f.left.image, cam.left, c.T_l_d},
                                                {f.right.image, cam.right, cam.T_l_r.inverse() * c.T_l_d}};
    vision::NeedleDetectorOptions o;
    o.range = {0.002, 12 * M_PI / 180, 12 * M_PI / 180, 12 * M_PI / 180, {}};
    // The expected grip: the truth off by up to 1 mm and 6 deg per axis.
    o.range.centre = {c.offset.tx + 0.001 * u(rng), c.offset.rx + 0.1 * u(rng), c.offset.ry + 0.1 * u(rng),
                      c.offset.rz + 0.1 * u(rng)};
    const vision::NeedleDetection r = vision::detectNeedle(views, needle, {}, o);
    EXPECT_TRUE(o.range.contains(r.offset)) << i;
    EXPECT_EQ(r.status, vision::NeedleStatus::Found) << i;
    add(inside, r.offset, c.offset);
    add(full, vision::detectNeedle(views, needle, {}).offset, c.offset);
    // A box whose ry interval lies 30 deg away from the truth.
    vision::NeedleDetectorOptions away = o;
    away.range.centre = c.offset;
    away.range.centre.ry += (c.offset.ry > 0 ? -1 : 1) * 30 * M_PI / 180;
    const vision::NeedleDetection w = vision::detectNeedle(views, needle, {}, away);
    EXPECT_TRUE(away.range.contains(w.offset)) << i;
    EXPECT_GT(std::abs(w.offset.ry - c.offset.ry), 17 * M_PI / 180) << i;
  }
  std::printf("a 2 mm / 12 deg box about the truth (off by <= 1 mm, 6 deg), %zu images:\n", inside.tx.size());
  print(inside);
  std::printf("the full range on the same images:\n");
  print(full);
  EXPECT_LE(percentile(inside.tx, 0.5), percentile(full.tx, 0.5) + 0.1);
  EXPECT_LE(percentile(inside.rx, 0.5), percentile(full.rx, 0.5) + 1.0);
  EXPECT_LE(percentile(inside.ry, 0.5), percentile(full.ry, 0.5) + 1.0);
  EXPECT_LE(percentile(inside.rz, 0.5), percentile(full.rz, 0.5) + 1.0);
}

TEST(NeedleDetector, BadInputIsRejected) {
  const vision::StereoCamera cam = test::cellStereoCamera();
  std::mt19937 rng(6);
  const test::NeedleCase c = test::randomNeedleCase(rng, true);
  EXPECT_THROW(vision::detectNeedle({}, {}, {}), std::invalid_argument);
  const cv::Mat small(240, 320, CV_8UC1, cv::Scalar(80));
  EXPECT_THROW(vision::detectNeedle({{small, cam.left, c.T_l_d}}, {}, {}), std::invalid_argument);
  EXPECT_THROW(vision::detectNeedle({{cv::Mat(), cam.left, c.T_l_d}}, {}, {}), std::invalid_argument);
  // A colour image is accepted (converted to grey) and gives the grey image's result.
  const sim::Frame f = sim::Renderer(cam.left).render(c.scene, geom::Pose::Identity(), 1);
  cv::Mat bgr;
  cv::cvtColor(f.image, bgr, cv::COLOR_GRAY2BGR);
  const vision::NeedleDetection a = vision::detectNeedle({{f.image, cam.left, c.T_l_d}}, {}, {});
  const vision::NeedleDetection b = vision::detectNeedle({{bgr, cam.left, c.T_l_d}}, {}, {});
  EXPECT_EQ(a.status, b.status);
  EXPECT_NEAR(a.offset.tx, b.offset.tx, 1e-9);
}

}  // namespace
