#pragma once
// The measured joint states of one arm over a short window, so that a camera frame exposed
// at t_exposure (and arriving a latency later) is paired with the configuration the arm had
// when the image was exposed. Units: s, rad.
#include <Eigen/Core>
#include <deque>
#include <optional>
#include <utility>

namespace stentsew::exec {

class ArmHistory {
 public:
  explicit ArmHistory(double keep = 1.0) : keep_(keep) {}
  // Precondition: t not older than the newest sample (older samples are ignored).
  void add(double t, const Eigen::VectorXd& q);
  // Linear interpolation between the samples around t; the nearest sample outside the
  // window; nullopt when empty.
  std::optional<Eigen::VectorXd> at(double t) const;
  bool empty() const { return samples_.empty(); }
  const Eigen::VectorXd& newest() const { return samples_.back().second; }
  void clear() { samples_.clear(); }

 private:
  double keep_;
  std::deque<std::pair<double, Eigen::VectorXd>> samples_;
};

}  // namespace stentsew::exec
