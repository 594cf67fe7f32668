#!/usr/bin/env bash
# The whole test suite on a fresh machine: install, build, run CTest.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/tools/build.sh"
# Label blender (tests/blender_bake_check.sh, only when Blender is installed) is a
# documented tool, not part of the suite: run it with ctest -L blender.
ctest --test-dir "$root/build" --output-on-failure -j"$(nproc)" --timeout 600 -LE blender
