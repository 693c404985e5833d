#!/usr/bin/env bash
# The multithreaded parts under ThreadSanitizer (build-tsan/): projection, Haar, bake, lookups
# (the module test binaries, incl. 10^6 concurrent lookups), the CLI's bakes, and cpu_ref's tiled
# renderer (prtlight_gl_tests' cpu_ref case). Called by .ci/run after the ASan pass.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f build-tsan/CMakeCache.txt ]; then
  cmake -S . -B build-tsan "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DPRTLIGHT_BUILD_BENCH=OFF \
    -DCMAKE_CXX_FLAGS="-fsanitize=thread" -DCMAKE_C_FLAGS="-fsanitize=thread" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=thread" -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=thread"
fi
cmake --build build-tsan --parallel "$(nproc)" --target prtlight_test_binaries prtlight_cli
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/scripts/tsan.supp"
export PRTLIGHT_CONCURRENT_LOOKUPS=1000000
# TextureMemoryStaysUnderTheCacheLimit decodes and pages a 2048^2 texture through a 1 MB cache:
# more than 15 minutes under TSan for a memory bound, not a threading question (plain and ASan run it).
ctest --test-dir build-tsan --output-on-failure --parallel "$(nproc)" --timeout 1800 -E 'install_consumer|web_browser|CliRealRoom|Gl|RenderScenes|demo_main_job|viewer_under_xvfb|TextureMemoryStaysUnderTheCacheLimit'
