#include "vision/pose_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "geom/so3.hpp"

namespace stentsew::vision {
namespace {

constexpr double kDeg = M_PI / 180;

// A smooth synthetic trajectory of a body in front of the camera: translation sinusoids of
// amplitude ~20 mm (peak speed ~20-30 mm/s) and a rotation whose rate varies smoothly
// (peak ~20-40 deg/s), about a start orientation R0.
struct Trajectory {
  Eigen::Vector3d p0{0.01, -0.02, 0.45}, amp{0.02, 0.015, 0.01}, freq{0.16, 0.23, 0.11};
  Eigen::Matrix3d R0 = geom::expSO3(Eigen::Vector3d(2.4, 0.3, -0.5));
  Eigen::Vector3d w0{0.25, -0.2, 0.3};   // rad/s, mean angular velocity in c
  Eigen::Vector3d w1{0.15, 0.1, -0.1};   // rad/s, its oscillating part
  double wf = 0.3;                       // Hz

  geom::Pose at(double t) const {
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i) p[i] = p0[i] + amp[i] * std::sin(2 * M_PI * freq[i] * t + i);
    // Integrated rotation vector of w(t) = w0 + w1 sin(2 pi wf t), applied on the left; the
    // axes of w0 and w1 differ, so this is an approximation of a real rate profile but a
    // smooth rotation all the same.
    const Eigen::Vector3d phi = w0 * t + w1 * (1 - std::cos(2 * M_PI * wf * t)) / (2 * M_PI * wf);
    return geom::makePose(geom::expSO3(phi) * R0, p);
  }
};

geom::Pose noisy(const geom::Pose& T, double sp, double sr, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  const Eigen::Vector3d dp(sp * n(rng), sp * n(rng), sp * n(rng));
  const Eigen::Vector3d dr(sr * n(rng), sr * n(rng), sr * n(rng));
  return geom::makePose(geom::expSO3(dr) * T.rotation(), T.translation() + dp);
}

void expectSymmetricPsd(const Eigen::Matrix<double, 12, 12>& P) {
  EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-15 + 1e-12 * P.cwiseAbs().maxCoeff());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> es(P);
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-15);
  EXPECT_TRUE(P.allFinite());
}

// Camera measurements every 50 ms, captured at k/20 s, received latency later.
TEST(PoseKalmanFilter, ConvergesToTheTruePoseBelowTheMeasurementNoise) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    std::mt19937 rng(seed);
    Trajectory traj;
    traj.p0.x() += 0.005 * seed;
    PoseFilterOptions opt;
    PoseKalmanFilter filter(opt);
    const double sp = 0.3e-3, sr = 0.3 * kDeg;
    double sum_pf = 0, sum_pm = 0, sum_rf = 0, sum_rm = 0;
    int n = 0;
    for (int k = 0; k < 200; ++k) {
      const double tc = k / 20.0;
      const geom::Pose z = noisy(traj.at(tc), sp, sr, rng);
      const UpdateResult r = filter.update(z, tc + opt.latency);
      ASSERT_TRUE(r.status == UpdateStatus::Accepted || r.status == UpdateStatus::Initialised)
          << "seed " << seed << " frame " << k << " d2 " << r.mahalanobis2;
      if (k < 40) continue;  // 2 s to converge
      const PoseEstimate e = filter.predict(tc);
      const geom::PoseError ef = geom::poseError(e.T_c_b, traj.at(tc));
      const geom::PoseError em = geom::poseError(z, traj.at(tc));
      sum_pf += ef.translation * ef.translation;
      sum_pm += em.translation * em.translation;
      sum_rf += ef.rotation * ef.rotation;
      sum_rm += em.rotation * em.rotation;
      ++n;
      EXPECT_EQ(e.state, FilterState::Tracking);
      EXPECT_LT(ef.translation, 1.0e-3);
      EXPECT_LT(ef.rotation, 1.0 * kDeg);
    }
    // Filtering at the capture time beats the raw measurement (RMS).
    EXPECT_LT(std::sqrt(sum_pf / n), 0.8 * std::sqrt(sum_pm / n)) << "seed " << seed;
    EXPECT_LT(std::sqrt(sum_rf / n), 0.8 * std::sqrt(sum_rm / n)) << "seed " << seed;
    // The velocity estimate follows the truth (numerical derivative of the trajectory).
    const double t = 199 / 20.0;
    const Eigen::Vector3d v_true =
        (traj.at(t + 1e-4).translation() - traj.at(t - 1e-4).translation()) / 2e-4;
    EXPECT_LT((filter.predict(t).velocity - v_true).norm(), 0.01) << "seed " << seed;
  }
}

