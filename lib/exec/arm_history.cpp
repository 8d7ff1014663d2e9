#include "exec/arm_history.hpp"

#include <algorithm>

namespace stentsew::exec {

void ArmHistory::add(double t, const Eigen::VectorXd& q) {
  if (!samples_.empty() && t < samples_.back().first) return;
  if (!samples_.empty() && t == samples_.back().first) {
    samples_.back().second = q;
    return;
  }
  samples_.emplace_back(t, q);
  while (samples_.size() > 2 && samples_.front().first < t - keep_) samples_.pop_front();
}

std::optional<Eigen::VectorXd> ArmHistory::at(double t) const {
  if (samples_.empty()) return std::nullopt;
  if (t <= samples_.front().first) return samples_.front().second;
  if (t >= samples_.back().first) return samples_.back().second;
  const auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                                   [](const auto& s, double v) { return s.first < v; });
  const auto& [t1, q1] = *it;
  const auto& [t0, q0] = *(it - 1);
  const double s = (t - t0) / (t1 - t0);
  return Eigen::VectorXd((1 - s) * q0 + s * q1);
}

}  // namespace stentsew::exec
