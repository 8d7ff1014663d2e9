#include "program/needle_circle.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace stentsew::program {

double lowestArcHeight(const vision::NeedleModel& needle, const geom::Pose& T_s0_n, int samples) {
  double h = INFINITY;
  for (const Eigen::Vector3d& p : needle.arcPoints(samples)) h = std::min(h, (T_s0_n * p).z());
  return h;
}

NeedleCircleResult constrainToNeedleCircle(const vision::NeedleModel& needle, std::vector<geom::Pose>& p1_s0_n,
                                           std::vector<geom::Pose>& p2_s0_dB, std::vector<geom::Pose>& p3_s0_n,
                                           const NeedleCircleOptions& opt) {
  if (p1_s0_n.empty() || p2_s0_dB.empty() || p3_s0_n.empty())
    throw std::invalid_argument("constrainToNeedleCircle: P1, P2 and P3 need at least one pose each");
  if (!(opt.blend_height > 0) || opt.arc_samples < 2)
    throw std::invalid_argument(fmt::format("constrainToNeedleCircle: blend_height {} m, arc_samples {}",
                                            opt.blend_height, opt.arc_samples));
  const geom::Pose grip_B = p2_s0_dB.front().inverse() * p1_s0_n.back();

  // The needle over the three primitives, in order.
  std::vector<geom::Pose> S;
  S.reserve(p1_s0_n.size() + p2_s0_dB.size() + p3_s0_n.size());
  S.insert(S.end(), p1_s0_n.begin(), p1_s0_n.end());
  for (const geom::Pose& T : p2_s0_dB) S.push_back(T * grip_B);
  S.insert(S.end(), p3_s0_n.begin(), p3_s0_n.end());
  const int n = static_cast<int>(S.size());

  NeedleCircleResult res;
  std::vector<double> w(n);
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero(), centre_sum = Eigen::Vector3d::Zero();
  int first = -1, last = -1;
  for (int k = 0; k < n; ++k) {
    const double h = lowestArcHeight(needle, S[k], opt.arc_samples);
    w[k] = std::clamp((opt.blend_height - h) / opt.blend_height, 0.0, 1.0);
    if (h < 0) {
      axis_sum += S[k].linear().col(2);
      centre_sum += S[k].translation();
      ++res.poses_in_fabric;
    }
    if (w[k] > 0) {
      if (first < 0) first = k;
      last = k;
    }
  }
  if (res.poses_in_fabric == 0) {
    res.message = "the needle never enters the fabric (z_s0 < 0) in P1-P3: left as learned";
    return res;
  }
  const Eigen::Vector3d a = axis_sum.normalized();
  const Eigen::Vector3d c = centre_sum / res.poses_in_fabric;
  const Eigen::Matrix3d E = geom::frameFromZX(a, S[first].linear().col(0));
  const Eigen::Vector3d e1 = E.col(0), e2 = E.col(1);

  // Each pose's turn about a, unwrapped, non-decreasing from the first blended pose on.
  double phi_prev = 0, phi_max = -INFINITY;
  for (int k = first; k <= last; ++k) {
    const Eigen::Vector3d x = S[k].linear().col(0);
    double phi = std::atan2(x.dot(e2), x.dot(e1));
    if (k > first) phi = phi_prev + std::remainder(phi - phi_prev, 2 * M_PI);
    phi_prev = phi;
    phi_max = std::max(phi_max, phi);
    if (w[k] <= 0) continue;
    Eigen::Matrix3d R;
    R.col(0) = std::cos(phi_max) * e1 + std::sin(phi_max) * e2;
    R.col(1) = -std::sin(phi_max) * e1 + std::cos(phi_max) * e2;
    R.col(2) = a;
    const geom::Pose T_new = geom::interpolate(S[k], geom::makePose(R, c), w[k]);
    const geom::PoseError d = geom::poseError(S[k], T_new);
    res.max_shift = std::max(res.max_shift, d.translation);
    res.max_turn = std::max(res.max_turn, d.rotation);
    ++res.poses_changed;
    S[k] = T_new;
  }

  const std::size_t n1 = p1_s0_n.size(), n2 = p2_s0_dB.size();
  for (std::size_t k = 0; k < n1; ++k) p1_s0_n[k] = S[k];
  const geom::Pose grip_B_inv = grip_B.inverse();
  for (std::size_t k = 0; k < n2; ++k) p2_s0_dB[k] = S[n1 + k] * grip_B_inv;
  for (std::size_t k = 0; k < p3_s0_n.size(); ++k) p3_s0_n[k] = S[n1 + n2 + k];
  res.status = NeedleCircleResult::Status::Constrained;
  res.centre_s0 = c;
  res.axis_s0 = a;
  res.message = fmt::format("{} of {} needle poses in the fabric; {} moved onto the circle (centre {:.3f} {:.3f} {:.3f} mm, "
                            "at most {:.3f} mm, {:.2f} deg)",
                            res.poses_in_fabric, n, res.poses_changed, 1e3 * c.x(), 1e3 * c.y(), 1e3 * c.z(),
                            1e3 * res.max_shift, res.max_turn * 180 / M_PI);
  return res;
}

}  // namespace stentsew::program
