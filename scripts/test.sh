#!/usr/bin/env bash
# scripts/test.sh: what CI runs (.ci/run): install the missing Debian packages
# (scripts/install-deps.sh), start a single-node Slurm (scripts/slurm-local.sh, stopped on
# exit), then build and test isohyp five times, each build through
# scripts/build.sh (warnings as errors, IH_WERROR=ON; ccache when installed):
#   1. GCC, Release (-O3): every ctest test: "unit" (tests/unit/test_*.c) and "data" (the
#      tests/*/test_*.sh scripts: the isohyp program on ../shared data, the server's API
#      and the web app in headless Chromium, the installed binary from a temporary prefix
#      in tests/install/); the benchmarks (bench/) are built in this build only;
#   2. GCC, the default build type (RelWithDebInfo): the unit tests;
#   3. clang, Release: the unit tests;
#   4. GCC, Debug + ASan/UBSan (IH_SANITIZE): the unit tests;
#   5. clang, RelWithDebInfo with the libFuzzer/ASan/UBSan instrumentation (IH_FUZZ), when
#      fuzz/ has targets: the unit tests and the "fuzz" tests: each target replays its
#      seed corpus (fuzz/corpus/), fuzz_las_file and fuzz_copc also the shared lidar
#      files, fuzz_omap the shared .omap files (fuzz/CMakeLists.txt).
# Each step prints its wall time; the first failure stops the script (set -e).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# A single-node Slurm on loopback (scripts/slurm-local.sh) for the tests that submit jobs
# (tests/cluster/); stopped at the end unless it was running before.
slurm_started=""
if ! bash scripts/slurm-local.sh status 2>/dev/null; then
  bash scripts/slurm-local.sh start >/dev/null
  slurm_started=1
fi
trap '[ -z "$slurm_started" ] || bash scripts/slurm-local.sh stop' EXIT
j=$(nproc)
t0=$SECONDS
step() { # NAME COMMAND...: run and time one step
  local name=$1 s=$SECONDS; shift
  echo "== scripts/test.sh: $name" >&2
  "$@"
  echo "== scripts/test.sh: $name: $((SECONDS - s)) s" >&2
}
ctest_in() { (cd "$1" && shift && ctest --output-on-failure -j "$j" "$@"); }

step "1 build gcc Release" env CC=gcc CXX=g++ bash scripts/build.sh build-release -DCMAKE_BUILD_TYPE=Release
step "1 test gcc Release (all)" ctest_in build-release
step "2 build gcc RelWithDebInfo" env CC=gcc CXX=g++ bash scripts/build.sh build -DIH_BENCH=OFF
step "2 test gcc RelWithDebInfo (unit)" ctest_in build -L unit
step "3 build clang Release" env CC=clang CXX=clang++ bash scripts/build.sh build-clang -DCMAKE_BUILD_TYPE=Release -DIH_BENCH=OFF
step "3 test clang Release (unit)" ctest_in build-clang -L unit
step "4 build gcc Debug + ASan/UBSan" env CC=gcc CXX=g++ bash scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=Debug -DIH_SANITIZE=ON -DIH_BENCH=OFF
step "4 test gcc Debug + ASan/UBSan (unit)" ctest_in build-asan -L unit
if [ -d fuzz ] && ls fuzz/fuzz_*.c >/dev/null 2>&1; then
  step "5 build clang RelWithDebInfo + fuzz" env CC=clang CXX=clang++ bash scripts/build.sh build-fuzz -DIH_FUZZ=ON -DIH_BENCH=OFF
  step "5 test clang RelWithDebInfo + fuzz (unit, fuzz)" ctest_in build-fuzz -L 'unit|fuzz'
fi
echo "== scripts/test.sh: all passed in $((SECONDS - t0)) s" >&2
