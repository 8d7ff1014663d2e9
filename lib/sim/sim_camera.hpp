#pragma once
// cell::CameraDriver of the simulated stereo camera: images rendered (renderer.hpp) from the
// world's TRUE state at each exposure, delivered `camera_latency` later.
//
// Timing: frame k is exposed at t_k = k / rate (rate = the calibration's; the cell file's
// camera.rate when given) and arrives at t_k + latency; a frame is lost with probability
// frame_drop_rate (its own random stream) or when exposed during faults().camera_dropout.
// At its exposure the world's poses are latched (the mandrel on C's true flange, both
// drivers' jaws with their openings, the needle in its newest holder's jaws); the images
// are rendered when the frame is first fetched. A needle that is not held (dropped, left in
// the fabric) is not drawn. Markers listed in faults().occlusions during their window are
// covered by a grey blob over their projected corners (an occluder in front of them).
// nextFrame(): the newest arrived frame newer than `after_sequence`; while none has
// arrived the simulation advances (on the world's clock) up to `timeout`, then Timeout.
// A frame after a gap of lost frames is returned with status LostFrame (the frame itself
// is valid; the status says how many were lost).
// Image formation: renderer.hpp's NoiseModel with sigma = image_noise_sigma, blur =
// image_blur_sigma; the camera's true pose is the cell file's T_w_c (the world frame is
// defined by the camera; registration errors are on the arms).
#include <deque>
#include <memory>

#include "cell/camera_driver.hpp"
#include "sim/renderer.hpp"
#include "sim/sim_world.hpp"

namespace stentsew::sim {

struct SimCameraOptions {
  int supersample = 2;  // renderer samples per pixel and axis
  // Jittered samples (RenderOptions::jitter): a real sensor integrates each pixel's area,
  // so a static scene's edges carry no quantisation bias that averaging frames keeps.
  // Items at rest come from the renderer's static layer, sampled where the render that drew
  // it put the samples: their error is random along an edge (a line fit over 30 px moves
  // ~0.01 px), not the regular grid's shift of the whole edge by up to 1 / (2 supersample) px.
  bool jitter = true;
};

class SimCamera : public cell::CameraDriver {
 public:
  SimCamera(std::shared_ptr<SimWorld> world, vision::StereoCamera calibration,
            const SimCameraOptions& options = {});
  const vision::StereoCamera& calibration() const override { return calibration_; }
  cell::Status nextFrame(long after_sequence, double timeout, cell::StereoFrame& out) override;

  // The scene latched for a frame (for tests): the world's state at its exposure.
  struct Latched {
    long sequence = 0;
    double t_exposure = 0, t_arrival = 0;
    bool lost = false;
    std::uint64_t seed = 0;
    Scene scene;
  };
  const std::deque<Latched>& latched() const { return frames_; }
  // The ground truth of the last rendered frame (marker corners, poses), for tests.
  const StereoFrame* lastRender() const { return last_.get(); }

 private:
  void latch(const SimWorld& w);
  Scene scene(const SimWorld& w) const;

  std::shared_ptr<SimWorld> world_;
  vision::StereoCamera calibration_;
  StereoRenderer renderer_;
  geom::Pose T_w_c_;
  double period_ = 0.05, latency_ = 0.05;
  long next_sequence_ = 0;
  std::deque<Latched> frames_;  // the last few latched frames, oldest first
  std::unique_ptr<StereoFrame> last_;
  long last_sequence_ = -1;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);  // the world's observer checks it
};

}  // namespace stentsew::sim
