#!/usr/bin/env bash
# The main job on a fresh machine: install, build, bake the bundled bunny.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/tools/build.sh"
"$root/build/aobox" bake "$root/meshes/bunny.obj" -o "$root/bunny_ao.ply" --report "$root/bunny_ao.json" -v "$@"
echo "wrote $root/bunny_ao.ply (per-vertex accessibility in property 'ao' and as grey vertex colours)"
