#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang + ASan + UBSan) in build-fuzz/ and runs each for a
# fixed time: scripts/fuzz.sh [SECONDS per target, default 30] [target names...]
# Seeds: fuzz/corpus/<target>/ (text and tiny binary files), plus, when a Release build exists,
# a few small images written by `build/bin/sylva synth` for the image target. The growing corpus
# is kept in build-fuzz/corpus/<target>/ between runs; crashes go to build-fuzz/crashes/. Exits
# non-zero when a target finds a crash, a leak, a timeout (> 10 s per input) or RSS > 2 GB.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(calibration disparity frame_dataset image manifest model params point_cloud scene)

compiler=$(command -v clang++ || command -v clang++-14 || true)
[ -n "$compiler" ] || { echo "fuzz: clang++ not found (Debian: apt-get install clang)"; exit 1; }
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -DNDEBUG" \
  -DCMAKE_CXX_COMPILER="$compiler" -DSYLVA_FUZZ=ON -DSYLVA_UNITY_BUILD=ON -DSYLVA_BUILD_TESTS=OFF \
  -DSYLVA_BUILD_BENCH=OFF -DSYLVA_BUILD_TOOLS=OFF -DSYLVA_BUILD_EXAMPLES=OFF -DSYLVA_BUILD_PYTHON=OFF \
  "${launcher[@]}" >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target sylva_fuzz

# The targets write each input to a scratch file; a RAM disk keeps that cheap.
scratch_root=/tmp
[ -d /dev/shm ] && [ -w /dev/shm ] && scratch_root=/dev/shm
export TMPDIR=$(mktemp -d "$scratch_root/sylva_fuzz.XXXXXX")
trap 'rm -rf "$TMPDIR"' EXIT
mkdir -p build-fuzz/crashes
status=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/corpus/$t
  mkdir -p "$corpus"
  [ -d "fuzz/corpus/$t" ] && cp -n fuzz/corpus/"$t"/* "$corpus"/ 2>/dev/null || true
  if [ "$t" = image ] && [ -x build/bin/sylva ] && [ -z "$(ls -A "$corpus")" ]; then
    build/bin/sylva synth --count 1 --size 12x9 --out "$TMPDIR/seed" -q >/dev/null 2>&1 &&
      cp "$TMPDIR"/seed/*.png "$corpus"/ || true
  fi
  dict=()
  case $t in
    manifest) dict=(-dict=fuzz/manifest.dict) ;;
    point_cloud) dict=(-dict=fuzz/point_cloud.dict) ;;
  esac
  log=build-fuzz/$t.log
  if build-fuzz/bin/sylva_fuzz_"$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
      -artifact_prefix=build-fuzz/crashes/"$t"- -print_final_stats=1 "${dict[@]}" "$corpus" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    echo "fuzz: $t: $runs inputs in ${seconds} s, no finding"
  else
    echo "fuzz: $t: FAILED (see $log and build-fuzz/crashes/)"
    grep -m5 -E 'ERROR|SUMMARY|Test unit written' "$log" || true
    status=1
  fi
done
exit $status
