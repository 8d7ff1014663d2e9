#include "learn/gaussian_batch.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace stentsew::learn::detail {

bool GaussianBatch::set(const Gmm& gmm) {
  const int K = gmm.components(), D = gmm.dim();
  inverse_factors_.resize(static_cast<std::size_t>(K));
  shifts_.resize(static_cast<std::size_t>(K));
  constants_.resize(K);
  failed_ = -1;
  const double log_2pi = std::log(2.0 * M_PI);
  for (int k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    llt_.compute(gmm.covariances[uk]);
    if (llt_.info() != Eigen::Success || !(gmm.priors[k] > 0)) {
      failed_ = k;
      return false;
    }
    Eigen::MatrixXd& Linv = inverse_factors_[uk];
    Linv.setIdentity(D, D);
    llt_.matrixL().solveInPlace(Linv);
    double log_det_L = 0;
    for (int d = 0; d < D; ++d) log_det_L += std::log(llt_.matrixLLT()(d, d));
    shifts_[uk].noalias() = Linv * gmm.means[uk];
    constants_[k] = std::log(gmm.priors[k]) - 0.5 * D * log_2pi - log_det_L;
    if (!std::isfinite(constants_[k]) || !shifts_[uk].allFinite() || !Linv.allFinite()) {
      failed_ = k;
      return false;
    }
  }
  return true;
}

namespace {

// out[n] = c - |L^-1 x_n - s|^2 / 2 for the rows x_n of the column-major X (leading
// dimension ldx), L^-1 lower triangular (column-major D x D), D a compile-time constant:
// the samples go in groups of kLanes (GCC/Clang vector extensions: SSE2 / NEON registers,
// or scalar code elsewhere), each group's D whitened coordinates in registers (no pass over
// memory per coordinate); the remainder scalar, with the same operations in the same order.
using Lanes = double __attribute__((vector_size(16)));
constexpr int kLanes = sizeof(Lanes) / sizeof(double);

template <int D>
void mahalanobisFixed(const double* X, Eigen::Index N, Eigen::Index ldx, const double* Linv, const double* s, double c,
                      double* out) {
  double L[D * (D + 1) / 2];
  Lanes Lv[D * (D + 1) / 2], sv[D];
  for (int i = 0, p = 0; i < D; ++i) {
    sv[i] = Lanes{} + s[i];
    for (int j = 0; j <= i; ++j, ++p) {
      L[p] = Linv[j * D + i];
      Lv[p] = Lanes{} + L[p];
    }
  }
  Eigen::Index n = 0;
  for (; n + kLanes <= N; n += kLanes) {
    Lanes x[D];
#pragma GCC unroll 8
    for (int j = 0; j < D; ++j) __builtin_memcpy(&x[j], X + j * ldx + n, sizeof(Lanes));
    Lanes q = {};
#pragma GCC unroll 8
    for (int i = 0; i < D; ++i) {
      const int p0 = i * (i + 1) / 2;
      Lanes y = x[0] * Lv[p0] - sv[i];
#pragma GCC unroll 8
      for (int j = 1; j <= i; ++j) y += Lv[p0 + j] * x[j];
      q += y * y;
    }
    const Lanes r = c - 0.5 * q;
    __builtin_memcpy(out + n, &r, sizeof(Lanes));
  }
  for (; n < N; ++n) {
    double q = 0;
    for (int i = 0, p = 0; i < D; ++i) {
      double y = X[n] * L[p++] - s[i];
      for (int j = 1; j <= i; ++j) y += L[p++] * X[j * ldx + n];
      q += y * y;
    }
    out[n] = c - 0.5 * q;
  }
}

// Row I of S (S(I, j), j <= I) for D a compile-time constant: one pass over the samples,
// the row's I + 1 sums in registers, the samples in groups of kLanes (the remainder scalar).
template <int D, int I>
void scatterRow(const double* X, Eigen::Index N, Eigen::Index ldx, const double* w, const double* mu, double* S) {
  Lanes acc[I + 1] = {};
  Eigen::Index n = 0;
  for (; n + kLanes <= N; n += kLanes) {
    Lanes wn, xi;
    __builtin_memcpy(&wn, w + n, sizeof(Lanes));
    __builtin_memcpy(&xi, X + I * ldx + n, sizeof(Lanes));
    const Lanes wc = wn * (xi - mu[I]);
#pragma GCC unroll 8
    for (int j = 0; j <= I; ++j) {
      Lanes xj;
      __builtin_memcpy(&xj, X + j * ldx + n, sizeof(Lanes));
      acc[j] += wc * (xj - mu[j]);
    }
  }
  double sum[I + 1] = {};
  for (int j = 0; j <= I; ++j)
    for (int l = 0; l < kLanes; ++l) sum[j] += acc[j][l];
  for (; n < N; ++n) {
    const double wc = w[n] * (X[I * ldx + n] - mu[I]);
    for (int j = 0; j <= I; ++j) sum[j] += wc * (X[j * ldx + n] - mu[j]);
  }
  for (int j = 0; j <= I; ++j) S[j * D + I] = S[I * D + j] = sum[j];
}

template <int D, int... I>
void scatterRows(const double* X, Eigen::Index N, Eigen::Index ldx, const double* w, const double* mu, double* S,
                 std::integer_sequence<int, I...>) {
  (scatterRow<D, I>(X, N, ldx, w, mu, S), ...);
}

template <int D>
void scatterFixed(const double* X, Eigen::Index N, Eigen::Index ldx, const double* w, const double* mu, double* S) {
  scatterRows<D>(X, N, ldx, w, mu, S, std::make_integer_sequence<int, D>{});
}

using ScatterKernel = void (*)(const double*, Eigen::Index, Eigen::Index, const double*, const double*, double*);
ScatterKernel fixedScatter(Eigen::Index D) {
  switch (D) {
    case 1: return scatterFixed<1>;
    case 2: return scatterFixed<2>;
    case 3: return scatterFixed<3>;
    case 4: return scatterFixed<4>;
    case 5: return scatterFixed<5>;
    case 6: return scatterFixed<6>;
    case 7: return scatterFixed<7>;
    case 8: return scatterFixed<8>;
    default: return nullptr;
  }
}

using MahalanobisKernel = void (*)(const double*, Eigen::Index, Eigen::Index, const double*, const double*, double,
                                   double*);
constexpr int kMaxFixedDim = 8;
MahalanobisKernel fixedKernel(Eigen::Index D) {
  switch (D) {
    case 1: return mahalanobisFixed<1>;
    case 2: return mahalanobisFixed<2>;
    case 3: return mahalanobisFixed<3>;
    case 4: return mahalanobisFixed<4>;
    case 5: return mahalanobisFixed<5>;
    case 6: return mahalanobisFixed<6>;
    case 7: return mahalanobisFixed<7>;
    case kMaxFixedDim: return mahalanobisFixed<kMaxFixedDim>;
    default: return nullptr;
  }
}

}  // namespace

