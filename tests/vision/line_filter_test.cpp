// The line filter on synthetic lines and edges with known geometry.
#include "vision/line_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using namespace stentsew::vision;

// A straight Gaussian-profile line (std s px, amplitude a grey levels, over `base`) through
// (cx, cy) at angle theta, plus seeded noise; or a blurred step edge when `edge`.
cv::Mat synthetic(double cx, double cy, double theta, double s, double a, bool edge,
                  double noise, unsigned seed, double base = 80) {
  cv::Mat img(160, 160, CV_32F);
  const double nx = -std::sin(theta), ny = std::cos(theta);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double d = (x - cx) * nx + (y - cy) * ny;
      img.at<float>(y, x) = static_cast<float>(
          base + (edge ? a * 0.5 * (1 + std::erf(d / (s * std::sqrt(2.0)))) : a * std::exp(-d * d / (2 * s * s))));
    }
  cv::Mat n(img.size(), CV_32F);
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, 0, noise);
  img += n;
  cv::Mat out;
  img.convertTo(out, CV_8U);
  return out;
}

double bilinear(const cv::Mat& m, double x, double y) {
  const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
  const double fx = x - ix, fy = y - iy;
  return (1 - fy) * ((1 - fx) * m.at<float>(iy, ix) + fx * m.at<float>(iy, ix + 1)) +
         fy * ((1 - fx) * m.at<float>(iy + 1, ix) + fx * m.at<float>(iy + 1, ix + 1));
}

TEST(LineFilter, PeaksOnTheLineCentreAtSubPixelOffsetsAndAngles) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  const cv::Rect roi(30, 30, 100, 100);
  for (int trial = 0; trial < 12; ++trial) {
    const double theta = M_PI * u(rng), cx = 80 + u(rng), cy = 80 + u(rng);
    const cv::Mat img = synthetic(cx, cy, theta, 0.8, 50, false, 2, trial);
    const cv::Mat r = lineFilter(img, roi);
    const double nx = -std::sin(theta), ny = std::cos(theta), tx = std::cos(theta), ty = std::sin(theta);
    for (double t = -30; t <= 30; t += 10) {
      // Response profile across the line: its centroid lies within 0.25 px of the centre.
      double sum = 0, moment = 0, best = 0;
      for (double d = -2.5; d <= 2.5; d += 0.05) {
        const double v = bilinear(r, cx + t * tx + d * nx - roi.x, cy + t * ty + d * ny - roi.y);
        sum += v;
        moment += v * d;
        best = std::max(best, v);
      }
      EXPECT_GT(best, 0.5);
      EXPECT_LT(std::abs(moment / sum), 0.25) << "trial " << trial << " t " << t;
      // Far from the line there is (almost) no response.
      EXPECT_LT(bilinear(r, cx + t * tx + 8 * nx - roi.x, cy + t * ty + 8 * ny - roi.y), 0.1);
    }
  }
}

// On the centre of a bright line the bright filter responds and the dark one does not
// (its response sits on the line's flanks, where the curvature is positive), and vice versa.
TEST(LineFilter, PolaritySelectsBrightOrDarkRidges) {
  const cv::Rect roi(40, 40, 80, 80);
  const cv::Mat bright = synthetic(80, 80, 0.3, 0.8, 50, false, 1, 1);
  const cv::Mat dark = synthetic(80, 80, 0.3, 0.8, -50, false, 1, 1, 150);
  LineFilterOptions b, d, both;
  d.polarity = RidgePolarity::Dark;
  both.polarity = RidgePolarity::Both;
  const auto centre = [&](const cv::Mat& img, const LineFilterOptions& o) {
    const cv::Mat r = lineFilter(img, roi, o);
    double s = 0;
    for (int t = -20; t <= 20; ++t) s += bilinear(r, 40 + t * std::cos(0.3), 40 + t * std::sin(0.3));
    return s / 41;
  };
  EXPECT_GT(centre(bright, b), 0.8);
  EXPECT_LT(centre(bright, d), 0.05);
  EXPECT_GT(centre(dark, d), 0.8);
  EXPECT_LT(centre(dark, b), 0.05);
  EXPECT_GT(centre(dark, both), 0.8);
  EXPECT_GT(centre(bright, both), 0.8);
}

// Next to a step edge plain Frangi responds like to a line; the edge suppression removes
// most of it and keeps the line's response.
TEST(LineFilter, EdgeSuppressionRemovesStepEdgeResponses) {
  const cv::Rect roi(40, 40, 80, 80);
  const cv::Mat edge = synthetic(80, 80, 0.7, 0.9, 60, true, 1, 2);
  const cv::Mat line = synthetic(80, 80, 0.7, 0.8, 50, false, 1, 2);
  LineFilterOptions plain, suppressed;
  plain.edge_suppression = 0;
  const cv::Mat ep = lineFilter(edge, roi, plain), es = lineFilter(edge, roi, suppressed);
  const cv::Mat lp = lineFilter(line, roi, plain), ls = lineFilter(line, roi, suppressed);
  double e_plain, e_supp, l_plain, l_supp;
  cv::minMaxLoc(ep, nullptr, &e_plain);
  cv::minMaxLoc(es, nullptr, &e_supp);
  cv::minMaxLoc(lp, nullptr, &l_plain);
  cv::minMaxLoc(ls, nullptr, &l_supp);
  std::printf("edge: max %.2f -> %.2f, sum %.0f -> %.0f; line: max %.2f -> %.2f\n", e_plain,
              e_supp, cv::sum(ep)[0], cv::sum(es)[0], l_plain, l_supp);
  EXPECT_GT(e_plain, 0.5);
  EXPECT_LT(e_supp, 0.75 * e_plain);
  EXPECT_LT(cv::sum(es)[0], 0.5 * cv::sum(ep)[0]);
  EXPECT_GT(l_supp, 0.8 * l_plain);
  EXPECT_GT(cv::sum(ls)[0], 0.4 * cv::sum(lp)[0]);  // its broad flanks are suppressed too
}

TEST(LineFilter, RegionOfInterestEqualsTheCropOfTheWholeImage) {
  const cv::Mat img = synthetic(70, 90, 1.1, 0.8, 50, false, 3, 4);
  const cv::Rect all(0, 0, img.cols, img.rows), roi(50, 60, 40, 30);
  const cv::Mat whole = lineFilter(img, all), part = lineFilter(img, roi);
  EXPECT_LT(cv::norm(whole(roi), part, cv::NORM_INF), 1e-5);
  // Colour input gives the grey result.
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{img, img, img}, bgr);
  EXPECT_LT(cv::norm(lineFilter(bgr, roi), part, cv::NORM_INF), 1e-5);
}

TEST(LineFilter, BadInputIsRejected) {
  const cv::Mat img(50, 50, CV_8UC1, cv::Scalar(10));
  EXPECT_THROW(lineFilter(cv::Mat(), cv::Rect(0, 0, 1, 1)), std::invalid_argument);
  EXPECT_THROW(lineFilter(img, cv::Rect(40, 40, 20, 20)), std::invalid_argument);
  EXPECT_THROW(lineFilter(img, cv::Rect(0, 0, 0, 5)), std::invalid_argument);
  EXPECT_THROW(lineFilter(cv::Mat(50, 50, CV_16UC1), cv::Rect(0, 0, 5, 5)), std::invalid_argument);
  LineFilterOptions none;
  none.scales.clear();
  EXPECT_THROW(lineFilter(img, cv::Rect(0, 0, 5, 5), none), std::invalid_argument);
}

}  // namespace
