#include "learn/primitive_learner.hpp"

#include <fmt/core.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "geom/error.hpp"
#include "geom/so3.hpp"

namespace stentsew::learn {
namespace {

constexpr int kDims = 7;  // [t, x, y, z, rx, ry, rz]
constexpr double kDeg = 180 / M_PI;
constexpr double kReflection = 0.1;  // boundary reflection width, fraction of the duration

// Linear interpolation of (x, y) at xq; x increasing, clamped at the ends.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  if (xq <= x.front()) return y.front();
  if (xq >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), xq);
  const std::size_t j = static_cast<std::size_t>(it - x.begin());
  const double s = (xq - x[j - 1]) / (x[j] - x[j - 1]);
  return y[j - 1] + s * (y[j] - y[j - 1]);
}

struct Spreads {
  std::vector<double> translation, rotation_deg;  // per aligned sample
};

// RMS deviation of the aligned trials from their mean at each common sample.
Spreads alignedSpreads(const std::vector<demo::PrimitiveSamples>& aligned) {
  const std::size_t n = aligned.front().size();
  const double m = static_cast<double>(aligned.size());
  Spreads s;
  std::vector<Eigen::Matrix3d> Rs(aligned.size());
  for (std::size_t j = 0; j < n; ++j) {
    Eigen::Vector3d mean_p = Eigen::Vector3d::Zero();
    for (const auto& a : aligned) mean_p += a.T_ref_x[j].translation() / m;
    for (std::size_t i = 0; i < aligned.size(); ++i) Rs[i] = aligned[i].T_ref_x[j].linear();
    const Eigen::Matrix3d R_bar = karcherMean(Rs);
    double sum_p = 0, sum_r = 0;
    for (std::size_t i = 0; i < aligned.size(); ++i) {
      sum_p += (aligned[i].T_ref_x[j].translation() - mean_p).squaredNorm();
      sum_r += std::pow(geom::rotationAngle(R_bar.transpose() * Rs[i]), 2);
    }
    s.translation.push_back(std::sqrt(sum_p / m));
    s.rotation_deg.push_back(std::sqrt(sum_r / m) * kDeg);
  }
  return s;
}

// K consecutive time slices with equal sample counts, each component the slice's mean and
// covariance (plus 1e-6 on the diagonal: Z is standardised): the time-based initialisation
// of trajectory GMMs (Calinon 2007), which puts components at the ends of the primitive.
Gmm timeSlicedInit(const Eigen::MatrixXd& Z, int K) {
  std::vector<Eigen::Index> order(Z.rows());
  for (Eigen::Index i = 0; i < Z.rows(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return Z(a, 0) < Z(b, 0); });
  Gmm g;
  g.priors.resize(K);
  const Eigen::Index N = Z.rows();
  for (int k = 0; k < K; ++k) {
    const Eigen::Index b = k * N / K, e = (k + 1) * N / K;
    Eigen::MatrixXd S(e - b, Z.cols());
    for (Eigen::Index i = b; i < e; ++i) S.row(i - b) = Z.row(order[i]);
    const Eigen::RowVectorXd mu = S.colwise().mean();
    const Eigen::MatrixXd C = S.rowwise() - mu;
    g.priors[k] = static_cast<double>(e - b) / N;
    g.means.push_back(mu.transpose());
    g.covariances.push_back(C.transpose() * C / static_cast<double>(e - b) +
                            1e-6 * Eigen::MatrixXd::Identity(Z.cols(), Z.cols()));
  }
  return g;
}

// The common time axis of an alignment: reference sample j is at the mean over all trials
// (the reference included) of the normalised time u_a(j) in [0, 1] that trial a spends at
// it (the mean of u over the samples DTW matches to j; u_a(0) = 0 and u_a(m - 1) = 1, the
// segment boundaries), times the mean duration. The reference's own u(j) is strictly
// increasing, so the axis is. Unlike the reference's time stamps (one trial's own time
// warp), this is the mean timing of the demonstrations.
std::vector<double> meanTimeAxis(const std::vector<demo::PrimitiveSamples>& trials, const demo::Alignment& al,
                                 const demo::DtwOptions& options) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();  // as demo::alignTrials
  for (const auto& tr : trials)
    for (const auto& T : tr.T_ref_x) sum += T.linear();
  const Eigen::Matrix3d R_dtw = geom::orthonormalize(sum);
  const auto ref = static_cast<std::size_t>(al.reference);
  const Eigen::MatrixXd F_ref = demo::dtwFeatures(trials[ref], R_dtw, options);
  const std::size_t m = trials[ref].size();
  std::vector<double> u_mean(m, 0.0), u_sum(m), count(m);
  for (std::size_t a = 0; a < trials.size(); ++a) {
    const auto& t = trials[a].t;
    const double T = t.back() - t.front();
    std::fill(u_sum.begin(), u_sum.end(), 0.0);
    std::fill(count.begin(), count.end(), 0.0);
    if (a == ref) {
      for (std::size_t j = 0; j < m; ++j) u_sum[j] = (t[j] - t.front()) / T, count[j] = 1;
    } else {
      const demo::DtwPath path = demo::dtw(demo::dtwFeatures(trials[a], R_dtw, options), F_ref, options);
      for (const auto& [i, j] : path.path) u_sum[j] += (t[i] - t.front()) / T, count[j] += 1;
    }
    for (std::size_t j = 1; j + 1 < m; ++j) u_mean[j] += u_sum[j] / count[j] / static_cast<double>(trials.size());
  }
  u_mean.back() = 1;
  std::vector<double> axis(m);
  for (std::size_t j = 0; j < m; ++j) axis[j] = u_mean[j] * al.mean_duration;
  axis.back() = al.mean_duration;
  return axis;
}

}  // namespace

