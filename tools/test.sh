#!/usr/bin/env bash
# The whole test suite on a fresh machine: install, build, run CTest.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/tools/build.sh"
ctest --test-dir "$root/build" --output-on-failure -j"$(nproc)" --timeout 600
