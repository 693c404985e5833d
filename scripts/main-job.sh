#!/usr/bin/env bash
# The README's main job: project a real HDR map from blender-data to SH, print the coefficients,
# and write an irradiance preview (out/irradiance.exr and out/irradiance.png).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
map=${1:-/usr/share/blender/datafiles/studiolights/world/forest.exr}
mkdir -p out
echo "Order-3 SH of $map:" >&2
./build/tools/prtlight project "$map" --order 3 | tee out/coeffs.json
./build/tools/prtlight irradiance-map "$map" --order 3 --size 512x256 -o out/irradiance.exr
./build/tools/prtlight irradiance-map "$map" --order 3 --size 512x256 --exposure -1.5 -o out/irradiance.png
echo "Wrote out/coeffs.json, out/irradiance.exr and out/irradiance.png" >&2
