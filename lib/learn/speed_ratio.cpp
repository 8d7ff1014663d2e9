#include "learn/speed_ratio.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace stentsew::learn {
namespace {

void checkThresholds(const char* name, double low, double high) {
  if (!std::isfinite(low) || !std::isfinite(high) || low < 0 || low > high)
    throw std::invalid_argument(
        fmt::format("speed ratio: {} thresholds need 0 <= low <= high (low {}, high {})", name,
                    low, high));
}

}  // namespace

double speedRatio(double translation_spread, double rotation_spread_deg,
                  const SpeedRatioOptions& o) {
  if (!std::isfinite(translation_spread) || translation_spread < 0 ||
      !std::isfinite(rotation_spread_deg) || rotation_spread_deg < 0)
    throw std::invalid_argument(fmt::format(
        "speed ratio: spreads must be finite and >= 0 (translation {} m, rotation {} deg)",
        translation_spread, rotation_spread_deg));
  checkThresholds("translation", o.translation_low, o.translation_high);
  checkThresholds("rotation", o.rotation_low_deg, o.rotation_high_deg);
  for (double r : {o.slow, o.medium, o.fast})
    if (!std::isfinite(r) || r <= 0)
      throw std::invalid_argument(fmt::format("speed ratio: ratio {} is not positive", r));

  if (translation_spread > o.translation_high || rotation_spread_deg > o.rotation_high_deg)
    return o.fast;
  if (translation_spread >= o.translation_low || rotation_spread_deg >= o.rotation_low_deg)
    return o.medium;
  return o.slow;
}

PoseSpread poseSpread(const Eigen::MatrixXd& C) {
  if (C.rows() < 6 || C.cols() < 6 || !C.topLeftCorner(6, 6).allFinite())
    throw std::invalid_argument(fmt::format(
        "pose spread: need a finite covariance of at least 6 x 6, got {} x {}", C.rows(), C.cols()));
  const double tp = C.block(0, 0, 3, 3).trace(), tr = C.block(3, 3, 3, 3).trace();
  if (tp < 0 || tr < 0)
    throw std::invalid_argument("pose spread: covariance has a negative trace");
  return {std::sqrt(tp), std::sqrt(tr) * 180.0 / M_PI};
}

}  // namespace stentsew::learn
