#pragma once
// The double-rate Kalman filter over a rigid body's pose (the paper's Section III-C, "to
// compensate for the latency of the cameras, a Double Rate Kalman Filter was applied to the
// estimation result of the mandrel and needle driver poses", after Huang et al. 2017).
//
// Two rates: camera measurements of T_c_b arrive at the camera rate (20 Hz) and describe the
// scene `latency` seconds before they arrive; the control loop asks for the pose at "now" at
// its own, higher rate (Options::control_rate, default 500 Hz). The filter keeps the posterior
// at the capture time of the latest measurement and predicts from it to any later time, so a
// prediction at the control rate is latency-compensated by construction. Measurements that
// arrive out of order (captured before the latest one) are handled by a short history: the
// filter rolls back to the posterior before them and re-applies the later measurements.
//
// Model (frame c = the measurements' parent frame, e.g. the camera; units m, rad, s):
//   nominal state  p (m), v (m/s), R = R_c_b, w (rad/s, angular velocity in c)
//   constant velocity: p' = p + v dt, v' = v, R' = exp(w dt) R, w' = w
//   error state (12): [dp, dv, dtheta, dw] with R_true = exp(dtheta) R (perturbation in c),
//   driven by white linear and angular acceleration of spectral densities
//   accel_noise (m^2/s^3) and angular_accel_noise (rad^2/s^3).
//   measurement: z = (p_m, R_m), residual [p_m - p, log(R_m R^T)], noise diag(sigma^2).
// Rotations are kept as unit quaternions and only small residual rotations are ever logged,
// so the filter has no singularity anywhere, including at 180 deg of absolute rotation.
//
// Gating: a measurement whose squared Mahalanobis distance r^T S^-1 r exceeds gate_chi2 (the
// chi-square(6) quantile) is rejected and leaves the estimate unchanged; IPPE's ambiguous
// solution (a pose "flip", a large rotation jump) and outliers fall there. After
// reinit_after consecutive rejections that agree with each other (a genuine jump of the
// body, not an alternating flip) the filter re-initialises from the latest of them.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <deque>
#include <optional>
#include <string>

#include "geom/pose.hpp"

namespace stentsew::vision {

enum class FilterState {
  Uninitialised,  // no measurement yet (or reset)
  Tracking,       // the latest accepted measurement is at most coast_after old
  Coasting,       // predicting without a recent accepted measurement
  Lost,           // no accepted measurement for lost_after: the next one re-initialises
};
const char* toString(FilterState s);

struct PoseFilterOptions {
  // The two rates, for callers' scheduling (predict() accepts any time, update() any
  // capture time): the control loop predicts at control_rate, frames come at camera_rate.
  double control_rate = 500;         // Hz
  double camera_rate = 20;           // Hz
  double latency = 0.05;             // s, from capture to arrival (update(T, t_received))
  double sigma_position = 0.3e-3;    // m, measurement noise (1 sigma, per axis)
  double sigma_rotation = 0.3 * M_PI / 180;  // rad, measurement noise (1 sigma, per axis)
  // Smooth robot motion (accelerations of a few cm/s^2 and a fraction of a rad/s^2):
  double accel_noise = 2e-4;         // m^2/s^3: white linear acceleration density
  double angular_accel_noise = 0.05; // rad^2/s^3: white angular acceleration density
  double initial_sigma_velocity = 0.1;          // m/s, at initialisation
  double initial_sigma_angular_velocity = 1.0;  // rad/s, at initialisation
  double gate_chi2 = 22.46;          // chi-square(6) 0.999 quantile
  int reinit_after = 3;              // consecutive consistent rejections -> re-initialise
  double reinit_consistency_position = 0.005;             // m, between rejected measurements
  double reinit_consistency_rotation = 5 * M_PI / 180;    // rad
  // Ages measured from the capture time of the latest accepted measurement:
  double coast_after = 0.125;        // s: latency + 1.5 camera periods -> Coasting
  double lost_after = 0.5;           // s -> Lost
  int history = 8;                   // measurements kept for out-of-order arrivals
};

// One 12-D error-state estimate at a time.
struct PoseEstimate {
  double time = 0;                   // s
  FilterState state = FilterState::Uninitialised;
  geom::Pose T_c_b = geom::Pose::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s, in c
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, in c
  Eigen::Matrix<double, 12, 12> covariance = Eigen::Matrix<double, 12, 12>::Zero();
};

enum class UpdateStatus {
  Initialised,     // first measurement (or after Lost / reset)
  Accepted,
  Rejected,        // failed the gate; the estimate is unchanged
  Reinitialised,   // reinit_after consistent rejections: restarted from this measurement
  TooOld,          // captured before the history: ignored
};
const char* toString(UpdateStatus s);

struct UpdateResult {
  UpdateStatus status = UpdateStatus::Accepted;
  double mahalanobis2 = 0;  // r^T S^-1 r (0 when (re)initialised)
  int consecutive_rejections = 0;
  std::string message;
};

// A pose covariance given over xi = (omega, v) with the left perturbation
// T_c_b <- exp(xi) T_c_b on SE(3) (BodyPose::covariance, refinePose's) as the filter's
// measurement covariance over [position, rotation vector]: dtheta = omega,
// dp = v + omega x p (first order).
Eigen::Matrix<double, 6, 6> filterMeasurementCovariance(const geom::Pose& T_c_b,
                                                        const Eigen::Matrix<double, 6, 6>& cov_omega_v);

class PoseKalmanFilter {
 public:
  explicit PoseKalmanFilter(PoseFilterOptions options = {});

  // A measurement received at t_received (s) of the scene at t_received - options.latency.
  // Optional 6x6 covariance over [position, rotation vector] (else sigma_* from options).
  UpdateResult update(const geom::Pose& T_c_b, double t_received,
                      const std::optional<Eigen::Matrix<double, 6, 6>>& covariance = {});
  // The same with an explicit capture time (e.g. the camera's timestamp).
  UpdateResult updateCaptured(const geom::Pose& T_c_b, double t_capture,
                              const std::optional<Eigen::Matrix<double, 6, 6>>& covariance = {});

  // The estimate at t (the control loop's "now"; t >= the latest capture time, else the
  // latest posterior is returned unpropagated). Does not change the filter.
  PoseEstimate predict(double t) const;

  FilterState state(double t) const;
  bool initialised() const { return !history_.empty(); }
  double lastCaptureTime() const;
  int consecutiveRejections() const { return rejections_; }
  void reset();
  const PoseFilterOptions& options() const { return options_; }

 private:
  struct Nominal {
    Eigen::Vector3d p, v, w;
    Eigen::Quaterniond q;
  };
  using Cov = Eigen::Matrix<double, 12, 12>;
  using Cov6 = Eigen::Matrix<double, 6, 6>;
  struct Measurement {
    double t;
    geom::Pose T;
    Cov6 R;
  };
  struct Entry {  // the posterior after applying `m` (or initialising from it)
    Measurement m;
    Nominal x;
    Cov P;
  };

  Cov6 measurementCovariance(const std::optional<Cov6>& c) const;
  void propagate(Nominal& x, Cov& P, double dt) const;
  void initialise(const Measurement& m);
  // Applies one measurement to the posterior at the back of the history.
  UpdateResult apply(const Measurement& m);
  PoseEstimate toEstimate(const Nominal& x, const Cov& P, double t) const;

  PoseFilterOptions options_;
  std::deque<Entry> history_;  // accepted posteriors in capture-time order
  std::deque<Measurement> rejected_;  // the current run of consecutive rejections
  int rejections_ = 0;
};

}  // namespace stentsew::vision
