#!/usr/bin/env bash
# stentsew set-up: installs the Debian 12 packages the build needs (idempotent; apt-get
# as root, or through sudo), builds in ./build (Release), then runs what was asked:
#   bash setup.sh          install + build
#   bash setup.sh demo     ... then the main job: design A -> mesh -> plan -> learn -> compile
#   bash setup.sh test     ... then every unit and end-to-end test (ctest)
#   bash setup.sh bench    ... then the benchmarks in tests/bench
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake pkg-config
  libeigen3-dev                         # all linear algebra
  libcgal-dev libgmp-dev libmpfr-dev    # mesh validation/repair, triangulation, self-intersection tests
  libboost-dev
  libassimp-dev                         # mesh file input/output (STL, OBJ, PLY, ...)
  libnlopt-cxx-dev                      # inverse kinematics
  liburdfdom-dev                        # robot models (URDF)
  libyaml-cpp-dev                       # every YAML file
  libcli11-dev                          # command line
  libfmt-dev                            # formatted output
  libssl-dev                            # SHA-256 of input files (OpenSSL libcrypto)
  libopencv-dev libopencv-contrib-dev   # vision: camera model, ArUco, KLT, PnP, image IO, rendering
  libgtest-dev libgmock-dev             # tests
  libbenchmark-dev                      # micro-benchmarks
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"

case "${1:-build}" in
  build) ;;
  demo)
    mkdir -p build/demo
    ./build/stentsew design designs/A.yaml -o build/demo/A.stl
    ./build/stentsew plan build/demo/A.stl -o build/demo/A.plan.yaml --svg build/demo/A.svg \
      --truth build/demo/A.truth.yaml
    ./build/stentsew learn demos -o build/demo/primitives.yaml --plots build/demo/plots
    ./build/stentsew compile build/demo/A.plan.yaml build/demo/primitives.yaml -o build/demo/A.program.yaml
    # Sew the first stitches on the built-in simulated cell (exit 4: the run aborted, which
    # the report explains; see README "Run").
    rm -rf build/demo/run
    ./build/stentsew run build/demo/A.program.yaml --stitches 2 --report build/demo/run || [ $? -eq 4 ]
    ;;
  test) ctest --test-dir build --output-on-failure -j"$jobs" ;;
  bench)
    dpkg-query -W -f='${Status}' python3-sklearn 2>/dev/null | grep -q "install ok installed" || {
      sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
      DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends python3-sklearn
    }
    bash tests/bench/run.sh ;;
  *) echo "usage: bash setup.sh [build|demo|test|bench]" >&2; exit 2 ;;
esac
