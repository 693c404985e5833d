#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/), called by
# .ci/run after the plain suite. Leak checking is off for the GL tests only, because Mesa's
# llvmpipe keeps global allocations alive until exit.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f build-asan/CMakeCache.txt ]; then
  cmake -S . -B build-asan "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DPRTLIGHT_BUILD_BENCH=OFF \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
    -DCMAKE_C_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined"
fi
# What the suite runs, not the demo (its main job is plain-stage only) and the other samples.
cmake --build build-asan --parallel "$(nproc)" --target prtlight_test_binaries prtlight_cli prtlight_viewer
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export PRTLIGHT_CONCURRENT_LOOKUPS=10000000
# The install/consumer test builds a separate project without the sanitizer runtime: skipped here.
# The main job (demo_main_job, 75 s plain, minutes under ASan) runs in the plain stage only: its
# bake, renderers and reference are each under ASan through their own tests.
ctest --test-dir build-asan --output-on-failure --parallel "$(nproc)" --timeout 900 -E 'install_consumer|web_browser|CliRealRoom|Gl|RenderScenes|CpuRef|demo_main_job|viewer_under_xvfb'
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
  ctest --test-dir build-asan --output-on-failure --parallel "$(nproc)" --timeout 900 -R 'Gl|RenderScenes|CpuRef|viewer_under_xvfb'
