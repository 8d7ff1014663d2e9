#!/usr/bin/env bash
# The experiments of issue 6 (the paper's Section IV) on the built-in simulated cell with
# the default noise model (share/sim/noise.yaml):
#   1. needle puncture (Table II): the learned P1 reproduced from the table's six initial
#      needle poses in driver A -> puncture error per trial and mean (paper: 0.48 mm);
#   2. sewing designs A, B, C, D with the paper's attempt counts 18, 28, 18, 60 (compiled
#      without retries, so one attempt per stitch; D's 60 on two grafts of its 36 slots)
#      -> success rate, stitch size, causes;
#   3. the same seeds without needle detection (markers only) and as record-and-replay.
# Usage: bash tests/bench/sew_experiments.sh [build-dir] [out-dir] [modes...]
# DESIGNS="A B" limits the designs (default A B C D); PUNCTURE=0 skips experiment 1;
# ATTEMPTS="A=40" sets a design's attempt count (A=40: the whole of design A's graft, its
# second ring of slots 20-39 too, which the paper's 18 do not reach).
# JOBS=N runs N lanes side by side (default: one per core), each with its share of the
# designs (by attempt count) and the image processing on one thread per run (--threads 1).
# Results: OUT/summary.md (the tables in the README), one report folder per run, and the
# wall time of the whole experiment on the last line.
set -euo pipefail
build=${1:-build}
out=${2:-$build/experiments}
shift $(( $# > 2 ? 2 : $# )) || true
modes=("$@")
[ ${#modes[@]} -gt 0 ] || modes=(full no-needle-detection replay)
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin="$build/stentsew"
jobs=${JOBS:-$(nproc 2>/dev/null || echo 1)}
[ "$jobs" -ge 1 ] || jobs=1
threads=()
[ "$jobs" -eq 1 ] || threads=(--threads 1)
start_all=$(date +%s.%N)
mkdir -p "$out"
"$bin" -q learn "$root/demos" -o "$out/primitives.yaml"
declare -A attempts=([A]=18 [B]=28 [C]=18 [D]=60)
for kv in ${ATTEMPTS:-}; do attempts[${kv%%=*}]=${kv#*=}; done
read -r -a designs <<< "${DESIGNS:-A B C D}"
for d in "${designs[@]}"; do
  if [ ! -f "$out/$d.program.yaml" ]; then
    "$bin" -q design "$root/designs/$d.yaml" -o "$out/$d.stl"
    "$bin" -q plan "$out/$d.stl" -o "$out/$d.plan.yaml" --truth "$out/$d.truth.yaml"
    "$bin" -q compile "$out/$d.plan.yaml" "$out/primitives.yaml" -o "$out/$d.program.yaml" --retries 0
  fi
done
# 1. Needle puncture: Table II's initial poses (theta_x, theta_y, theta_z in deg, X in mm).
puncture() {
  local poses=("-1 -1.00 0 8.51" "0 0.41 -9.39 -0.12" "-2 0.12 -0.99 1.50" "1 1.17 6.49 10.0" "-2 -2.88 21.00 7.43"
               "-3 -2.00 6.00 13.53")
  local i x tx ty tz dir
  for i in "${!poses[@]}"; do
    read -r x tx ty tz <<< "${poses[$i]}"
    dir="$out/puncture-$((i + 1))"
    rm -rf "$dir"
    "$bin" run "$out/A.program.yaml" --puncture-only --stitches 1 --seed $((100 + i)) "${threads[@]}" \
      --sim-needle-offset "$x" "$tx" "$ty" "$tz" --report "$dir" > "$dir.log" 2>&1 || true
  done
}
do_puncture=0
if [[ " ${modes[*]} " == *" full "* ]] && [ "${PUNCTURE:-1}" != 0 ]; then do_puncture=1; fi
# 2 and 3. Sewing, per mode and design. A design with fewer slots than its attempt count
# (D: 36 slots, 60 attempts) is sewn on further grafts of the same design, each a run of
# its own (OUT/MODE-D, OUT/MODE-D-2, ...) seeded 7, 107, ...
sew_graft() {  # mode design dir stitches first-seed
  local mode=$1 d=$2 dir=$3 n=$4 seed=$5 restarts=0 done_n resume
  rm -rf "$dir" "$dir.log"
  mkdir -p "$dir"
  # A run that aborts (the needle lost: an operator would re-thread it) is resumed from its
  # journal with the next seed until the graft's stitch count is reached; the number of
  # such restarts is reported.
  while :; do
    done_n=$(grep -c '^- ' "$dir/journal.yaml" 2>/dev/null || true)
    [ "${done_n:-0}" -lt "$n" ] || break
    resume=()
    [ -f "$dir/journal.yaml" ] && resume=(--resume "$dir/journal.yaml")
    "$bin" run "$out/$d.program.yaml" --mode "$mode" --stitches $((n - ${done_n:-0})) --seed "$seed" "${threads[@]}" \
      --report "$dir" "${resume[@]}" >> "$dir.log" 2>&1 && break
    restarts=$((restarts + 1))
    seed=$((seed + 1))
    [ "$restarts" -lt "$n" ] || break
  done
  echo "$restarts" > "$dir/restarts"
}
lane() {  # designs...: every mode's runs of them, one after the other
  local mode d start slots left graft n dir
  for mode in "${modes[@]}"; do
    for d in "$@"; do
      start=$(date +%s.%N)
      slots=$(grep -c '^  - index: ' "$out/$d.program.yaml")
      left=${attempts[$d]}
      graft=1
      rm -rf "$out/$mode-$d" "$out/$mode-$d"-[0-9]*
      while [ "$left" -gt 0 ]; do
        n=$(( left < slots ? left : slots ))
        dir="$out/$mode-$d"
        [ "$graft" -eq 1 ] || dir="$out/$mode-$d-$graft"
        sew_graft "$mode" "$d" "$dir" "$n" $((7 + 100 * (graft - 1)))
        echo "$mode $d graft $graft: $(tail -1 "$dir.log"), $(cat "$dir/restarts") restart(s)"
        left=$((left - n))
        graft=$((graft + 1))
      done
      echo "$mode $d: $(echo "$(date +%s.%N) - $start" | bc) s"
    done
  done
}
# The designs shared out over the lanes, the most attempts first to the least loaded lane;
# the puncture trials (~ 3 attempts' time) to the least loaded one after that.
declare -a lane_designs lane_load
for ((i = 0; i < jobs; i++)); do lane_designs[i]=""; lane_load[i]=0; done
least() {
  local i best=0
  for ((i = 1; i < jobs; i++)); do [ "${lane_load[i]}" -lt "${lane_load[best]}" ] && best=$i; done
  echo "$best"
}
for d in $(for d in "${designs[@]}"; do echo "${attempts[$d]} $d"; done | sort -k1,1nr -k2 | cut -d' ' -f2); do
  i=$(least)
  lane_designs[i]+=" $d"
  lane_load[i]=$((lane_load[i] + attempts[$d]))
done
puncture_lane=$(least)
pids=()
for ((i = 0; i < jobs; i++)); do
  (
    if [ "$do_puncture" -eq 1 ] && [ "$i" -eq "$puncture_lane" ]; then puncture; fi
    if [ -n "${lane_designs[i]// /}" ]; then lane ${lane_designs[i]}; fi
  ) &
  pids+=($!)
done
failed=0
for p in "${pids[@]}"; do wait "$p" || failed=1; done
[ "$failed" -eq 0 ] || { echo "sew_experiments: a lane failed" >&2; exit 1; }
/usr/bin/python3 "$here/sew_summary.py" "$out" "${modes[@]}" | tee "$out/summary.md"
echo "all runs: $(echo "$(date +%s.%N) - $start_all" | bc) s wall, $jobs lane(s)"
