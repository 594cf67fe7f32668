#!/usr/bin/env bash
# The whole test suite on a fresh machine: install, build, run CTest.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/tools/build.sh"
# Label blender (registered only when Blender is installed) is left out of the
# suite: tests/blender_bake_check.sh, a documented tool, runs with
# ctest -L blender.
ctest --test-dir "$root/build" --output-on-failure -j"$(nproc)" --timeout 600 -LE blender
# Blender's import of aobox's glTF output (tools/blender-gltf-check.sh, a few
# seconds) runs when Blender is installed.
if command -v blender > /dev/null; then
  ctest --test-dir "$root/build" --output-on-failure --timeout 300 -L blender -R blender_gltf_import
fi
