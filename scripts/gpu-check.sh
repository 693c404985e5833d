#!/usr/bin/env bash
# The GPU check (issue 17), for a machine with an NVIDIA GPU and EGL: builds what it needs, runs
# the render tests on the hardware EGL backend against cpu_ref and the goldens, times a
# 1920x1080 frame of the bunny with 16 spherical lights and per-pixel volume lookup, the GLSL
# lookup's cost per pixel and the GPU cube capture + projection bake rate, and writes
# OUT/summary.md (with the raw JSON beside it). About 5 minutes on 16 cores; a budget of 8.
#
#   bash scripts/gpu-check.sh [OUT]              # default OUT: gpu-check
#   PRTLIGHT_CHECK_GL=egl bash scripts/gpu-check.sh /tmp/dry   # a dry run on llvmpipe
#
# Exit status: 0 when every render test passed, 1 when one failed, 2 when no GPU was found (the
# summary says so). The tests' gate on hardware is twice the software one (render_test.cpp,
# kHardwareGateFactor): GL allows hardware rasterisers other edge samples and rounding.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-gpu-check}
backend=${PRTLIGHT_CHECK_GL:-egl-gpu}
build=${PRTLIGHT_CHECK_BUILD:-build-gpu-check}
mkdir -p "$out"
start=$(date +%s)

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  > "$out/configure.log"
cmake --build "$build" --parallel "$(nproc)" --target prtlight_gl_tests prtlight_bench_render \
  > "$out/build.log"

summary="$out/summary.md"
{
  echo "# GPU check, $(date -u +%Y-%m-%dT%H:%MZ)"
  echo
  echo "Commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), backend \`$backend\`."
  command -v nvidia-smi > /dev/null &&
    nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader |
    sed 's/^/GPU: /'
  echo
} > "$summary"

# 1. Is the backend there? (The context's own description names the device.)
if ! PRTLIGHT_TEST_GL=$backend "$build/gl/prtlight_gl_tests" \
  --gtest_filter='GlContexts.TestContextDescribesItself' > "$out/probe.log" 2>&1; then
  echo "No \`$backend\` context on this machine:" >> "$summary"
  sed 's/^/    /' "$out/probe.log" | tail -5 >> "$summary"
  echo "gpu-check: no $backend context here (see $summary)" >&2
  exit 2
fi
grep '^test context:' "$out/probe.log" >> "$summary" || true
echo >> "$summary"

# 2. The render tests on that backend: the same scenes, cpu_ref and the goldens.
status=0
PRTLIGHT_TEST_GL=$backend "$build/gl/prtlight_gl_tests" \
  --gtest_filter='*RenderScenes*:GlShading.*:GlLayout.*:GlRenderer.*:GlCapture.*:GlContexts.GpuBackendSkipsWithoutGpu' \
  --gtest_output="json:$out/render.json" > "$out/render.log" 2>&1 || status=1
{
  echo "## Render tests on \`$backend\`"
  echo
  grep -E '^\[ +(OK|FAILED|SKIPPED) +\]' "$out/render.log" | sed 's/^/    /' || true
  echo
} >> "$summary"

# 3. Timings: frames with and without the volume, the covered pixels, the capture bake, and the
# relight of a 32^3 transfer volume by compute shader on the EGL GPU device (docs/relighting.md).
PRTLIGHT_GL=$backend "$build/bench/prtlight_bench_render" \
  --benchmark_filter='BM_GpuCheck|BM_RelightTransferVolumeGl/1' \
  --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/bench.json" --benchmark_out_format=json > "$out/bench.log" 2>&1 ||
  status=1
python3 - "$out/bench.json" >> "$summary" << 'PY'
import json, sys
data = json.load(open(sys.argv[1]))
rows = {b["name"]: b for b in data["benchmarks"]}
def median(name):
    b = rows.get(name + "_median")
    return b and b["real_time"], b and b.get("label", "")
print("## Timings (median of 5; frames include the RGBA32F readback)")
print()
print("| figure | value |")
print("|---|---|")
base, label = median("BM_GpuCheckFrame/0/real_time")
vol, _ = median("BM_GpuCheckFrame/1/real_time")
covered = next((b["covered_pixels"] for n, b in rows.items()
                if n.startswith("BM_GpuCheckCoveredPixels")), None)
if base: print(f"| 1920x1080 bunny, 16 spherical lights | {base:.2f} ms ({label}) |")
if vol: print(f"| the same with per-pixel volume lookup | {vol:.2f} ms |")
if base and vol and covered:
    print(f"| GLSL lookup, per covered pixel ({covered:.0f} pixels) | {(vol - base) * 1e6 / covered:.2f} ns |")
bake = rows.get("BM_GpuCheckBake/real_time_median")
if bake: print(f"| cube capture + projection bake, order 3, 6x32^2 | {bake['items_per_second']:.0f} probes/s |")
relight = rows.get("BM_RelightTransferVolumeGl/1/real_time_median")
if relight: print(f"| relight of 32^3 transfer probes (compute shader, order 3, gradients) | {relight['real_time']:.3f} ms |")
PY
echo >> "$summary"
echo "Total time: $(($(date +%s) - start)) s." >> "$summary"
cat "$summary"
exit $status
