#pragma once
// The stereo camera: timestamped frame pairs. `t_exposure` is when the images were
// exposed (on the cell clock), so a frame that arrives one frame period late still says
// what time it shows; `sequence` counts frames from the camera's start, so gaps reveal
// dropped frames (also reported as FaultKind::LostFrame).
#include <opencv2/core.hpp>

#include "cell/fault.hpp"
#include "vision/camera_model.hpp"

namespace stentsew::cell {

struct StereoFrame {
  double t_exposure = 0;  // s
  long sequence = -1;
  cv::Mat left, right;    // 8-bit grey, the calibration's size; right may be empty (mono)
};

class CameraDriver {
 public:
  virtual ~CameraDriver() = default;
  virtual const vision::StereoCamera& calibration() const = 0;
  // The newest frame that has arrived by now and is newer than `after_sequence`; Timeout
  // when none arrives within `timeout` s (the call may wait, on the cell clock).
  virtual Status nextFrame(long after_sequence, double timeout, StereoFrame& out) = 0;
};

}  // namespace stentsew::cell