// The double-rate part: the control loop (500 Hz) asks for the pose at "now"; the latest
// raw measurement describes the scene latency + up to one camera period ago.
TEST(PoseKalmanFilter, LatencyCompensatedPredictionBeatsTheLatestMeasurement) {
  for (double latency : {0.03, 0.05, 0.08}) {
    std::mt19937 rng(11);
    Trajectory traj;
    PoseFilterOptions opt;
    opt.latency = latency;
    PoseKalmanFilter filter(opt);
    const double dt = 1.0 / opt.control_rate;
    const int per_frame = static_cast<int>(std::lround(opt.control_rate / opt.camera_rate));
    double se_filter = 0, se_raw = 0, re_filter = 0, re_raw = 0;
    int n = 0;
    geom::Pose latest = geom::Pose::Identity();
    bool have = false;
    const int ticks = 10 * static_cast<int>(opt.control_rate);  // 10 s
    const int latency_ticks = static_cast<int>(std::lround(latency / dt));
    std::vector<geom::Pose> pending(ticks + latency_ticks + 1);
    for (int i = 0; i < ticks; ++i) {
      const double now = i * dt;
      // A frame captured at i - latency_ticks arrives now.
      const int ic = i - latency_ticks;
      if (ic >= 0 && ic % per_frame == 0) {
        latest = noisy(traj.at(ic * dt), 0.3e-3, 0.3 * kDeg, rng);
        filter.update(latest, now);
        have = true;
      }
      if (!have || now < 2.0) continue;
      const geom::Pose truth = traj.at(now);
      const geom::PoseError ef = geom::poseError(filter.predict(now).T_c_b, truth);
      const geom::PoseError er = geom::poseError(latest, truth);
      se_filter += ef.translation * ef.translation;
      se_raw += er.translation * er.translation;
      re_filter += ef.rotation * ef.rotation;
      re_raw += er.rotation * er.rotation;
      ++n;
    }
    const double pf = std::sqrt(se_filter / n), pr = std::sqrt(se_raw / n);
    const double rf = std::sqrt(re_filter / n), rr = std::sqrt(re_raw / n);
    std::printf("latency %.0f ms: RMS at now: filter %.3f mm %.3f deg, latest raw %.3f mm %.3f deg\n",
                latency * 1e3, pf * 1e3, rf / kDeg, pr * 1e3, rr / kDeg);
    EXPECT_LT(pf, 0.6 * pr) << "latency " << latency;
    EXPECT_LT(rf, 0.5 * rr) << "latency " << latency;
  }
}