Eigen::Matrix3d karcherMean(const std::vector<Eigen::Matrix3d>& rotations) {
  if (rotations.empty()) throw std::invalid_argument("karcherMean: no rotations");
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& R : rotations) sum += R;
  Eigen::Matrix3d R = geom::orthonormalize(sum);  // chordal mean: the start
  for (int it = 0; it < 100; ++it) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (const auto& Ri : rotations) step += geom::logSO3(R.transpose() * Ri);
    step /= static_cast<double>(rotations.size());
    R = geom::orthonormalize(R * geom::expSO3(step));
    if (step.norm() < 1e-12) break;
  }
  return R;
}

std::vector<std::pair<std::string, double>> optionValues(const LearnOptions& o) {
  return {{"filter.cutoff_hz", o.filter.cutoff_hz},
          {"filter.order", o.filter.order},
          {"segmentation.debounce_s", o.segmentation.debounce_s},
          {"segmentation.min_samples", static_cast<double>(o.segmentation.min_samples)},
          {"segmentation.holder_tolerance_s", o.segmentation.holder_tolerance_s},
          {"dtw.band", o.dtw.band},
          {"dtw.rotation_scale", o.dtw.rotation_scale},
          {"cv.k_min", o.cv.k_min},
          {"cv.k_max", o.cv.k_max},
          {"cv.folds", o.cv.folds},
          {"em.max_iterations", o.cv.em.max_iterations},
          {"em.tolerance", o.cv.em.tolerance},
          {"em.regularisation", o.cv.em.regularisation},
          {"em.relative_regularisation", o.cv.em.relative_regularisation ? 1.0 : 0.0},
          {"em.restarts", o.cv.em.restarts},
          {"em.min_component_samples", o.cv.em.min_component_samples},
          {"gmr.total_covariance", o.gmr.covariance == GmrCovariance::TotalCovariance ? 1.0 : 0.0},
          {"control_rate", o.control_rate},
          {"speed.translation_high", o.speed.translation_high},
          {"speed.translation_low", o.speed.translation_low},
          {"speed.rotation_high_deg", o.speed.rotation_high_deg},
          {"speed.rotation_low_deg", o.speed.rotation_low_deg},
          {"speed.slow", o.speed.slow},
          {"speed.medium", o.speed.medium},
          {"speed.fast", o.speed.fast}};
}

