#!/usr/bin/env bash
# Re-approves the golden images in tests/goldens/ from the CPU reference renderer. Run after a
# deliberate change to shading or a scene, look at the images, and commit them.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
for scene in tests/scenes/*.json; do
  name=$(basename "$scene" .json)
  size=256
  [ "$name" = bunny ] && size=512
  ./build/tools/prtlight render "$scene" --backend cpu --size ${size}x${size} -o "tests/goldens/$name.png"
  echo "approved tests/goldens/$name.png"
done
