#!/usr/bin/env bash
# Installs what is missing, configures, builds with warnings as errors and runs every test.
# Usage: scripts/test.sh [extra ctest arguments]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

scripts/setup.sh

build=${DRIVECAL_BUILD_DIR:-build/test}
jobs=${DRIVECAL_JOBS:-2}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDRIVECAL_WERROR=ON \
  -DDRIVECAL_BUILD_TESTS=ON -DDRIVECAL_BUILD_BENCHMARKS=ON
cmake --build "$build" -j "$jobs"

echo "== formatting (clang-format)"
scripts/format.sh --check

if [[ -x scripts/fuzz.sh ]]; then
  echo "== fuzzing briefly (scripts/fuzz.sh)"
  DRIVECAL_FUZZ_SECONDS=${DRIVECAL_FUZZ_SECONDS:-10} scripts/fuzz.sh
fi

echo "== tests (ctest)"
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 600 "$@"
