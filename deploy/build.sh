#!/usr/bin/env bash
# Configures and builds rimp into ./build (Release). Extra arguments go to CMake, e.g.
#   deploy/build.sh -DRIMP_SANITIZE=ON      (set RIMP_BUILD_DIR=build-asan to keep both)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${RIMP_BUILD_DIR:-$top/build}
jobs=${RIMP_JOBS:-2}
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j "$jobs"
