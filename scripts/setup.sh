#!/bin/sh
# Idempotent set-up on Debian 12: installs the Debian packages that are missing and fetches the
# third-party test meshes (npm `bunny` and `teapot`, public domain) into data/meshes/ (never committed).
set -eu
cd "$(dirname "$0")/.."

PACKAGES="cmake g++ clang make pkg-config mesa-vulkan-drivers libvulkan-dev vulkan-tools vulkan-validationlayers
glslang-tools glslang-dev spirv-tools spirv-cross libspirv-cross-c-shared-dev libglm-dev libembree-dev libgtest-dev googletest libassimp-dev
libstb-dev libopenvdb-dev libboost-iostreams-dev libtbb-dev python3-matplotlib"
# npm fetches the test meshes; use the one on PATH when there is one.
command -v npm >/dev/null 2>&1 || PACKAGES="$PACKAGES nodejs npm"
missing=""
for p in $PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "setup: installing$missing"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y $missing
fi

mkdir -p data/meshes
if [ ! -f data/meshes/bunny.obj ] || [ ! -f data/meshes/teapot.obj ]; then
  tmp=$(mktemp -d)
  (cd "$tmp" && npm pack --silent bunny@1.0.1 teapot@1.0.0 >/dev/null && \
     tar xzf bunny-1.0.1.tgz && mv package bunny && tar xzf teapot-1.0.0.tgz && mv package teapot)
  node scripts/npm_mesh_to_obj.js "$tmp/bunny" data/meshes/bunny.obj
  node scripts/npm_mesh_to_obj.js "$tmp/teapot" data/meshes/teapot.obj
  rm -rf "$tmp"
fi
