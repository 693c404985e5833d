#!/usr/bin/env bash
# Installs the Debian packages prtlight builds and tests with, when run as root and some are missing.
# Safe to run repeatedly: it does nothing when everything is present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libglm-dev            # vector/matrix math
  libopenimageio-dev    # HDR/EXR/PNG image I/O
  openimageio-tools     # its CMake config references /usr/bin/iconvert and friends
  libtbb-dev            # parallel projection
  nlohmann-json3-dev    # coefficient JSON
  libcli11-dev          # command-line parsing
  libgtest-dev googletest libbenchmark-dev
  clang libclang-rt-14-dev  # libFuzzer for scripts/fuzz.sh
  blender-data          # CC0 HDR lat-long maps used by the main job and tests
  glmark2-data          # the Stanford bunny (models/bunny.obj) for the render tests
  libosmesa6-dev        # OSMesa: the software GL fallback
  libegl-dev libegl1-mesa-dev libgl1-mesa-dri  # EGL headless (GPU or llvmpipe)
  python3-glad          # generates the GL 4.5 core loader at build time, offline
  libtinyobjloader-dev  # OBJ meshes
  libtinygltf-dev       # glTF meshes
  libembree-dev         # ray casting for volume bakes
  libglfw3-dev          # the sample viewer's window and GL context
  libimgui-dev          # the sample viewer's controls (Dear ImGui with GLFW/OpenGL 3 backends)
  xvfb xauth            # runs the viewer test without a real display (xvfb-run)
  gnuplot-nox           # docs/ plots from the data the project writes (scripts/make-docs.sh)
  graphviz              # docs/images/architecture.svg from the CMake targets (scripts/architecture-graph.sh)
  chromium              # the browser test (tests/web): WebGL 2 on SwiftShader, driven by puppeteer-core
)

# node and npm run the three.js check (tests/threejs); machines that have them from elsewhere keep
# them.
command -v node >/dev/null && command -v npm >/dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

# three.js, pinned by tests/threejs/package-lock.json, for the export checks against the real
# library; and for the browser test (tests/web/package-lock.json) three.js again with
# puppeteer-core, which drives the installed chromium and never downloads a browser of its own.
# Installed here, never at build or test time.
install_threejs() {
  local root
  root="$(cd "$(dirname "$0")/.." && pwd)"
  if ! grep -qs '"version": "0.187.0"' "$root/tests/threejs/node_modules/three/package.json"; then
    echo "prtlight: installing three.js 0.187.0 for tests/threejs (npm ci)" >&2
    (cd "$root/tests/threejs" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  fi
  if ! grep -qs '"version": "0.187.0"' "$root/tests/web/node_modules/three/package.json" ||
    ! grep -qs '"version": "26.3.0"' "$root/tests/web/node_modules/puppeteer-core/package.json"; then
    echo "prtlight: installing three.js 0.187.0 and puppeteer-core 26.3.0 for tests/web (npm ci)" >&2
    (cd "$root/tests/web" && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  fi
}

if [ ${#missing[@]} -eq 0 ]; then
  install_threejs
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "prtlight: missing packages: ${missing[*]} (run as root, or: sudo apt-get install ${missing[*]})" >&2
  exit 1
fi
echo "prtlight: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
install_threejs