// IPPE's ambiguous solution: the marker's normal mirrored about the line of sight, a
// rotation of tens of degrees; also a half-turn and a translation outlier.
TEST(PoseKalmanFilter, FlippedAndOutlyingMeasurementsAreRejectedAndDoNotMoveTheEstimate) {
  std::mt19937 rng(5);
  Trajectory traj;
  PoseKalmanFilter filter;
  int k = 0;
  for (; k < 60; ++k) filter.updateCaptured(noisy(traj.at(k / 20.0), 0.3e-3, 0.3 * kDeg, rng), k / 20.0);
  const std::vector<geom::Pose> bad = [&] {
    const geom::Pose T = traj.at(k / 20.0);
    std::vector<geom::Pose> b;
    for (double deg : {8.0, 15.0, 30.0, 60.0, 120.0, 180.0}) {
      // Rotation about an axis perpendicular to the viewing ray through the body.
      const Eigen::Vector3d axis = T.translation().cross(Eigen::Vector3d::UnitX()).normalized();
      b.push_back(geom::makePose(geom::expSO3(deg * kDeg * axis) * T.rotation(), T.translation()));
    }
    b.push_back(geom::makePose(T.rotation(), T.translation() + Eigen::Vector3d(0.004, 0, 0)));
    b.push_back(geom::makePose(T.rotation(), T.translation() + Eigen::Vector3d(0, 0, 0.02)));
    return b;
  }();
  for (const geom::Pose& z : bad) {
    const PoseEstimate before = filter.predict(k / 20.0 + 0.01);
    const UpdateResult r = filter.updateCaptured(z, k / 20.0);
    EXPECT_EQ(r.status, UpdateStatus::Rejected) << r.mahalanobis2;
    EXPECT_GT(r.mahalanobis2, filter.options().gate_chi2);
    const PoseEstimate after = filter.predict(k / 20.0 + 0.01);
    EXPECT_TRUE(after.T_c_b.isApprox(before.T_c_b, 1e-15));
    EXPECT_TRUE(after.covariance == before.covariance);
    // A good measurement next: accepted, and the alternating rejections never reinitialise.
    const UpdateResult g = filter.updateCaptured(noisy(traj.at(k / 20.0), 0.3e-3, 0.3 * kDeg, rng), k / 20.0);
    EXPECT_EQ(g.status, UpdateStatus::Accepted);
    EXPECT_EQ(filter.consecutiveRejections(), 0);
    ++k;
  }
  // The estimate stayed on the truth.
  const geom::PoseError e = geom::poseError(filter.predict(k / 20.0).T_c_b, traj.at(k / 20.0));
  EXPECT_LT(e.translation, 1e-3);
  EXPECT_LT(e.rotation, 1 * kDeg);
  // Alternating flips (flip, flip back, ...) are not consistent and never re-initialise.
  for (int i = 0; i < 6; ++i, ++k) {
    const geom::Pose T = traj.at(k / 20.0);
    const double s = (i % 2 ? 1 : -1) * 40 * kDeg;
    const geom::Pose z = geom::makePose(geom::expSO3(Eigen::Vector3d(s, 0, 0)) * T.rotation(), T.translation());
    EXPECT_EQ(filter.updateCaptured(z, k / 20.0).status, UpdateStatus::Rejected);
  }
  EXPECT_EQ(filter.consecutiveRejections(), 1);
}

TEST(PoseKalmanFilter, ReinitialisesAfterAGenuineJump) {
  for (unsigned seed : {7u, 8u, 9u}) {
    std::mt19937 rng(seed);
    Trajectory traj;
    PoseFilterOptions opt;
    PoseKalmanFilter filter(opt);
    int k = 0;
    for (; k < 40; ++k) filter.updateCaptured(noisy(traj.at(k / 20.0), 0.3e-3, 0.3 * kDeg, rng), k / 20.0);
    // The body is moved by 30 mm and 25 deg between two frames (e.g. re-gripped).
    const geom::Pose jump = geom::makePose(geom::expSO3(Eigen::Vector3d(0, 25 * kDeg, 0)),
                                           Eigen::Vector3d(0.03, 0, 0));
    std::vector<UpdateStatus> seen;
    for (int i = 0; i < 30; ++i, ++k) {
      const geom::Pose truth = jump * traj.at(k / 20.0);
      seen.push_back(filter.updateCaptured(noisy(truth, 0.3e-3, 0.3 * kDeg, rng), k / 20.0).status);
    }
    for (int i = 0; i + 1 < opt.reinit_after; ++i) EXPECT_EQ(seen[i], UpdateStatus::Rejected);
    EXPECT_EQ(seen[opt.reinit_after - 1], UpdateStatus::Reinitialised);
    for (std::size_t i = opt.reinit_after; i < seen.size(); ++i) EXPECT_EQ(seen[i], UpdateStatus::Accepted);
    const geom::PoseError e = geom::poseError(filter.predict(k / 20.0).T_c_b, jump * traj.at(k / 20.0));
    EXPECT_LT(e.translation, 1e-3) << seed;
    EXPECT_LT(e.rotation, 1 * kDeg) << seed;
  }
}

