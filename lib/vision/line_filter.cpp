#include "vision/line_filter.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace stentsew::vision {

cv::Mat lineFilter(const cv::Mat& image, const cv::Rect& roi, const LineFilterOptions& options) {
  if (image.empty()) throw std::invalid_argument("lineFilter: empty image");
  if (options.scales.empty()) throw std::invalid_argument("lineFilter: no scales");
  if (roi.width <= 0 || roi.height <= 0 || (roi & cv::Rect(0, 0, image.cols, image.rows)) != roi)
    throw std::invalid_argument("lineFilter: region of interest outside the image");
  cv::Mat grey;
  if (image.type() == CV_8UC3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else if (image.type() == CV_8UC1 || image.type() == CV_32FC1)
    grey = image;
  else
    throw std::invalid_argument("lineFilter: image must be 8-bit grey, 8-bit BGR or float grey");

  // The ROI with a border wide enough for the largest scale's kernel.
  const double smax = *std::max_element(options.scales.begin(), options.scales.end());
  const int border = static_cast<int>(std::ceil(3 * smax)) + 2;
  cv::Mat padded;
  {
    const cv::Rect outer(roi.x - border, roi.y - border, roi.width + 2 * border, roi.height + 2 * border);
    const cv::Rect inside = outer & cv::Rect(0, 0, grey.cols, grey.rows);
    cv::Mat part;
    grey(inside).convertTo(part, CV_32F);
    cv::copyMakeBorder(part, padded, inside.y - outer.y, outer.br().y - inside.br().y,
                       inside.x - outer.x, outer.br().x - inside.br().x, cv::BORDER_REPLICATE);
  }
  cv::Mat response = cv::Mat::zeros(roi.size(), CV_32F);
  const double inv2b2 = 1 / (2 * options.beta * options.beta), inv2c2 = 1 / (2 * options.c * options.c);
  const float gamma = static_cast<float>(options.edge_suppression);
  cv::Mat g;
  for (const double sigma : options.scales) {
    cv::GaussianBlur(padded, g, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
    const float s2 = static_cast<float>(sigma * sigma), sg = static_cast<float>(sigma);
    for (int y = 0; y < roi.height; ++y) {
      const float* up = g.ptr<float>(y + border - 1) + border;
      const float* mid = g.ptr<float>(y + border) + border;
      const float* dn = g.ptr<float>(y + border + 1) + border;
      float* out = response.ptr<float>(y);
      for (int x = 0; x < roi.width; ++x) {
        const float dxx = s2 * (mid[x + 1] - 2 * mid[x] + mid[x - 1]);
        const float dyy = s2 * (dn[x] - 2 * mid[x] + up[x]);
        const float dxy = s2 * 0.25f * (dn[x + 1] - dn[x - 1] - up[x + 1] + up[x - 1]);
        const float m = 0.5f * (dxx + dyy);
        const float d = std::sqrt(0.25f * (dxx - dyy) * (dxx - dyy) + dxy * dxy);
        float l1 = m - d, l2 = m + d;
        if (std::abs(l1) > std::abs(l2)) std::swap(l1, l2);
        if (options.polarity == RidgePolarity::Bright && l2 >= 0) continue;
        if (options.polarity == RidgePolarity::Dark && l2 <= 0) continue;
        if (l2 == 0) continue;
        const float rb = l1 / l2, s = l1 * l1 + l2 * l2;
        float v = static_cast<float>(std::exp(-rb * rb * inv2b2) * (1 - std::exp(-s * inv2c2)));
        if (gamma > 0) {
          const float gx = 0.5f * sg * (mid[x + 1] - mid[x - 1]), gy = 0.5f * sg * (dn[x] - up[x]);
          const float gl = gamma * l2;
          v *= std::exp(-(gx * gx + gy * gy) / (2 * gl * gl));
        }
        out[x] = std::max(out[x], v);
      }
    }
  }
  return response;
}

}  // namespace stentsew::vision
