#!/usr/bin/env bash
# Draws docs/images/architecture.svg, the module graph of docs/architecture.md, from the CMake
# targets themselves (cmake --graphviz, then Graphviz's dot: apt-get install graphviz).
set -euo pipefail
cd "$(dirname "$0")/.."
work=build/architecture-graph
mkdir -p "$work" docs/images
cp cmake/graphviz_options.cmake "$work/CMakeGraphVizOptions.cmake"
cmake -S . -B "$work" -DPRTLIGHT_BUILD_TESTS=OFF -DPRTLIGHT_BUILD_BENCH=OFF --graphviz="$work/modules.dot" >/dev/null
# No legend: every node is a static library.
python3 - "$work/modules.dot" "$work/modules-short.dot" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
text = re.sub(r'subgraph clusterLegend \{.*?\n\}\n', '', text, flags=re.S)
text = text.replace('shape = octagon', 'shape = box')
open(sys.argv[2], 'w').write(text)
PY
dot -Grankdir=BT -Nshape=box -Nfontname=Helvetica -Tsvg "$work/modules-short.dot" -o docs/images/architecture.svg
echo "wrote docs/images/architecture.svg" >&2