// The absolute rotation passes through 180 deg (and starts there): no singularity.
TEST(PoseKalmanFilter, TracksRotationsThroughAHalfTurn) {
  for (const Eigen::Vector3d& axis :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1, 1).normalized(), Eigen::Vector3d(0, -1, 0.2).normalized()}) {
    std::mt19937 rng(13);
    Trajectory traj;
    traj.R0 = geom::expSO3(M_PI * axis);   // exactly a half-turn at t = 0
    traj.w0 = 0.6 * axis;                  // and about the same axis: 180 deg and beyond
    traj.w1 = 0.2 * axis.cross(Eigen::Vector3d(0.3, 0.5, 0.8)).normalized();
    PoseKalmanFilter filter;
    double max_rot = 0;
    for (int k = 0; k < 160; ++k) {
      const double t = k / 20.0;
      const UpdateResult r = filter.updateCaptured(noisy(traj.at(t), 0.3e-3, 0.3 * kDeg, rng), t);
      EXPECT_NE(r.status, UpdateStatus::Rejected) << k;
      if (k > 20) max_rot = std::max(max_rot, geom::poseError(filter.predict(t).T_c_b, traj.at(t)).rotation);
    }
    EXPECT_LT(max_rot, 1 * kDeg);
  }
}

TEST(PoseKalmanFilter, CovarianceStaysSymmetricPositiveSemiDefinite) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  Trajectory traj;
  PoseKalmanFilter filter;
  double t = 0;
  for (int k = 0; k < 400; ++k) {
    t += 0.02 + 0.06 * u(rng);  // irregular frame times
    geom::Pose z = noisy(traj.at(t), 0.3e-3, 0.3 * kDeg, rng);
    if (u(rng) < 0.1) z = geom::makePose(geom::expSO3(Eigen::Vector3d(0.8, 0, 0)) * z.rotation(), z.translation());
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Random() * 1e-4;
    const Eigen::Matrix<double, 6, 6> R = A * A.transpose() + 1e-8 * Eigen::Matrix<double, 6, 6>::Identity();
    filter.updateCaptured(z, t, u(rng) < 0.5 ? std::optional(R) : std::nullopt);
    expectSymmetricPsd(filter.predict(t).covariance);
    expectSymmetricPsd(filter.predict(t + 0.002).covariance);
    expectSymmetricPsd(filter.predict(t + 0.3).covariance);
  }
}

