#!/usr/bin/env bash
# The web sample's grids (samples/web/data/, not committed): the room of room/room.json baked once
# as a sky + indirect transfer volume (order-3 skies; the lamp is drawn by three.js, its bounces are
# in the grid), relit under sunset.exr turned in 12 steps of 30 degrees about +Y, each exported as
# a three.js grid. About half a minute on 2 cores.
# Usage: bash samples/web/build-data.sh [PRTLIGHT]   (default build/tools/prtlight)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
prtlight="${1:-$here/../../build/tools/prtlight}"
data="$here/data"
mkdir -p "$data"
"$prtlight" bake "$here/room/room.json" --transfer 3 --content sky-indirect --face 16 --bounces 4 \
  -o "$data/room.tvol"
"$prtlight" project /usr/share/blender/datafiles/studiolights/world/sunset.exr --order 3 -o "$data/sky.json"
turns=()
for degrees in 0 30 60 90 120 150 180 210 240 270 300 330; do
  "$prtlight" relight "$data/room.tvol" --sky "$data/sky.json" --turn "$degrees" -o "$data/turn_$degrees.vol"
  "$prtlight" export "$data/turn_$degrees.vol" --format threejs-grid -o "$data/turn_$degrees.prtgrid"
  rm "$data/turn_$degrees.vol"
  turns+=("{\"degrees\": $degrees, \"grid\": \"turn_$degrees.prtgrid\"}")
done
(IFS=,; echo "{\"scene\": \"../room/room.json\", \"turns\": [${turns[*]}]}") > "$data/manifest.json"
echo "prtlight: the sample's grids are in $data; serve with: node samples/web/serve.mjs"
