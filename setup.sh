#!/usr/bin/env bash
# Installs the Debian packages the build needs (only those missing), then
# configures and builds the toolkit in build/ (Release). Idempotent.
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(
  cmake g++ make pkg-config
  libeigen3-dev            # Eigen 3.4: GP kernel algebra
  libhwy-dev               # Google Highway: SIMD kernels dispatched at run time
  libboost-dev             # Boost.Math (normal quantiles), Boost.Random
  libboost-program-options-dev
  nlohmann-json3-dev       # intersection.json
  libceres-dev             # Ceres 2.1: the smoothed fit
  libnlopt-cxx-dev         # NLopt 2.7 (C++ API): fundamental-diagram calibration
  libgtest-dev             # GoogleTest
  libbenchmark-dev         # Google Benchmark
  sumo                     # SUMO 1.15: libsumocpp, netconvert
  sumo-tools               # SUMO_HOME data and SUMOConfig.cmake
  libtorch-dev             # LibTorch 1.13 (CPU): the offline RL learners in rl/
  libopenblas0-pthread     # BLAS for LibTorch; the ATLAS default is ~1.7x slower
  libopenmpi-dev openmpi-bin  # Open MPI: d2tsc label across ranks (mpirun)
  python3-pandas           # tests: every CSV output reads with pandas.read_csv defaults
  python3-numpy            # experiments/numpy_peer.py: the peer benchmark (issue 19)
  python3-scipy python3-matplotlib  # experiments/*_report.py: intervals and SVG plots
  chromium                 # headless rendering test of the HTML report
  clang libclang-rt-14-dev # libFuzzer and the sanitizers (experiments/fuzz.sh)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} packages present"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j"$(nproc)" >> build.log 2>&1 || { tail -50 build.log; exit 1; }
echo "setup: built build/apps/d2tsc (log: build.log)"