PrimitiveFit learnPrimitive(int index, const std::vector<demo::PrimitiveSamples>& trials,
                            const LearnOptions& options) {
  if (!(options.control_rate > 0 && std::isfinite(options.control_rate)))
    throw std::invalid_argument("learnPrimitive: control_rate must be positive");
  PrimitiveFit fit;
  Primitive& P = fit.primitive;
  P.index = index;
  P.tool = demo::movingTool(index);
  P.frame = demo::referenceFrame(index);
  P.trials = static_cast<int>(trials.size());

  // 1. DTW onto the medoid, common time axis [0, mean duration].
  demo::Alignment al = demo::alignTrials(trials, options.dtw);
  const std::vector<double> t_common = meanTimeAxis(trials, al, options.dtw);
  for (auto& a : al.aligned) a.t = t_common;
  const auto& aligned = al.aligned;
  const std::size_t n = t_common.size();
  P.duration_demo = t_common.back();

  // 2. Mean orientation and the data points [t, p, log(R_mean^T R)].
  std::vector<Eigen::Matrix3d> all_R;
  for (const auto& a : aligned)
    for (const auto& T : a.T_ref_x) all_R.push_back(T.linear());
  P.R_mean = karcherMean(all_R);
  Eigen::MatrixXd X(aligned.size() * n, kDims);
  for (std::size_t i = 0; i < aligned.size(); ++i) {
    AlignedDemo demo_curve;
    demo_curve.trial = std::to_string(i);
    for (std::size_t j = 0; j < n; ++j) {
      const geom::Pose& T = aligned[i].T_ref_x[j];
      geom::Vector6d x;
      x << T.translation(), geom::logSO3(P.R_mean.transpose() * T.linear());
      X.row(i * n + j) << t_common[j], x.transpose();
      demo_curve.t.push_back(t_common[j]);
      demo_curve.x.push_back(x);
    }
    fit.demos.push_back(std::move(demo_curve));
  }

  // The chart r = log(R_mean^T R) is singular at |r| = pi: report data close to it.
  const double r_max = X.rightCols<3>().rowwise().norm().maxCoeff();
  if (r_max > 0.8 * M_PI)
    fit.notes.push_back(fmt::format("P{}: orientations reach {:.0f} deg from the mean orientation (the rotation-vector "
                                    "chart is singular at 180 deg)", index, r_max * kDeg));

  // Boundary reflection: every trial's samples within kReflection D of an end, point-reflected
  // about that trial's end sample ((t, x) -> (2 t_e - t, 2 x_e - x), t_e = 0 or D), join the
  // data. A component covering an end then sees data symmetric about the end point, so its
  // regression passes through it: without this, the last component's regression line over
  // a decelerating end (the needle stopping at the end of the piercing) overshoots the end
  // by about 1/6 of its change over the component (on the demonstrations: degrees).
  // GMR is evaluated only on [0, D].
  {
    const double w = kReflection * P.duration_demo;
    std::vector<Eigen::Index> before, after;  // rows of X to reflect about the start / the end
    for (std::size_t i = 0; i < aligned.size(); ++i)
      for (std::size_t j = 1; j + 1 < n; ++j) {
        if (t_common[j] < w) before.push_back(static_cast<Eigen::Index>(i * n + j));
        if (t_common[j] > P.duration_demo - w) after.push_back(static_cast<Eigen::Index>(i * n + j));
      }
    const Eigen::Index n0 = X.rows();
    X.conservativeResize(n0 + static_cast<Eigen::Index>(before.size() + after.size()), Eigen::NoChange);
    Eigen::Index r = n0;
    for (Eigen::Index row : before) X.row(r++) = 2 * X.row(row - row % static_cast<Eigen::Index>(n)) - X.row(row);
    for (Eigen::Index row : after)
      X.row(r++) = 2 * X.row(row - row % static_cast<Eigen::Index>(n) + static_cast<Eigen::Index>(n) - 1) - X.row(row);
  }

  // 3. Standardise.
  const Eigen::RowVectorXd centre = X.colwise().mean();
  Eigen::VectorXd scale(kDims);
  for (int d = 0; d < kDims; ++d) {
    const double sd = std::sqrt((X.col(d).array() - centre[d]).square().mean());
    scale[d] = sd > 1e-12 * std::max(1.0, std::abs(centre[d])) ? sd : 1.0;
  }
  const Eigen::MatrixXd Z = (X.rowwise() - centre).array().rowwise() / scale.transpose().array();
  const double log_jacobian = scale.array().log().sum();

  // 4. K by cross-validation; the final fit below.
  CvOptions cv = options.cv;
  cv.refit = false;
  // Folds by sample, not by trial (CvOptions::groups): with a few trials whose offsets far
  // from the fabric exceed their noise, a held-out trial lies outside every training tube,
  // the held-out log-likelihood falls monotonically from K = 2 (measured on the shipped set
  // and on synthesised ones), and K = 2 cannot follow the piercing (~10 deg timed error).
  // Sample folds favour large K (they reward interpolating within the training trials),
  // which is what the regression needs here.
  cv.k_max = std::min(cv.k_max, static_cast<int>(Z.rows()) - 1);
  if (cv.k_max < cv.k_min) {
    fit.message = fmt::format("primitive {}: {} samples are too few for K >= {}", index, Z.rows(), cv.k_min);
    return fit;
  }
  const CvResult cvr = selectComponentCount(Z, cv);
  int degenerate = 0;
  for (int d : cvr.degenerate_folds) degenerate += d;
  if (degenerate > 0) fit.notes.push_back(fmt::format("P{}: cross-validation: {}", index, cvr.message));
  for (std::size_t i = 0; i < cvr.ks.size(); ++i) {
    if (!std::isfinite(cvr.held_out_log_likelihood[i])) continue;
    P.cv_ks.push_back(cvr.ks[i]);
    P.cv_log_likelihood.push_back(cvr.held_out_log_likelihood[i] - log_jacobian);
  }
  if (cvr.best_k == 0) {
    fit.message = fmt::format("primitive {}: no GMM could be fitted ({})", index, cvr.message);
    return fit;
  }
  // The final fit: EM from time slices (Calinon 2007), with the cross-validated K; from
  // k-means++ only if that fails. Not the higher likelihood of the two: far from the fabric
  // the trials are separate tubes (offsets >> noise), and k-means++ fits put several
  // components on the tubes at the same time (a likelihood gain that GMR averages away),
  // leaving one component to span the whole piercing, whose straight regression then misses
  // the decelerating needle by degrees. Time slices keep the components spread along t.
  EmResult best;
  bool have_sliced = false;
  if (static_cast<Eigen::Index>(cvr.best_k) * 2 <= Z.rows()) {
    best = fitGmm(Z, timeSlicedInit(Z, cvr.best_k), cv.em);
    have_sliced = best.ok() && best.gmm.components() == cvr.best_k;
  }
  if (!have_sliced) best = fitGmm(Z, cvr.best_k, cv.em);
  if (best.gmm.components() == 0) {
    fit.message = fmt::format("primitive {}: no GMM could be fitted ({}; {})", index, cvr.message, best.message);
    return fit;
  }
  P.K = best.gmm.components();
  P.gmm = best.gmm;
  for (int k = 0; k < P.K; ++k) {
    P.gmm.means[k] = centre.transpose() + scale.cwiseProduct(best.gmm.means[k]);
    P.gmm.covariances[k] = scale.asDiagonal() * best.gmm.covariances[k] * scale.asDiagonal();
    P.gmm.covariances[k] = 0.5 * (P.gmm.covariances[k] + P.gmm.covariances[k].transpose()).eval();
  }
  P.gmm.validate();
  if (best.status != EmStatus::Converged)
    fit.notes.push_back(fmt::format("P{}: EM with K = {}: {}: {}", index, P.K, toString(best.status), best.message));

  // 5. GMR at the control steps.
  const Gmr gmr(P.gmm, 1, options.gmr);
  const int N = std::max(1, static_cast<int>(std::ceil(P.duration_demo * options.control_rate - 1e-9)));
  for (int k = 0; k <= N; ++k) {
    const double t = k == N ? P.duration_demo : P.duration_demo * k / N;
    const GmrPoint g = gmr.at(t);
    P.t.push_back(t);
    P.mean.push_back(geom::makePose(P.R_mean * geom::expSO3(g.mean.tail<3>()), g.mean.head<3>()));
    Matrix6d S = g.covariance;
    P.covariance.push_back(0.5 * (S + S.transpose()));
  }

  // 6. Task context and the speed ratio.
  const Spreads sp = alignedSpreads(aligned);
  P.t_scaled.push_back(0);
  for (int k = 0; k <= N; ++k) {
    P.translation_spread.push_back(interpolate(t_common, sp.translation, P.t[k]));
    P.rotation_spread_deg.push_back(interpolate(t_common, sp.rotation_deg, P.t[k]));
    P.speed_ratio.push_back(speedRatio(P.translation_spread[k], P.rotation_spread_deg[k], options.speed));
    if (k > 0) P.t_scaled.push_back(P.t_scaled[k - 1] + (P.t[k] - P.t[k - 1]) * P.speed_ratio[k - 1]);
  }
  P.duration_scaled = P.t_scaled.back();
  fit.ok = true;
  return fit;
}

