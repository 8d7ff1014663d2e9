#include "vision/pose_filter.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "geom/so3.hpp"

namespace stentsew::vision {

const char* toString(FilterState s) {
  switch (s) {
    case FilterState::Uninitialised: return "uninitialised";
    case FilterState::Tracking: return "tracking";
    case FilterState::Coasting: return "coasting";
    case FilterState::Lost: return "lost";
  }
  return "?";
}

const char* toString(UpdateStatus s) {
  switch (s) {
    case UpdateStatus::Initialised: return "initialised";
    case UpdateStatus::Accepted: return "accepted";
    case UpdateStatus::Rejected: return "rejected";
    case UpdateStatus::Reinitialised: return "reinitialised";
    case UpdateStatus::TooOld: return "too old";
  }
  return "?";
}

namespace {

// Indices of the error-state blocks.
constexpr int kP = 0, kV = 3, kTheta = 6, kW = 9;

// Left Jacobian of SO(3): d/dw exp(w) = J_l(w) (perturbation on the left).
Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& w) {
  const double th = w.norm();
  const Eigen::Matrix3d W = geom::hat(w);
  if (th < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * W;
  const double th2 = th * th;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(th)) / th2 * W +
         (th - std::sin(th)) / (th2 * th) * W * W;
}

Eigen::Quaterniond quaternionExp(const Eigen::Vector3d& w) {
  const double th = w.norm();
  if (th < 1e-12) return Eigen::Quaterniond(1, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(th, w / th));
}

// log of a small-to-moderate rotation given as a quaternion (the shorter way round).
Eigen::Vector3d quaternionLog(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() *= -1;
  const Eigen::Vector3d u = q.vec();
  const double s = u.norm();
  if (s < 1e-12) return 2 * u;
  return 2 * std::atan2(s, q.w()) * u / s;
}

void symmetrise(Eigen::Matrix<double, 12, 12>& P) { P = 0.5 * (P + P.transpose()).eval(); }

}  // namespace

Eigen::Matrix<double, 6, 6> filterMeasurementCovariance(const geom::Pose& T_c_b,
                                                        const Eigen::Matrix<double, 6, 6>& cov_omega_v) {
  // [dp; dtheta] = J [omega; v] with dp = v - [p]x omega.
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.block<3, 3>(0, 0) = -geom::hat(T_c_b.translation());
  J.block<3, 3>(0, 3).setIdentity();
  J.block<3, 3>(3, 0).setIdentity();
  const Eigen::Matrix<double, 6, 6> C = J * cov_omega_v * J.transpose();
  return 0.5 * (C + C.transpose());
}

PoseKalmanFilter::PoseKalmanFilter(PoseFilterOptions options) : options_(options) {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!positive(options_.sigma_position) || !positive(options_.sigma_rotation) ||
      !positive(options_.accel_noise) || !positive(options_.angular_accel_noise) ||
      !positive(options_.initial_sigma_velocity) ||
      !positive(options_.initial_sigma_angular_velocity) || !positive(options_.gate_chi2) ||
      !positive(options_.coast_after) || !(options_.lost_after >= options_.coast_after) ||
      !(options_.latency >= 0) || options_.reinit_after < 1 || options_.history < 1)
    throw std::invalid_argument("PoseKalmanFilter: options must be positive (lost_after >= coast_after)");
}

void PoseKalmanFilter::reset() {
  history_.clear();
  rejected_.clear();
  rejections_ = 0;
}

double PoseKalmanFilter::lastCaptureTime() const {
  return history_.empty() ? -INFINITY : history_.back().m.t;
}

FilterState PoseKalmanFilter::state(double t) const {
  if (history_.empty()) return FilterState::Uninitialised;
  const double age = t - history_.back().m.t;
  if (age > options_.lost_after) return FilterState::Lost;
  if (age > options_.coast_after) return FilterState::Coasting;
  return FilterState::Tracking;
}

PoseKalmanFilter::Cov6 PoseKalmanFilter::measurementCovariance(const std::optional<Cov6>& c) const {
  if (c) {
    const Cov6 R = 0.5 * (*c + c->transpose());
    Eigen::SelfAdjointEigenSolver<Cov6> es(R);
    if (!R.allFinite() || es.eigenvalues().minCoeff() <= 0)
      throw std::invalid_argument("PoseKalmanFilter: measurement covariance must be positive definite");
    return R;
  }
  Cov6 R = Cov6::Zero();
  R.diagonal().head<3>().setConstant(options_.sigma_position * options_.sigma_position);
  R.diagonal().tail<3>().setConstant(options_.sigma_rotation * options_.sigma_rotation);
  return R;
}

