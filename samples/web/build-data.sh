#!/usr/bin/env bash
# The web sample's grids (samples/web/data/, not committed): the room of room/room.json without
# its lamp, baked once as a transfer volume (order-3 skies), relit under sunset.exr turned in 12
# steps of 30 degrees about +Y, each exported as a three.js grid. About 2 minutes on 2 cores.
# Usage: bash samples/web/build-data.sh [PRTLIGHT]   (default build/tools/prtlight)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
prtlight="${1:-$here/../../build/tools/prtlight}"
data="$here/data"
mkdir -p "$data"
# The sky alone: the transfer volume holds every light in its constant part, so the sample leaves
# the lamp out rather than draw it twice.
node -e '
  const fs = require("fs"), path = require("path");
  const scene = JSON.parse(fs.readFileSync(process.argv[1], "utf8"));
  delete scene.spherical_lights;
  scene.meshes[0].gltf = path.resolve(path.dirname(process.argv[1]), scene.meshes[0].gltf);
  fs.writeFileSync(process.argv[2], JSON.stringify(scene, null, 1));
' "$here/room/room.json" "$data/room_sky.json"
"$prtlight" bake "$data/room_sky.json" --transfer 3 --face 16 --bounces 4 -o "$data/room.tvol"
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
