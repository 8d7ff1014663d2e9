#!/usr/bin/python3
"""Cross-check of lib/learn's EM against scikit-learn's GaussianMixture.

For each problem size (N samples of 7-D demonstration-like data, K components) the C++
driver bench_gmm_fit writes the data and its k-means++ initial GMM, then fits EM from it
for exactly ITER iterations (tolerance 0), timing each fit. This script fits the same data
from the same initialisation with sklearn.mixture.GaussianMixture(covariance_type='full',
tol=0, max_iter=ITER, reg_covar=REG, weights_init/means_init/precisions_init), so both run
the same number of E and M steps, and compares the final mean log-likelihood per sample
(relative difference, must be <= 1e-6) and the median fit time over the repetitions: wall
time, and process CPU time (sklearn's BLAS may use several threads: its CPU time is then the
larger; a loaded machine inflates wall times but less so CPU times). For a quiet
single-thread comparison run with OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1.

sklearn's reg_covar is absolute (squared data units). The C++ default is relative
(reg * the column's variance); for that mode sklearn is given the standardised data
X / s (s the column standard deviations, ddof 0) with the initial model transformed
alike, and its log-likelihood is mapped back: log p(x) = log p_s(x / s) - sum log s.

Usage: /usr/bin/python3 tests/bench/gmm_sklearn.py [BUILD_DIR] [--reps R] [--iter I]
Exit status 1 if any log-likelihood differs by more than 1e-6 relative.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np
import sklearn
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture


def run_driver(binary, workdir, n, k, iterations, reps, seed, mode, reg):
    out = subprocess.run([binary, workdir, str(n), str(k), str(iterations), str(reps),
                          str(seed), mode, repr(reg)], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def load(workdir, d=7):
    X = np.loadtxt(os.path.join(workdir, "X.csv"), delimiter=",")
    init = np.atleast_2d(np.loadtxt(os.path.join(workdir, "init.csv"), delimiter=","))
    weights = init[:, 0]
    means = init[:, 1:1 + d]
    covariances = init[:, 1 + d:].reshape(-1, d, d)
    return X, weights, means, covariances


def sklearn_fit(X, weights, means, covariances, iterations, reg, reps):
    precisions = np.linalg.inv(covariances)
    precisions = 0.5 * (precisions + np.transpose(precisions, (0, 2, 1)))
    times, cpu_times, gm = [], [], None
    for _ in range(reps):
        gm = GaussianMixture(n_components=len(weights), covariance_type="full", tol=0.0,
                             reg_covar=reg, max_iter=iterations, n_init=1,
                             init_params="random_from_data", weights_init=weights,
                             means_init=means, precisions_init=precisions, random_state=0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            c0, t0 = time.process_time(), time.perf_counter()
            gm.fit(X)
            times.append(time.perf_counter() - t0)
            cpu_times.append(time.process_time() - c0)
    return gm.score(X), gm.n_iter_, times, cpu_times


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("build", nargs="?", default=os.path.join(here, "..", "..", "build"))
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--iter", type=int, default=100)
    ap.add_argument("--reg", type=float, default=1e-6)
    args = ap.parse_args()
    binary = os.path.join(args.build, "tests", "bench", "bench_gmm_fit")
    cases = [(500, 2), (500, 6), (1000, 2), (1000, 6), (1000, 12), (1500, 6), (1500, 12)]
    print(f"scikit-learn {sklearn.__version__}, numpy {np.__version__}; {args.iter} EM "
          f"iterations per fit, medians of {args.reps} fits, reg {args.reg:g}")
    print(f"{'mode':9} {'N':>5} {'K':>3} {'loglik C++':>16} {'loglik sklearn':>16} "
          f"{'rel diff':>9} {'C++ ms':>8} {'sklearn ms':>10} {'ratio':>6} {'CPU ratio':>9}")
    worst, ratios, cpu_ratios = 0.0, [], []
    with tempfile.TemporaryDirectory() as workdir:
        for mode in ("absolute", "relative"):
            for seed, (n, k) in enumerate(cases, start=1):
                cpp = run_driver(binary, workdir, n, k, args.iter, args.reps, seed, mode, args.reg)
                X, w, m, S = load(workdir)
                shift = 0.0
                if mode == "relative":
                    s = X.std(axis=0)
                    s[s == 0] = 1.0
                    X, m = X / s, m / s
                    S = S / np.outer(s, s)[None, :, :]
                    shift = -np.log(s).sum()
                ll, n_iter, times, cpu_times = sklearn_fit(X, w, m, S, args.iter, args.reg, args.reps)
                ll += shift
                assert n_iter == cpp["iterations"], (n_iter, cpp["iterations"])
                rel = abs(cpp["mean_log_likelihood"] - ll) / abs(ll)
                worst = max(worst, rel)
                t_cpp = statistics.median(cpp["times"]) * 1e3
                t_sk = statistics.median(times) * 1e3
                ratios.append(t_sk / t_cpp)
                cpu_ratio = statistics.median(cpu_times) / statistics.median(cpp["cpu_times"])
                cpu_ratios.append(cpu_ratio)
                print(f"{mode:9} {n:5d} {k:3d} {cpp['mean_log_likelihood']:16.10f} {ll:16.10f} "
                      f"{rel:9.2e} {t_cpp:8.3f} {t_sk:10.3f} {t_sk / t_cpp:6.1f} {cpu_ratio:9.1f}")
    print(f"worst relative log-likelihood difference {worst:.2e} (limit 1e-6); "
          f"time ratio sklearn / C++: median {statistics.median(ratios):.1f}, "
          f"min {min(ratios):.1f}; CPU time ratio: median {statistics.median(cpu_ratios):.1f}, "
          f"min {min(cpu_ratios):.1f}")
    return 0 if worst <= 1e-6 else 1


if __name__ == "__main__":
    sys.exit(main())
