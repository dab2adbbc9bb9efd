#!/usr/bin/env bash
# Installs trc's build and test dependencies from Debian 12's registry.
# Idempotent: packages already present are skipped by apt-get.
set -euo pipefail
pkgs=(
  build-essential cmake ninja-build pkg-config
  libembree-dev          # ray tracing kernels (Embree 3.13)
  libopenimageio-dev     # EXR/PNG IO and texture filtering (OIIO 2.4)
  openimageio-tools      # its CMake config references these binaries (Debian packaging)
  libopenexr-dev libimath-dev
  libopencolorio-dev     # display transforms for PNG previews (OCIO 2.1)
  libtinygltf-dev        # glTF 2.0 parsing (tinygltf 2.7)
  nlohmann-json3-dev     # settings files, with JSON pointers for errors
  libstb-dev             # tinygltf's image decoder headers
  libtbb-dev             # parallel tiles (oneTBB)
  libgtest-dev libbenchmark-dev
  libegl-dev libopengl-dev libgl-dev  # the GPU splat: EGL, OpenGL 4.5 (libglvnd) and its headers
  libegl-mesa0 libgl1-mesa-dri        # Mesa's EGL and llvmpipe: a GL 4.5 context with no GPU (tests)
  python3-numpy python3-openimageio  # tools/reversal_check.py reads the EXRs it renders
  clang libclang-rt-14-dev  # libFuzzer and the sanitizer runtimes (a Recommends) for tools/fuzz.sh
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
