#!/usr/bin/env bash
# Installs the Debian packages the project needs (a no-op when they are all
# present), then configures and builds into build/. Sourced by main.sh and test.sh.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# ParaView 5.11 and what its CMake config needs (see the README), Eigen, libusb,
# umockdev, a display for offscreen rendering, the Python the tests use, and Blender
# (the real client of the BVH test).
packages=(
  cmake ninja-build g++ pkg-config
  paraview paraview-dev python3-paraview
  qtbase5-dev libqt5svg5-dev qttools5-dev libqt5opengl5-dev libopenmpi-dev
  libdouble-conversion-dev liblz4-dev libutfcpp-dev libglew-dev libboost-dev
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libswresample-dev
  libgdal-dev libhdf5-dev libnetcdf-dev libtiff-dev libpng-dev libjpeg-dev
  libfreetype-dev libexpat1-dev libxml2-dev liblzma-dev zlib1g-dev libtheora-dev
  libgl2ps-dev libx11-dev libgl-dev libxt-dev
  qtxmlpatterns5-dev-tools
  libeigen3-dev nlohmann-json3-dev libusb-1.0-0-dev umockdev libumockdev-dev
  libgtest-dev libbenchmark-dev
  clang libclang-rt-14-dev ccache
  xvfb xauth python3-numpy python3-scipy python3-h5py python3-matplotlib python3-pil
  blender
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "[setup] installing: ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq "${missing[@]}"
else
  echo "[setup] all Debian packages present"
fi

# Node's npm for the official BIDS validator (below); Debian's when there is none.
if ! command -v npm >/dev/null 2>&1; then
  echo "[setup] installing nodejs and npm (for the BIDS validator)"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq nodejs npm ||
    echo "[setup] nodejs/npm could not be installed: the BIDS validator test will skip"
fi

build="${IMU_BUILD_DIR:-$here/build}"
# Paths inside the clone are hashed relative to it, so another clone's objects are reused.
export CCACHE_BASEDIR="$here" CCACHE_NOHASHDIR=true
if [ ! -f "$build/build.ninja" ]; then
  # ccache: a fresh clone (CI) rebuilds only what changed since the last build on this machine.
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache
fi
cmake --build "$build" -j "$(nproc)"

# The official BIDS validator (npm bids-validator 1.15) into the build tree, for the test
# that checks every dataset the project writes (pvpython.test_bids_validator).
if command -v npm >/dev/null 2>&1 && [ ! -x "$build/bids-validator/node_modules/.bin/bids-validator" ]; then
  npm install --prefix "$build/bids-validator" --no-audit --no-fund --loglevel=error bids-validator@1.15.0 ||
    echo "[setup] the BIDS validator could not be installed: its test will skip"
fi

# The fuzz targets: a separate clang build (ASan + UBSan + libFuzzer) in
# build-fuzz/, whose binaries the short fuzz runs of the tests use.
"$here/Scripts/fuzz.sh" build
