#include "sim/thread_model.hpp"

#include <algorithm>

namespace stentsew::sim {

void ThreadModel::stitchThrough(const Eigen::Vector3d& entry, const Eigen::Vector3d& exit,
                                const Eigen::Vector3d& swage, bool entangled) {
  if (!anchor_) anchor_ = entry;
  if (pending_) anchor_ = pending_->exit;  // a stitch never pulled: it stays as it lies
  Pending p;
  p.entry = entry;
  p.exit = exit;
  p.entangled = entangled;
  const double path = (*anchor_ - entry).norm() + (entry - exit).norm() + (exit - swage).norm();
  p.length = options_.free_length;
  if (entangled)
    p.length = path + options_.entangled_fraction * std::max(0.0, options_.free_length - path);
  p.length = std::max(p.length, path);  // the thread is never created stretched
  pending_ = p;
  update(swage);
}

bool ThreadModel::update(const Eigen::Vector3d& swage) {
  tension_ = 0;
  force_.setZero();
  if (!anchor_) {
    path_ = 0;
    return false;
  }
  double L = options_.free_length;
  if (pending_) {
    path_ = (*anchor_ - pending_->entry).norm() + (pending_->entry - pending_->exit).norm() +
            (pending_->exit - swage).norm();
    contact_ = pending_->exit;
    L = pending_->length;
  } else {
    path_ = (*anchor_ - swage).norm();
    contact_ = *anchor_;
  }
  tension_ = options_.stiffness * std::max(0.0, path_ - L) / L;
  if (tension_ > 0) force_ = tension_ * (swage - contact_).normalized();
  bool became_tight = false;
  if (pending_) {
    if (tension_ >= options_.tight_tension && !pending_->reached) {
      pending_->reached = true;
      became_tight = !pending_->entangled;
    }
    if (pending_->reached && tension_ <= options_.release_tension) {
      anchor_ = pending_->exit;
      pending_.reset();
    }
  }
  return became_tight;
}

}  // namespace stentsew::sim
