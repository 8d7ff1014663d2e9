#include "demo/dtw.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "geom/so3.hpp"

namespace stentsew::demo {

DtwPath dtw(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const DtwOptions& options) {
  const Eigen::Index n = a.rows(), m = b.rows();
  if (n == 0 || m == 0 || a.cols() != b.cols())
    throw std::invalid_argument("dtw: empty sequences or different feature counts");
  // Sakoe-Chiba band on the length-normalised time axes; at least one sample of the shorter
  // sequence wide so that a path always exists.
  const Eigen::Index shorter = std::min(n, m);
  const double w = shorter > 1 ? std::max(options.band, 1.0 / double(shorter - 1)) : 1.0;
  auto norm = [](Eigen::Index i, Eigen::Index len) { return len > 1 ? double(i) / double(len - 1) : 0.0; };
  constexpr double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd D = Eigen::MatrixXd::Constant(n, m, inf);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = norm(i, n);
    const Eigen::Index j0 = std::max<Eigen::Index>(0, Eigen::Index(std::ceil((u - w) * double(m - 1) - 1e-9)));
    const Eigen::Index j1 = std::min<Eigen::Index>(m - 1, Eigen::Index(std::floor((u + w) * double(m - 1) + 1e-9)));
    for (Eigen::Index j = j0; j <= j1; ++j) {
      const double c = (a.row(i) - b.row(j)).norm();
      double best = (i == 0 && j == 0) ? 0.0 : inf;
      if (i > 0) best = std::min(best, D(i - 1, j));
      if (j > 0) best = std::min(best, D(i, j - 1));
      if (i > 0 && j > 0) best = std::min(best, D(i - 1, j - 1));
      D(i, j) = c + best;
    }
  }
  DtwPath out;
  out.cost = D(n - 1, m - 1);
  if (!std::isfinite(out.cost)) throw std::logic_error("dtw: no path inside the band");
  Eigen::Index i = n - 1, j = m - 1;
  out.path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    double best = inf;
    Eigen::Index bi = i, bj = j;
    if (i > 0 && j > 0 && D(i - 1, j - 1) <= best) { best = D(i - 1, j - 1); bi = i - 1; bj = j - 1; }
    if (i > 0 && D(i - 1, j) < best) { best = D(i - 1, j); bi = i - 1; bj = j; }
    if (j > 0 && D(i, j - 1) < best) { best = D(i, j - 1); bi = i; bj = j - 1; }
    i = bi;
    j = bj;
    out.path.emplace_back(i, j);
  }
  std::reverse(out.path.begin(), out.path.end());
  return out;
}

Eigen::MatrixXd dtwFeatures(const PrimitiveSamples& samples, const Eigen::Matrix3d& R_mean,
                            const DtwOptions& options) {
  Eigen::MatrixXd F(samples.size(), 6);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const geom::Pose& T = samples.T_ref_x[i];
    F.row(i).head<3>() = T.translation().transpose();
    F.row(i).tail<3>() =
        options.rotation_scale * geom::logSO3(R_mean.transpose() * T.linear()).transpose();
  }
  return F;
}

Alignment alignTrials(const std::vector<PrimitiveSamples>& trials, const DtwOptions& options) {
  if (trials.empty()) throw std::invalid_argument("alignTrials: no trials");
  for (const auto& tr : trials)
    if (tr.size() < 2 || tr.T_ref_x.size() != tr.size())
      throw std::invalid_argument("alignTrials: a trial has fewer than 2 samples");
  const std::size_t k = trials.size();

  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& tr : trials)
    for (const auto& T : tr.T_ref_x) sum += T.linear();
  const Eigen::Matrix3d R_mean = geom::orthonormalize(sum);
  std::vector<Eigen::MatrixXd> F;
  for (const auto& tr : trials) F.push_back(dtwFeatures(tr, R_mean, options));

  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(k, k);
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t b = a + 1; b < k; ++b) C(a, b) = C(b, a) = dtw(F[a], F[b], options).cost;
  Alignment out;
  Eigen::Index medoid = 0;
  C.rowwise().sum().minCoeff(&medoid);
  out.reference = int(medoid);
  const PrimitiveSamples& ref = trials[medoid];
  const std::size_t m = ref.size();

  for (const auto& tr : trials) out.mean_duration += tr.t.back() - tr.t.front();
  out.mean_duration /= double(k);
  const double ref_duration = ref.t.back() - ref.t.front();
  std::vector<double> t_common(m);
  for (std::size_t j = 0; j < m; ++j)
    t_common[j] = ref_duration > 0 ? (ref.t[j] - ref.t.front()) / ref_duration * out.mean_duration : 0.0;

  for (std::size_t a = 0; a < k; ++a) {
    const DtwPath p = dtw(F[a], F[medoid], options);
    out.cost.push_back(a == std::size_t(medoid) ? 0.0 : p.cost);
    std::vector<Eigen::Vector3d> psum(m, Eigen::Vector3d::Zero());
    std::vector<Eigen::Matrix3d> rsum(m, Eigen::Matrix3d::Zero());
    std::vector<int> count(m, 0);
    for (const auto& [i, j] : p.path) {
      psum[j] += trials[a].T_ref_x[i].translation();
      rsum[j] += trials[a].T_ref_x[i].linear();
      ++count[j];
    }
    PrimitiveSamples s;
    s.primitive = trials[a].primitive;
    s.t = t_common;
    s.T_ref_x.resize(m);
    for (std::size_t j = 0; j < m; ++j)
      s.T_ref_x[j] = geom::makePose(count[j] == 1 ? rsum[j] : geom::orthonormalize(rsum[j]),
                                    psum[j] / double(count[j]));
    out.aligned.push_back(std::move(s));
  }
  return out;
}

}  // namespace stentsew::demo