LearnResult learnPrimitives(const demo::DemoSet& set, const LearnOptions& options) {
  if (set.trials.size() < 2)
    throw InputError(set.dir, "", fmt::format("expected at least 2 trials, found {}", set.trials.size()));
  std::array<std::vector<demo::PrimitiveSamples>, 5> samples;
  for (const demo::Trial& raw : set.trials) {
    const demo::Trial trial = demo::lowPass(raw, options.filter);
    const demo::SegmentationResult seg = demo::segmentTrial(trial, options.segmentation);
    if (!seg.ok) throw InputError(raw.file, fmt::format("line {}", seg.sample + 2), seg.message);
    const std::size_t cycle_begin = seg.segments.front().begin;
    for (const demo::Segment& s : seg.segments)
      samples[s.primitive - 1].push_back(demo::expressInReferenceFrame(trial, s, set.meta, cycle_begin));
  }
  LearnResult result;
  for (int i = 0; i < 5; ++i) {
    PrimitiveFit f = learnPrimitive(i + 1, samples[i], options);
    for (auto& note : f.notes) result.notes.push_back(std::move(note));
    if (!f.ok) {
      result.message = f.message;
      return result;
    }
    for (std::size_t j = 0; j < f.demos.size(); ++j) f.demos[j].trial = set.trials[j].file;
    result.primitives[i] = std::move(f.primitive);
    result.demos[i] = std::move(f.demos);
  }
  result.ok = true;
  return result;
}

}  // namespace stentsew::learn
