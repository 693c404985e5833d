#!/usr/bin/env bash
# Tolerance audit (run by hand, not in CI: one whole suite run, about 10 minutes on 2 cores).
# Runs the test suite of an existing build with PRTLIGHT_TOLERANCE_LOG set, so that every
# PRTLIGHT_EXPECT_NEAR/_LT/_LE site (testing/include/prtlight/testing/tolerance.hpp) records its
# tightest call, and prints one table row per site: the measured value, the limit, their ratio,
# and the verdict under the rule of docs/tolerances.md: a limit is within 3x of what the test
# measures, or it is an a-priori bound whose derivation the site names (the _BOUND variants).
#   bash scripts/tolerance-audit.sh [build-folder]    # default: build
# Exits 1 when some site breaks the rule.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
[ -f "$build/CTestTestfile.cmake" ] || { echo "tolerance-audit: no test build in $build" >&2; exit 2; }
log=$(mktemp)
trap 'rm -f "$log"' EXIT
PRTLIGHT_TOLERANCE_LOG=$log ctest --test-dir "$build" --parallel "$(nproc)" --timeout 900 \
  -E 'install_consumer|viewer_under_xvfb' >"$build/tolerance-audit-ctest.log" 2>&1 ||
  echo "tolerance-audit: some tests failed (see $build/tolerance-audit-ctest.log)" >&2
python3 - "$log" "$PWD" <<'PY'
import math, sys
log, root = sys.argv[1], sys.argv[2] + "/"
sites = {}
for line in open(log):
    site, measured, limit, calls, reason = (line.rstrip("\n").split("\t") + [""])[:5]
    measured, limit, calls = float(measured), float(limit), int(calls)
    headroom = limit / measured if measured > 0 else math.inf
    old = sites.get(site)
    if old is None or headroom < old[0]:
        sites[site] = (headroom, measured, limit, (old[3] if old else 0) + calls, reason)
    else:
        sites[site] = old[:3] + (old[3] + calls, old[4])
bad = 0
print("| site | measured | limit | limit / measured | verdict |")
print("|---|---|---|---|---|")
for site in sorted(sites, key=lambda s: (s.split(":")[0], int(s.split(":")[1]))):
    headroom, measured, limit, calls, reason = sites[site]
    if reason:
        verdict = "a-priori: " + reason.replace("|", "\\|")
    elif headroom <= 3.0:
        verdict = "ok"
    else:
        verdict = "**too loose**"
        bad += 1
    ratio = "exact" if math.isinf(headroom) else f"{headroom:.3g}"
    print(f"| `{site.replace(root, '')}` | {measured:.3g} | {limit:.3g} | {ratio} | {verdict} |")
print(f"\n{len(sites)} sites, {bad} too loose.")
sys.exit(1 if bad else 0)
PY
