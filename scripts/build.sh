#!/usr/bin/env bash
# scripts/build.sh [BUILD_DIR] [cmake options...]: configure and build isohyp (default build/,
# RelWithDebInfo unless an option names another CMAKE_BUILD_TYPE) with warnings as errors
# (IH_WERROR=ON; a plain `cmake` build leaves it off) and through ccache when it is installed.
# The compiler is cmake's choice, or CC/CXX for a new BUILD_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}; shift || true
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIH_WERROR=ON "${launcher[@]}" "$@" >/dev/null
cmake --build "$dir" -j "$(nproc)"
