#pragma once
// Choice of the number of GMM components K by k-fold cross-validation (the paper uses five
// folds): for each K in [k_min, k_max] the samples are split into `folds` parts (one
// seeded shuffle shared by all K), a GMM is fitted by EM on all parts but one and scored by
// the mean log-likelihood per sample of the held-out part, averaged over the folds.
// With groups (e.g. the demonstration each sample comes from), whole groups are shuffled
// and dealt into the folds instead, so that no group is in a training and a test part at
// once: samples of one trial are near-duplicates of each other along the trial (and DTW
// makes trials similar), so a sample-wise split scores how well a model interpolates
// within the training trials rather than how it predicts a new demonstration.
// Data matrices are N x D.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "learn/em.hpp"

namespace stentsew::learn {

struct CvOptions {
  int k_min = 2, k_max = 12, folds = 5;
  EmOptions em;          // em.seed seeds the fold shuffle as well as k-means++
  bool refit = true;     // fit best_k on all of X into CvResult::fit
  // Worker threads for the (K, fold) fits; 0: one per hardware thread. The result is the
  // same for any number.
  int threads = 0;
  // Optional, one label per row of X: folds by group (min(folds, number of groups) folds;
  // fold f holds the groups at positions [f G / F, (f + 1) G / F) of the seeded shuffle).
  std::vector<int> groups;
};

struct CvResult {
  int best_k = 0;  // the K of the highest held-out log-likelihood; 0 if no K could be fitted
  std::vector<int> ks;
  // Per K: mean over folds of the held-out mean log-likelihood per sample; -inf when a
  // fold could not be fitted at all (fewer training samples, or distinct ones, than K).
  std::vector<double> held_out_log_likelihood;
  std::vector<double> held_out_standard_error;  // per K, of that mean over the folds
  std::vector<int> degenerate_folds;             // per K, folds whose fit was Degenerate
  EmResult fit;         // best_k fitted on all of X (when refit)
  std::string message;  // summary, and which K had degenerate folds
};

// Throws std::invalid_argument for an empty or non-finite X, k_min < 1, k_max < k_min,
// folds < 2, more folds than samples, threads < 0, groups not one per row, or fewer than
// 2 distinct groups.
CvResult selectComponentCount(const Eigen::MatrixXd& X, const CvOptions& options = {});

}  // namespace stentsew::learn
