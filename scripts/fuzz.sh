#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (build-fuzz/) and runs each for SECONDS (default 20)
# from its committed seed corpus in fuzz/corpus/NAME. New crashes land in build-fuzz/crashes/.
# Usage: bash scripts/fuzz.sh [SECONDS] [NAME...]
# The long run (docs/reliability.md): FUZZ_SEED=0 bash scripts/fuzz.sh 600, ten minutes per parser.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
seconds=${1:-20}  # FUZZ_SEED=0 picks a random seed; the default 1 makes CI reproducible
shift || true
names=("$@")
[ ${#names[@]} -eq 0 ] && names=(coeffs_json scene_json volume_file obj gltf envmap)
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPRTLIGHT_BUILD_GL=OFF -DPRTLIGHT_BUILD_BAKE=OFF -DPRTLIGHT_BUILD_TESTS=OFF -DPRTLIGHT_BUILD_BENCH=OFF -DPRTLIGHT_BUILD_TOOLS=OFF \
    -DPRTLIGHT_BUILD_FUZZERS=ON -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined"
fi
cmake --build build-fuzz --parallel "$(nproc)"
mkdir -p build-fuzz/crashes
for name in "${names[@]}"; do
  work=build-fuzz/corpus-$name
  mkdir -p "$work"
  echo "fuzz_$name: ${seconds}s"
  # The committed regression inputs (fuzz/regressions/NAME, also replayed by CTest) seed it too.
  seeds=(fuzz/corpus/$name)
  [ -d fuzz/regressions/$name ] && seeds+=(fuzz/regressions/$name)
  ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ./build-fuzz/fuzz/fuzz_$name -max_total_time="$seconds" -seed="${FUZZ_SEED:-1}" -max_len=65536 -rss_limit_mb=4096 \
    -artifact_prefix=build-fuzz/crashes/$name- -print_final_stats=1 "$work" "${seeds[@]}" 2>&1 | \
    grep -E 'stat::number_of_executed_units|stat::peak_rss|ERROR|SUMMARY|crash-|Done|DONE' || true
  # slow-unit-* files are warnings (inputs slower than 10 s), not failures.
  found=0
  for kind in crash oom timeout leak; do
    compgen -G "build-fuzz/crashes/$name-$kind-*" >/dev/null && found=1
  done
  if [ "$found" = 1 ]; then
    echo "fuzz_$name found a crash: build-fuzz/crashes/" >&2
    exit 1
  fi
done
echo "fuzzing: ${#names[@]} passed, 0 failed"
