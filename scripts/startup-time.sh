#!/usr/bin/env bash
# Start-up cost of the CLI: wall time of short commands, served by the light library, against
# `render --help`, which loads the full one (image codecs, GL, Embree). Median and spread (min-max)
# of RUNS runs each, interleaved. Usage: bash scripts/startup-time.sh [PRTLIGHT] [RUNS]
set -euo pipefail
cli=${1:-./build/tools/prtlight}
runs=${2:-21}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
"$cli" light directional --dir 0,1,0 --order 3 -o "$scratch/light.json"
cat > "$scratch/scene.json" <<'SCENE'
{"meshes": [{"sphere": {"radius": 0.3}}], "environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [0, 0, 0]}}],
 "volume": {"min": [-1, -1, -1], "max": [1, 1, 1], "dims": [2, 2, 2]}}
SCENE
"$cli" bake "$scratch/scene.json" --face 8 -o "$scratch/v.vol"
commands=("--help" "light directional --dir 0,1,0 --order 3" "probe $scratch/v.vol --at 0,0,0"
          "eval $scratch/light.json --dir 0,0,1" "render --help")
for ((r = 0; r < runs; r++)); do
  for ((c = 0; c < ${#commands[@]}; c++)); do
    start=$(date +%s%N)
    # shellcheck disable=SC2086
    "$cli" ${commands[$c]} >/dev/null
    echo "$c $(( $(date +%s%N) - start ))" >> "$scratch/times"
  done
done
python3 - "$scratch/times" "${commands[@]}" <<'PY'
import statistics, sys
times = {}
for line in open(sys.argv[1]):
    c, ns = line.split()
    times.setdefault(int(c), []).append(int(ns) / 1e6)
names = sys.argv[2:]
base = statistics.median(times[len(names) - 1])
print("| command | median ms | min-max ms | ratio to `render --help` |")
print("|---|---|---|---|")
for c, name in enumerate(names):
    t = times[c]
    name = name.split(" /")[0] if name.startswith(("probe", "eval")) else name
    print(f"| `prtlight {name}` | {statistics.median(t):.1f} | {min(t):.1f}-{max(t):.1f} | {statistics.median(t) / base:.3f} |")
PY