void PoseKalmanFilter::propagate(Nominal& x, Cov& P, double dt) const {
  if (dt <= 0) return;
  const Eigen::Vector3d wdt = x.w * dt;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Error-state transition: R_true' = exp((w + dw) dt) exp(dtheta) R
  //   => dtheta' = exp(w dt) dtheta + J_l(w dt) dt dw (first order).
  Cov F = Cov::Identity();
  F.block<3, 3>(kP, kV) = dt * I;
  F.block<3, 3>(kTheta, kTheta) = geom::expSO3(wdt);
  F.block<3, 3>(kTheta, kW) = dt * leftJacobian(wdt);
  // White acceleration: the exact discretisation of the integrated random walk.
  Cov Q = Cov::Zero();
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  const auto block = [&](int pos, int vel, double q) {
    Q.block<3, 3>(pos, pos) = q * dt3 / 3 * I;
    Q.block<3, 3>(pos, vel) = q * dt2 / 2 * I;
    Q.block<3, 3>(vel, pos) = q * dt2 / 2 * I;
    Q.block<3, 3>(vel, vel) = q * dt * I;
  };
  block(kP, kV, options_.accel_noise);
  block(kTheta, kW, options_.angular_accel_noise);

  x.p += x.v * dt;
  x.q = (quaternionExp(wdt) * x.q).normalized();
  P = F * P * F.transpose() + Q;
  symmetrise(P);
}

void PoseKalmanFilter::initialise(const Measurement& m) {
  Entry e;
  e.m = m;
  e.x.p = m.T.translation();
  e.x.q = Eigen::Quaterniond(m.T.rotation()).normalized();
  e.x.v.setZero();
  e.x.w.setZero();
  e.P.setZero();
  e.P.block<3, 3>(kP, kP) = m.R.block<3, 3>(0, 0);
  e.P.block<3, 3>(kTheta, kTheta) = m.R.block<3, 3>(3, 3);
  e.P.block<3, 3>(kP, kTheta) = m.R.block<3, 3>(0, 3);
  e.P.block<3, 3>(kTheta, kP) = m.R.block<3, 3>(3, 0);
  const double sv = options_.initial_sigma_velocity, sw = options_.initial_sigma_angular_velocity;
  e.P.block<3, 3>(kV, kV) = sv * sv * Eigen::Matrix3d::Identity();
  e.P.block<3, 3>(kW, kW) = sw * sw * Eigen::Matrix3d::Identity();
  history_.clear();
  history_.push_back(e);
  rejected_.clear();
  rejections_ = 0;
}

