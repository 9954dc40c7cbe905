#!/usr/bin/env bash
# Builds every libFuzzer target with clang and runs each for a while.
#   DRIVECAL_FUZZ_SECONDS=10 scripts/fuzz.sh            # what scripts/test.sh does
#   DRIVECAL_FUZZ_SECONDS=3600 scripts/fuzz.sh fuzz_nc_parser   # one target, long
# Corpora grow in build/fuzz/corpus/<target> (seeded from fuzz/<module>/corpus/ when present);
# crashes are written to build/fuzz/crashes/ and make this script fail.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds=${DRIVECAL_FUZZ_SECONDS:-20}
build=build/fuzz
if ! command -v clang++-14 >/dev/null; then
  echo "fuzz: clang++-14 missing (scripts/setup.sh installs it)" >&2
  exit 1
fi
CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDRIVECAL_BUILD_FUZZERS=ON -DDRIVECAL_BUILD_TESTS=OFF -DDRIVECAL_BUILD_BENCHMARKS=OFF >/dev/null
mapfile -t targets < <(ninja -C "$build" -t targets all | sed -n 's/^\(fuzz_[A-Za-z0-9_]*\): phony$/\1/p' | sort -u)
if (($# > 0)); then targets=("$@"); fi
if ((${#targets[@]} == 0)); then
  echo "fuzz: no fuzz targets defined"
  exit 0
fi
cmake --build "$build" -j "${DRIVECAL_JOBS:-2}" --target "${targets[@]}"
mkdir -p "$build/crashes"
for t in "${targets[@]}"; do
  exe=$(find "$build/fuzz" -type f -name "$t" -perm -u+x | head -1)
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  seed_dir=$(dirname "$(grep -rl "$t" fuzz/*/CMakeLists.txt | head -1)")/corpus
  [[ -d $seed_dir ]] && cp -n "$seed_dir"/* "$corpus"/ 2>/dev/null || true
  echo "fuzz: $t for ${seconds}s"
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=0 \
    -artifact_prefix="$build/crashes/$t-" "$corpus" 2>"$build/$t.log" || {
    echo "fuzz: $t FAILED (see $build/$t.log and $build/crashes/)" >&2
    tail -40 "$build/$t.log" >&2
    exit 1
  }
  tail -1 "$build/$t.log"
done
echo "fuzz: ${#targets[@]} targets clean"
