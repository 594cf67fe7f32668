#!/usr/bin/env bash
# Installs the Debian 12 packages aobox builds and tests with. Idempotent: when
# every package is already installed it runs no apt-get at all.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libembree-dev libtbb-dev          # ray tracing (Embree 3.13) and threading
  libopenmesh-dev                   # mesh file formats
  libosd-dev                        # subdivision (OpenSubdiv Far)
  libopenexr-dev libimath-dev       # lightmap output
  libcli11-dev nlohmann-json3-dev libfmt-dev libstb-dev   # CLI, JSON, text, PNG
  libtinygltf-dev                   # glTF 2.0 in and out (src/mesh/mesh_io_gltf.cpp)
  gltfpack assimp-testmodels        # tests: a second glTF reader, and sample glTF models
  libgtest-dev libbenchmark-dev     # tests and benchmarks
  libopenmpi-dev openmpi-bin        # MPI ranks (mpirun -n N aobox bake) and their tests
)

# --fuzz: also clang and its runtimes (libFuzzer, ASan/UBSan), which only
# tools/test-sanitize.sh needs (the fuzz target, AOBOX_FUZZ).
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "aobox: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