void GaussianBatch::weightedLogDensities(const Eigen::MatrixXd& X, Eigen::MatrixXd& out) {
  const auto K = static_cast<Eigen::Index>(inverse_factors_.size());
  const Eigen::Index N = X.rows(), D = X.cols();
  out.resize(N, K);
  if (const MahalanobisKernel kernel = fixedKernel(D)) {
    for (Eigen::Index k = 0; k < K; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      kernel(X.data(), N, X.outerStride(), inverse_factors_[uk].data(), shifts_[uk].data(), constants_[k],
             out.col(k).data());
    }
    return;
  }
  row_.resize(N);
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const Eigen::MatrixXd& Linv = inverse_factors_[uk];
    // Squared Mahalanobis distance, accumulated one row of L^-1 (x - mu) at a time.
    auto q = out.col(k).array();
    q.setZero();
    for (Eigen::Index i = 0; i < D; ++i) {
      row_ = Linv(i, 0) * X.col(0).array() - shifts_[uk][i];
      for (Eigen::Index j = 1; j <= i; ++j) row_ += Linv(i, j) * X.col(j).array();
      q += row_.square();
    }
    q = constants_[k] - 0.5 * q;
  }
}

void weightedScatter(const Eigen::MatrixXd& X, const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::VectorXd& mu,
                     Eigen::MatrixXd& S) {
  const Eigen::Index N = X.rows(), D = X.cols();
  S.resize(D, D);
  if (const ScatterKernel kernel = fixedScatter(D)) {
    kernel(X.data(), N, X.outerStride(), w.data(), mu.data(), S.data());
    return;
  }
  const Eigen::MatrixXd centred = X.rowwise() - mu.transpose();
  const Eigen::MatrixXd weighted = centred.array().colwise() * w.array();
  S.noalias() = weighted.transpose() * centred;
  S.triangularView<Eigen::StrictlyUpper>() = S.transpose();
}

void GaussianBatch::normalise(Eigen::MatrixXd& out, Eigen::VectorXd& log_norm) {
  const Eigen::Index N = out.rows(), K = out.cols();
  log_norm.resize(N);
  auto m = log_norm.array();
  m = out.col(0).array();
  for (Eigen::Index k = 1; k < K; ++k) m = m.max(out.col(k).array());
  sum_.setZero(N);
  // Terms below e^-300 of the largest are raised to e^-300: that changes no sum or
  // responsibility by more than K e^-300 (1e-130) relative, and keeps exp and the M step's
  // products away from subnormal numbers, each of which would cost a microcode assist.
  constexpr double floor = -300;
  for (Eigen::Index k = 0; k < K; ++k) {
    out.col(k).array() = (out.col(k).array() - m).max(floor).exp();
    sum_ += out.col(k).array();
  }
  row_ = sum_.inverse();
  for (Eigen::Index k = 0; k < K; ++k) out.col(k).array() *= row_;
  m += sum_.log();
  // A row whose largest term is not finite (only at overflowing distances from every
  // component): log p = -inf, responsibilities uniform.
  if (!m.isFinite().all())
    for (Eigen::Index n = 0; n < N; ++n)
      if (!std::isfinite(m[n])) {
        m[n] = -std::numeric_limits<double>::infinity();
        out.row(n).setConstant(1.0 / static_cast<double>(K));
      }
}

}  // namespace stentsew::learn::detail