UpdateResult PoseKalmanFilter::apply(const Measurement& m) {
  UpdateResult out;
  const Entry& prior = history_.back();
  Entry e{m, prior.x, prior.P};
  propagate(e.x, e.P, m.t - prior.m.t);

  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = m.T.translation() - e.x.p;
  r.tail<3>() = quaternionLog(Eigen::Quaterniond(m.T.rotation()) * e.x.q.conjugate());
  // H selects [dp, dtheta].
  Cov6 S;
  S.block<3, 3>(0, 0) = e.P.block<3, 3>(kP, kP);
  S.block<3, 3>(0, 3) = e.P.block<3, 3>(kP, kTheta);
  S.block<3, 3>(3, 0) = e.P.block<3, 3>(kTheta, kP);
  S.block<3, 3>(3, 3) = e.P.block<3, 3>(kTheta, kTheta);
  S += m.R;
  const Eigen::LDLT<Cov6> ldlt(S);
  out.mahalanobis2 = r.dot(ldlt.solve(r));

  if (!(out.mahalanobis2 <= options_.gate_chi2)) {
    out.status = UpdateStatus::Rejected;
    // A run of rejections that agree with each other is a genuine jump of the body.
    bool consistent = true;
    if (!rejected_.empty()) {
      const geom::PoseError d = geom::poseError(rejected_.back().T, m.T);
      consistent = d.translation <= options_.reinit_consistency_position &&
                   d.rotation <= options_.reinit_consistency_rotation;
    }
    if (!consistent) rejected_.clear();
    rejected_.push_back(m);
    rejections_ = static_cast<int>(rejected_.size());
    out.consecutive_rejections = rejections_;
    if (rejections_ >= options_.reinit_after) {
      initialise(m);
      out.status = UpdateStatus::Reinitialised;
      out.message = "re-initialised after consistent rejected measurements";
      out.consecutive_rejections = 0;
      return out;
    }
    out.message = "rejected by the Mahalanobis gate";
    return out;
  }

  // Kalman gain K = P H^T S^-1; PH = P H^T is the [dp, dtheta] columns of P.
  Eigen::Matrix<double, 12, 6> PH;
  PH.leftCols<3>() = e.P.middleCols<3>(kP);
  PH.rightCols<3>() = e.P.middleCols<3>(kTheta);
  const Eigen::Matrix<double, 12, 6> K = ldlt.solve(PH.transpose()).transpose();
  const Eigen::Matrix<double, 12, 1> dx = K * r;
  // Joseph form keeps P symmetric positive semi-definite.
  Eigen::Matrix<double, 6, 12> H = Eigen::Matrix<double, 6, 12>::Zero();
  H.block<3, 3>(0, kP).setIdentity();
  H.block<3, 3>(3, kTheta).setIdentity();
  const Cov IKH = Cov::Identity() - K * H;
  e.P = IKH * e.P * IKH.transpose() + K * m.R * K.transpose();

  e.x.p += dx.segment<3>(kP);
  e.x.v += dx.segment<3>(kV);
  const Eigen::Vector3d dtheta = dx.segment<3>(kTheta);
  e.x.q = (quaternionExp(dtheta) * e.x.q).normalized();
  e.x.w += dx.segment<3>(kW);
  // Reset of the error state about the new nominal rotation.
  Cov G = Cov::Identity();
  G.block<3, 3>(kTheta, kTheta) -= 0.5 * geom::hat(dtheta);
  e.P = G * e.P * G.transpose();
  symmetrise(e.P);

  history_.push_back(e);
  while (static_cast<int>(history_.size()) > options_.history) history_.pop_front();
  rejected_.clear();
  rejections_ = 0;
  out.status = UpdateStatus::Accepted;
  return out;
}

UpdateResult PoseKalmanFilter::update(const geom::Pose& T_c_b, double t_received,
                                      const std::optional<Cov6>& covariance) {
  return updateCaptured(T_c_b, t_received - options_.latency, covariance);
}

UpdateResult PoseKalmanFilter::updateCaptured(const geom::Pose& T_c_b, double t_capture,
                                              const std::optional<Cov6>& covariance) {
  if (!geom::isFinite(T_c_b) || !std::isfinite(t_capture))
    throw std::invalid_argument("PoseKalmanFilter: measurement pose and time must be finite");
  const Measurement m{t_capture, T_c_b, measurementCovariance(covariance)};

  if (history_.empty() || t_capture - history_.back().m.t > options_.lost_after) {
    initialise(m);
    UpdateResult out;
    out.status = UpdateStatus::Initialised;
    return out;
  }
  if (t_capture >= history_.back().m.t) return apply(m);

  // Out of order: roll back to the latest posterior captured before it, apply it, then
  // re-apply the later accepted measurements.
  if (t_capture < history_.front().m.t) {
    UpdateResult out;
    out.status = UpdateStatus::TooOld;
    out.message = "captured before the filter's history";
    return out;
  }
  std::vector<Measurement> later;
  while (history_.back().m.t > t_capture) {
    later.push_back(history_.back().m);
    history_.pop_back();
  }
  const UpdateResult out = apply(m);
  for (auto it = later.rbegin(); it != later.rend(); ++it) apply(*it);
  return out;
}

PoseEstimate PoseKalmanFilter::toEstimate(const Nominal& x, const Cov& P, double t) const {
  PoseEstimate est;
  est.time = t;
  est.T_c_b = geom::Pose::Identity();
  est.T_c_b.linear() = x.q.toRotationMatrix();
  est.T_c_b.translation() = x.p;
  est.velocity = x.v;
  est.angular_velocity = x.w;
  est.covariance = P;
  est.state = state(t);
  return est;
}

PoseEstimate PoseKalmanFilter::predict(double t) const {
  if (history_.empty()) {
    PoseEstimate est;
    est.time = t;
    return est;
  }
  Entry e = history_.back();
  propagate(e.x, e.P, t - e.m.t);
  return toEstimate(e.x, e.P, std::max(t, e.m.t));
}

}  // namespace stentsew::vision
