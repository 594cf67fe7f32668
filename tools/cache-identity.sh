#!/usr/bin/env bash
# Bakes the cache's identity set with one aobox binary into a folder, or
# compares two such folders: the meshes and lightmaps byte for byte (cmp),
# the reports' cache statistics except their timings. Used to check that a
# refactoring of src/cache/ leaves the output unchanged (docs/cache.md).
#
#   tools/cache-identity.sh bake BINARY OUTDIR
#   tools/cache-identity.sh compare DIR_A DIR_B
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
meshes="$root/meshes"
shared="$root/../shared/meshes"

bake() {
  local bin="$1" out="$2"
  mkdir -p "$out"
  for t in 1 2; do
    "$bin" bake "$meshes/armadillo.ply" --subdivide 2 --method cache --threads $t -q \
      -o "$out/armadillo_x2_t$t.ply" --report "$out/armadillo_x2_t$t.json"
    "$bin" bake "$meshes/bunny.obj" --method cache --threads $t -q \
      -o "$out/bunny_t$t.ply" --report "$out/bunny_t$t.json"
    "$bin" bake "$shared/human.obj" --method cache --quality fast --threads $t -q \
      -o "$out/human_fast_t$t.ply" --report "$out/human_fast_t$t.json"
    "$bin" bake "$meshes/cellar.obj" --texels 1024 --distance 10% --method cache --threads $t -q \
      -o "$out/cellar_t$t.exr" --report "$out/cellar_t$t.json"
    "$bin" bake "$meshes/armadillo.ply" --distance 5% --method cache --threads $t -q \
      -o "$out/armadillo_d5_t$t.ply" --report "$out/armadillo_d5_t$t.json"
  done
}

# The statistics of a report, without timings, one per line.
stats() {
  jq -S '.method_stats | with_entries(select(.key | startswith("seconds") | not))' "$1"
}

compare() {
  local a="$1" b="$2" failed=0
  for f in "$a"/*.ply "$a"/*.exr; do
    local name; name="$(basename "$f")"
    if ! cmp -s "$f" "$b/$name"; then echo "DIFFERS: $name"; failed=1; else echo "same: $name"; fi
  done
  for f in "$a"/*.json; do
    local name; name="$(basename "$f")"
    if ! diff <(stats "$f") <(stats "$b/$name") > /dev/null; then
      echo "STATS DIFFER: $name"; diff <(stats "$f") <(stats "$b/$name") || true; failed=1
    fi
  done
  return $failed
}

case "${1:-}" in
  bake) bake "$2" "$3" ;;
  compare) compare "$2" "$3" ;;
  *) echo "usage: $0 bake BINARY OUTDIR | compare DIR_A DIR_B" >&2; exit 1 ;;
esac
