#!/usr/bin/env bash
# What a textured albedo costs the bake (docs/benchmarks.md, "Textured albedo"): a closed room whose
# floor carries a 1024 x 1024 checker (map_Kd) against the same room with the checker's mean as a
# constant Kd, baked alternately RUNS times each (default 5). Prints each time and the median ratio.
# Usage: bash scripts/texture-bake-cost.sh [build/tools/prtlight] [RUNS]
set -euo pipefail
cli=${1:-build/tools/prtlight}
runs=${2:-5}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# Linear 0.9 and 0.05 as sRGB bytes 243 and 63: mean 0.475.
oiiotool --pattern checker:width=16:height=16:color1=0.9529,0.9529,0.9529:color2=0.2471,0.2471,0.2471 \
  1024x1024 3 -d uint8 -o "$dir/checker.png"
{
  echo "v -3 0 -3"; echo "v -3 0 3"; echo "v 3 0 3"; echo "v 3 0 -3"
  echo "v -3 3 -3"; echo "v -3 3 3"; echo "v 3 3 3"; echo "v 3 3 -3"
  echo "vt 0 1"; echo "vt 0 0"; echo "vt 1 0"; echo "vt 1 1"
  echo "usemtl floor"; echo "f 1/1 2/2 3/3"; echo "f 1/1 3/3 4/4"
  echo "usemtl walls"
  echo "f 5 8 7"; echo "f 5 7 6"; echo "f 1 5 6"; echo "f 1 6 2"; echo "f 3 7 8"; echo "f 3 8 4"
  echo "f 2 6 7"; echo "f 2 7 3"; echo "f 4 8 5"; echo "f 4 5 1"
} >"$dir/room.obj"
for kind in textured constant; do
  mkdir -p "$dir/$kind"
  { echo "mtllib room.mtl"; cat "$dir/room.obj"; } >"$dir/$kind/room.obj"
  {
    echo "newmtl floor"
    if [ "$kind" = textured ]; then echo "Kd 1 1 1"; echo "map_Kd ../checker.png"; else echo "Kd 0.475 0.475 0.475"; fi
    echo "newmtl walls"; echo "Kd 0.6 0.6 0.6"
  } >"$dir/$kind/room.mtl"
  cat >"$dir/$kind/scene.json" <<JSON
{"meshes": [{"obj": "room.obj"}],
 "spherical_lights": [{"position": [0, 2.5, 0], "radius": 0.1, "radiance": [40, 40, 40]}],
 "volume": {"min": [-2.5, 0.5, -2.5], "max": [2.5, 2.5, 2.5], "dims": [6, 3, 6]}}
JSON
done
ratios=()
for ((i = 0; i < runs; i++)); do
  for kind in constant textured; do
    rm -f "$dir/$kind.vol"
    start=$(date +%s.%N)
    "$cli" bake "$dir/$kind/scene.json" --face 32 --bounces 2 -o "$dir/$kind.vol" >/dev/null 2>"$dir/$kind.err"
    end=$(date +%s.%N)
    eval "t_$kind=$(echo "$end - $start" | bc)"
  done
  ratio=$(echo "scale=3; $t_textured / $t_constant" | bc)
  echo "run $i: constant ${t_constant} s, textured ${t_textured} s, ratio $ratio"
  ratios+=("$ratio")
done
grep "texture" "$dir/textured.err" || true
printf '%s\n' "${ratios[@]}" | sort -n | awk '{a[NR]=$1} END {print "median ratio " a[int((NR+1)/2)] ", range " a[1] " .. " a[NR]}'
