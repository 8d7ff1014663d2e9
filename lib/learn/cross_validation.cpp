#include "learn/cross_validation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <thread>

namespace stentsew::learn {

CvResult selectComponentCount(const Eigen::MatrixXd& X, const CvOptions& o) {
  const Eigen::Index N = X.rows(), D = X.cols();
  if (N == 0 || D == 0) throw std::invalid_argument("cross-validation: no samples");
  if (!X.allFinite()) throw std::invalid_argument("cross-validation: samples not finite");
  if (o.k_min < 1 || o.k_max < o.k_min)
    throw std::invalid_argument(
        fmt::format("cross-validation: K range [{}, {}] invalid", o.k_min, o.k_max));
  if (o.threads < 0)
    throw std::invalid_argument(fmt::format("cross-validation: {} threads", o.threads));
  if (o.folds < 2 || o.folds > N)
    throw std::invalid_argument(
        fmt::format("cross-validation: {} folds for {} samples", o.folds, N));

  // One seeded shuffle (of the samples, or of the groups); fold f holds positions
  // [f M / F, (f + 1) M / F) of it, M the number of samples or groups.
  // Rows go into the training and test matrices in the order `order`.
  std::vector<Eigen::Index> order(static_cast<std::size_t>(N));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::vector<int> fold_of(static_cast<std::size_t>(N));  // per row of X
  std::mt19937_64 rng(o.em.seed);
  int folds = o.folds;
  if (o.groups.empty()) {
    std::shuffle(order.begin(), order.end(), rng);
    for (int f = 0; f < folds; ++f)
      for (Eigen::Index i = f * N / folds; i < (f + 1) * N / folds; ++i)
        fold_of[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])] = f;
  } else {
    if (static_cast<Eigen::Index>(o.groups.size()) != N)
      throw std::invalid_argument(
          fmt::format("cross-validation: {} group labels for {} samples", o.groups.size(), N));
    std::vector<int> labels = o.groups;
    std::sort(labels.begin(), labels.end());
    labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
    const auto G = static_cast<int>(labels.size());
    if (G < 2)
      throw std::invalid_argument("cross-validation: folds by group need at least 2 groups");
    folds = std::min(folds, G);
    std::shuffle(labels.begin(), labels.end(), rng);
    std::vector<std::pair<int, int>> fold_of_label;  // (label, fold), sorted by label
    for (int g = 0; g < G; ++g) fold_of_label.emplace_back(labels[static_cast<std::size_t>(g)], g * folds / G);
    std::sort(fold_of_label.begin(), fold_of_label.end());
    for (Eigen::Index i = 0; i < N; ++i) {
      const int label = o.groups[static_cast<std::size_t>(i)];
      fold_of[static_cast<std::size_t>(i)] =
          std::lower_bound(fold_of_label.begin(), fold_of_label.end(), std::pair{label, -1})->second;
    }
  }
  std::vector<Eigen::MatrixXd> train(static_cast<std::size_t>(folds)), test(static_cast<std::size_t>(folds));
  for (int f = 0; f < folds; ++f) {
    const auto size = static_cast<Eigen::Index>(std::count(fold_of.begin(), fold_of.end(), f));
    Eigen::MatrixXd& tr = train[static_cast<std::size_t>(f)];
    Eigen::MatrixXd& te = test[static_cast<std::size_t>(f)];
    tr.resize(N - size, D);
    te.resize(size, D);
    Eigen::Index a = 0, b = 0;
    for (const Eigen::Index row : order) {
      if (fold_of[static_cast<std::size_t>(row)] == f)
        te.row(b++) = X.row(row);
      else
        tr.row(a++) = X.row(row);
    }
  }

  // One job per (K, fold), run by `threads` workers, largest K first (the longest fits).
  // Every job's result depends only on its K and fold, so the result does not depend on
  // the number of threads or on scheduling.
  const int nk = o.k_max - o.k_min + 1;
  const int jobs = nk * folds;
  std::vector<double> score(static_cast<std::size_t>(jobs));
  std::vector<char> fitted(static_cast<std::size_t>(jobs), 0), degenerate(static_cast<std::size_t>(jobs), 0);
  std::atomic<int> next{0};
  auto worker = [&]() {
    for (int j; (j = next.fetch_add(1)) < jobs;) {
      const int K = o.k_max - j / folds, f = j % folds;
      const auto uj = static_cast<std::size_t>(j);
      const EmResult fit = fitGmm(train[static_cast<std::size_t>(f)], K, o.em);
      degenerate[uj] = !fit.ok();
      if (fit.gmm.components() == 0) continue;
      fitted[uj] = 1;
      score[uj] = fit.gmm.meanLogLikelihood(test[static_cast<std::size_t>(f)]);
    }
  };
  unsigned threads = o.threads > 0 ? static_cast<unsigned>(o.threads)
                                   : std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, static_cast<unsigned>(jobs));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();

  CvResult r;
  const double minus_inf = -std::numeric_limits<double>::infinity();
  double best = minus_inf;
  std::string degenerate_note;
  for (int K = o.k_min; K <= o.k_max; ++K) {
    std::vector<double> scores;
    int degenerate_folds = 0;
    bool unfit = false;
    for (int f = 0; f < folds; ++f) {
      const auto uj = static_cast<std::size_t>((o.k_max - K) * folds + f);
      degenerate_folds += degenerate[uj];
      if (fitted[uj])
        scores.push_back(score[uj]);
      else
        unfit = true;
    }
    double mean = minus_inf, se = 0;
    if (!unfit) {
      mean = std::accumulate(scores.begin(), scores.end(), 0.0) / scores.size();
      double ss = 0;
      for (double s : scores) ss += (s - mean) * (s - mean);
      se = std::sqrt(ss / (scores.size() - 1) / scores.size());
    }
    r.ks.push_back(K);
    r.held_out_log_likelihood.push_back(mean);
    r.held_out_standard_error.push_back(se);
    r.degenerate_folds.push_back(degenerate_folds);
    if (degenerate_folds > 0)
      degenerate_note += fmt::format("{}K = {}: {} degenerate fold(s)",
                                     degenerate_note.empty() ? "" : ", ", K, degenerate_folds);
    if (mean > best) {
      best = mean;
      r.best_k = K;
    }
  }
  if (r.best_k == 0) {
    r.message = fmt::format("no K in [{}, {}] could be fitted to {} samples", o.k_min, o.k_max, N);
    return r;
  }
  r.message = fmt::format("K = {} (held-out log-likelihood {:.4f} per sample, {}-fold)", r.best_k,
                          best, folds);
  if (!degenerate_note.empty()) r.message += "; " + degenerate_note;
  if (o.refit) r.fit = fitGmm(X, r.best_k, o.em);
  return r;
}

}  // namespace stentsew::learn
