#!/usr/bin/env bash
# Times the whole `stentsew learn` of the shipped demonstrations (5 primitives, 5-fold CV
# over K = 2..12, EM refit, GMR at 20 Hz, file written) and prints the median of the runs.
# Target (issue 4): <= 2 s. Uses hyperfine when installed (its median), else a shell loop.
# Usage: bash tests/bench/learn_bench.sh [build-dir] [runs] [demos-dir]
set -euo pipefail
build=${1:-build}
runs=${2:-7}
here=$(cd "$(dirname "$0")" && pwd)
demos=${3:-"$here/../../demos"}
bin="$build/stentsew"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmd="$bin -q learn $demos -o $tmp/primitives.yaml"

$cmd  # warm-up, and fail early if learn fails
if command -v hyperfine >/dev/null; then
  hyperfine --warmup 1 --runs "$runs" --export-json "$tmp/h.json" "$cmd" >/dev/null
  median=$(python3 -c "import json,sys; print(json.load(open('$tmp/h.json'))['results'][0]['median'])")
else
  times=()
  for ((i = 0; i < runs; ++i)); do
    t0=$(date +%s.%N)
    $cmd
    t1=$(date +%s.%N)
    times+=("$(echo "$t1 - $t0" | bc -l)")
  done
  median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}')
fi
printf 'stentsew learn %s (%d runs): median %.3f s wall (target <= 2 s)\n' "$demos" "$runs" "$median"