TEST(PoseKalmanFilter, OutOfOrderMeasurementsGiveTheInOrderResult) {
  std::mt19937 rng(19);
  Trajectory traj;
  std::vector<std::pair<double, geom::Pose>> z;
  for (int k = 0; k < 30; ++k) z.emplace_back(k / 20.0, noisy(traj.at(k / 20.0), 0.3e-3, 0.3 * kDeg, rng));
  PoseKalmanFilter in_order, shuffled;
  for (const auto& [t, T] : z) in_order.updateCaptured(T, t);
  for (int k = 0; k < 30; k += 3) {  // each block of three arrives as k, k+2, k+1
    shuffled.updateCaptured(z[k].second, z[k].first);
    if (k + 2 < 30) shuffled.updateCaptured(z[k + 2].second, z[k + 2].first);
    if (k + 1 < 30) shuffled.updateCaptured(z[k + 1].second, z[k + 1].first);
  }
  const PoseEstimate a = in_order.predict(1.6), b = shuffled.predict(1.6);
  EXPECT_LT((a.T_c_b.matrix() - b.T_c_b.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((a.covariance - b.covariance).cwiseAbs().maxCoeff(), 1e-12);
  // Older than the history: ignored.
  EXPECT_EQ(shuffled.updateCaptured(z[0].second, z[0].first).status, UpdateStatus::TooOld);
}

TEST(PoseKalmanFilter, StatesFollowTheMeasurementAge) {
  PoseFilterOptions opt;
  PoseKalmanFilter filter(opt);
  EXPECT_EQ(filter.state(0), FilterState::Uninitialised);
  EXPECT_EQ(filter.predict(0).state, FilterState::Uninitialised);
  Trajectory traj;
  EXPECT_EQ(filter.updateCaptured(traj.at(0), 0).status, UpdateStatus::Initialised);
  EXPECT_EQ(filter.updateCaptured(traj.at(0.05), 0.05).status, UpdateStatus::Accepted);
  EXPECT_EQ(filter.state(0.05 + opt.coast_after * 0.9), FilterState::Tracking);
  EXPECT_EQ(filter.state(0.05 + opt.coast_after * 1.1), FilterState::Coasting);
  EXPECT_EQ(filter.predict(0.05 + opt.lost_after * 1.1).state, FilterState::Lost);
  // Rejected measurements keep the age running.
  const geom::Pose far = geom::makePose(traj.at(0.1).rotation(), traj.at(0.1).translation() + Eigen::Vector3d(0.05, 0, 0));
  EXPECT_EQ(filter.updateCaptured(far, 0.1).status, UpdateStatus::Rejected);
  EXPECT_EQ(filter.state(0.05 + opt.coast_after * 1.1), FilterState::Coasting);
  // After Lost, the next measurement re-initialises wherever it is.
  const double t = 0.05 + opt.lost_after * 1.5;
  EXPECT_EQ(filter.updateCaptured(far, t).status, UpdateStatus::Initialised);
  EXPECT_TRUE(filter.predict(t).T_c_b.isApprox(far));
  filter.reset();
  EXPECT_EQ(filter.state(t), FilterState::Uninitialised);
}

// The conversion of an SE(3) left-perturbation covariance against sampled perturbations.
TEST(PoseKalmanFilter, MeasurementCovarianceFromAnSe3Covariance) {
  std::mt19937 rng(23);
  std::normal_distribution<double> n(0, 1);
  const geom::Pose T = Trajectory{}.at(0.7);
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Random();
  A.topRows<3>() *= 1e-3;   // rad
  A.bottomRows<3>() *= 2e-4;  // m
  const Eigen::Matrix<double, 6, 6> S = A * A.transpose();
  const Eigen::Matrix<double, 6, 6> L = S.llt().matrixL();
  Eigen::Matrix<double, 6, 6> empirical = Eigen::Matrix<double, 6, 6>::Zero();
  const int N = 20000;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<double, 6, 1> z;
    for (int k = 0; k < 6; ++k) z[k] = n(rng);
    const Eigen::Matrix<double, 6, 1> xi = L * z;  // (omega, v)
    const geom::Pose Tp = geom::makePose(geom::expSO3(xi.head<3>()), xi.tail<3>()) * T;
    Eigen::Matrix<double, 6, 1> d;
    d.head<3>() = Tp.translation() - T.translation();
    d.tail<3>() = geom::logSO3(Tp.rotation() * T.rotation().transpose());
    empirical += d * d.transpose() / N;
  }
  const Eigen::Matrix<double, 6, 6> C = filterMeasurementCovariance(T, S);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c)
      EXPECT_NEAR(C(r, c), empirical(r, c), 0.05 * std::sqrt(C(r, r) * C(c, c))) << r << " " << c;
}

TEST(PoseKalmanFilter, InvalidOptionsAndMeasurementsThrow) {
  PoseFilterOptions bad;
  bad.sigma_position = 0;
  EXPECT_THROW(PoseKalmanFilter{bad}, std::invalid_argument);
  bad = {};
  bad.lost_after = 0.01;
  EXPECT_THROW(PoseKalmanFilter{bad}, std::invalid_argument);
  PoseKalmanFilter f;
  geom::Pose nan = geom::Pose::Identity();
  nan.translation().x() = NAN;
  EXPECT_THROW(f.updateCaptured(nan, 0), std::invalid_argument);
  EXPECT_THROW(f.updateCaptured(geom::Pose::Identity(), 0, Eigen::Matrix<double, 6, 6>::Zero().eval()),
               std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::vision
