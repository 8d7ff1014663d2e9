#include "sim/sim_camera.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "sim/scene.hpp"

namespace stentsew::sim {
namespace {

RenderOptions renderOptions(const SimNoise& noise, const SimCameraOptions& options) {
  RenderOptions r;
  r.supersample = options.supersample;
  r.jitter = options.jitter;
  r.noise.sigma = noise.image_noise_sigma;
  r.noise.blur_sigma = noise.image_blur_sigma;
  return r;
}

void occlude(cv::Mat& image, const Frame& truth, const std::vector<int>& ids) {
  for (int id : ids) {
    const MarkerTruth* m = truth.marker(id);
    if (!m || m->visibility <= 0) continue;
    std::vector<cv::Point> poly;
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : m->corners) c += p / 4;
    for (const auto& p : m->corners) {
      const Eigen::Vector2d q = c + 1.15 * (p - c);  // a little beyond the marker's border
      poly.emplace_back(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
    }
    cv::fillConvexPoly(image, poly, cv::Scalar(110), cv::LINE_AA);
  }
}

}  // namespace

SimCamera::SimCamera(std::shared_ptr<SimWorld> world, vision::StereoCamera calibration,
                     const SimCameraOptions& options)
    : world_(std::move(world)),
      calibration_(std::move(calibration)),
      renderer_(calibration_, renderOptions(world_->noise(), options)),
      T_w_c_(world_->cell().camera.T_w_c) {
  const double rate = world_->cell().camera.rate > 0 ? world_->cell().camera.rate : calibration_.rate;
  period_ = 1.0 / rate;
  latency_ = world_->noise().camera_latency;
  latch(*world_);
  std::weak_ptr<bool> alive = alive_;
  world_->addObserver([this, alive](const SimWorld& w) {
    if (alive.lock()) latch(w);
  });
}

Scene SimCamera::scene(const SimWorld& w) const {
  Scene s;
  MandrelItem mandrel;
  const FabricModel& f = w.fabric();
  mandrel.radius = f.radius(f.length() / 2);
  mandrel.length = f.length();
  mandrel.fabric_begin = 0.0;
  mandrel.fabric_end = f.length();
  addMandrelOnFlange(s, w.cell(), T_w_c_.inverse() * w.T_w_ee(2), mandrel);
  for (int i = 0; i < 2; ++i) {
    std::optional<HeldNeedle> held;
    if (w.needleHolder() == i) held = HeldNeedle{w.options().needle, w.T_d_n(i)};
    addDriver(s, w.cell(), i, T_w_c_.inverse() * w.T_w_d(i), held, w.jawOpening(i));
    s.drivers.back().jaws = w.options().jaws;
    s.drivers.back().opening = w.jawOpening(i);
  }
  return s;
}

void SimCamera::latch(const SimWorld& w) {
  while (next_sequence_ * period_ <= w.time() + 1e-12) {
    Latched f;
    f.sequence = next_sequence_;
    f.t_exposure = next_sequence_ * period_;
    f.t_arrival = f.t_exposure + latency_;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    f.lost = u(world_->cameraRng()) < w.noise().frame_drop_rate ||
             w.faults().camera_dropout.active(f.t_exposure);
    f.seed = world_->cameraRng()();
    f.scene = scene(w);
    frames_.push_back(std::move(f));
    ++next_sequence_;
    // Keep the frames in flight and a few arrived ones.
    const std::size_t keep = static_cast<std::size_t>(std::ceil(latency_ / period_)) + 4;
    while (frames_.size() > keep) frames_.pop_front();
  }
}

cell::Status SimCamera::nextFrame(long after_sequence, double timeout, cell::StereoFrame& out) {
  SimWorld& w = *world_;
  const double deadline = w.time() + std::max(0.0, timeout);
  for (;;) {
    const Latched* best = nullptr;
    for (const auto& f : frames_)
      if (f.sequence > after_sequence && !f.lost && f.t_arrival <= w.time() + 1e-12) best = &f;
    if (best) {
      if (last_sequence_ != best->sequence || !last_) {
        last_ = std::make_unique<StereoFrame>(renderer_.render(best->scene, geom::Pose::Identity(), best->seed));
        last_sequence_ = best->sequence;
        for (const auto& o : w.faults().occlusions)
          if (o.window.active(best->t_exposure)) {
            occlude(last_->left.image, last_->left, o.marker_ids);
            occlude(last_->right.image, last_->right, o.marker_ids);
          }
      }
      out.t_exposure = best->t_exposure;
      out.sequence = best->sequence;
      out.left = last_->left.image.clone();
      out.right = last_->right.image.clone();
      long lost = 0;
      for (const auto& f : frames_)
        if (f.sequence > after_sequence && f.sequence < best->sequence && f.lost) ++lost;
      if (lost > 0)
        return cell::Status::failure(cell::FaultKind::LostFrame, "camera",
                                     std::to_string(lost) + " frame(s) lost before frame " +
                                         std::to_string(best->sequence));
      return cell::Status::success();
    }
    if (w.time() >= deadline - 1e-12)
      return cell::Status::failure(cell::FaultKind::Timeout, "camera",
                                   "no frame after " + std::to_string(after_sequence));
    // Advance to the next arrival (or the deadline).
    double next = deadline;
    for (const auto& f : frames_)
      if (f.sequence > after_sequence && !f.lost && f.t_arrival > w.time()) next = std::min(next, f.t_arrival);
    const double next_exposure_arrival = next_sequence_ * period_ + latency_;
    next = std::min(next, std::max(next_exposure_arrival, w.time() + w.options().step));
    w.advanceTo(std::min(next, deadline));
  }
}

}  // namespace stentsew::sim
