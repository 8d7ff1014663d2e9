#!/usr/bin/env bash
# Runs the benchmarks (medians of 5 repetitions) and times whole commands with hyperfine
# when it is installed. Usage: bash tests/bench/run.sh [build-dir]
set -euo pipefail
build=${1:-build}
here=$(cd "$(dirname "$0")" && pwd)
args=(--benchmark_repetitions=5 --benchmark_report_aggregates_only=true)
for b in bench_plan bench_ik bench_gmm bench_demo bench_vision bench_tracking bench_needle \
         bench_render bench_sim bench_compile; do
  [ -x "$build/tests/bench/$b" ] && "$build/tests/bench/$b" "${args[@]}"
done
bash "$here/learn_bench.sh" "$build"
# EM against scikit-learn (Debian python3-sklearn; setup.sh bench installs it).
/usr/bin/python3 "$here/gmm_sklearn.py" "$build" --reps 7
if command -v hyperfine >/dev/null; then
  tmp=$(mktemp -d)
  "$build/stentsew" -q design "$here/../../designs/S20.yaml" -o "$tmp/S20.stl"
  "$build/stentsew" -q design "$here/../../designs/A.yaml" -o "$tmp/A1M.stl" --resolution 0.000227
  hyperfine --warmup 1 --runs 5 \
    "$build/stentsew -q plan $tmp/S20.stl -o $tmp/S20.plan.yaml --no-trajectory" \
    "$build/stentsew -q plan $tmp/S20.stl -o $tmp/S20.plan.yaml" \
    "$build/stentsew -q plan $tmp/A1M.stl -o $tmp/A1M.plan.yaml --no-trajectory"
  rm -rf "$tmp"
fi
