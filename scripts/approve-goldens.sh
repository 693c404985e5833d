#!/usr/bin/env bash
# Re-approves the golden images from the reference renderer, never from the code under test:
# every scene in tests/scenes/ whose light the reference can see (not probe.json: probe samples
# are not light), in unshadowed mode with the light weighed by the scene's own SH order (what the
# SH renderers compute exactly), 1024 samples a pixel, as float EXR with its per-pixel standard
# error beside it. RenderScenes compares cpu_ref and OSMesa with them within that noise.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
mkdir -p tests/goldens
for scene in tests/scenes/*.json; do
  name=$(basename "$scene" .json)
  [ "$name" = probe ] && continue
  order=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1])).get("sh_order", 3))' "$scene")
  ./build/tools/prtlight render "$scene" --backend reference --mode unshadowed --band-limit "$order" \
    --spp 1024 --size 128x128 -o "tests/goldens/$name.exr" --error-output "tests/goldens/${name}_error.exr"
  echo "approved tests/goldens/$name.exr (+ ${name}_error.exr)"
done
