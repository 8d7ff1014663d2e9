#pragma once
// Reading camera calibrations and images. Every problem is an InputError naming the file,
// the key and the problem.
//
// Formats:
//  - OpenCV FileStorage YAML (`%YAML:1.0`, as written by cv::FileStorage / calibrateCamera
//    samples): camera_matrix, distortion_coefficients (opencv-matrix nodes), image_width,
//    image_height.
//  - ROS camera_info YAML (camera_calibration's ost.yaml or a sensor_msgs/CameraInfo dump):
//    image_width/image_height (or width/height), camera_matrix {rows, cols, data} (or K: 9
//    numbers), distortion_coefficients {rows, cols, data} (or D), distortion_model
//    plumb_bob (5) or rational_polynomial (8).
//  - our `stentsew: camera/1` stereo file (share/cell/camera/stereo.yaml): width, height, rate,
//    left/right {K: 3x3, distortion: 4, 5, 8 or 12}, T_left_right (the right camera in the
//    left one, m).
#include <opencv2/core.hpp>
#include <string>

#include "vision/camera_model.hpp"

namespace stentsew::vision {

CameraModel readOpenCvCalibration(const std::string& file);
CameraModel readRosCameraInfo(const std::string& file);
StereoCamera readStereoCalibration(const std::string& file);
// Any of the three, recognised by content; for a stereo file, its left camera.
CameraModel readCameraCalibration(const std::string& file);
// A stereo file as is; a single-camera file as a "stereo" pair whose right camera is the
// left one (callers that need two cameras check `isStereoFile`).
StereoCamera readStereoOrMono(const std::string& file);
bool isStereoFile(const std::string& file);

// An 8-bit grey image of the calibration's size (colour is converted, 16-bit scaled).
// Unreadable, empty or wrong-size images are InputErrors naming the file.
cv::Mat readImage(const std::string& file, const CameraModel& camera);

}  // namespace stentsew::vision
