#!/usr/bin/env bash
# Peak memory (maximum resident set, /usr/bin/time -v) of the cache against
# Monte Carlo on each benchmark input, as a markdown table: the numbers
# behind docs/cache.md's memory section (issue #16: at most 2x).
# Memory does not depend on the ray count, so Monte Carlo runs at few rays.
#   tools/memory-table.sh [BIN] [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/aobox}"
out="${2:-$(mktemp -d)}"
mkdir -p "$out"
meshes="$root/meshes"
shared="$root/../shared/meshes"

peak_kib() {  # peak_kib ARGS...: runs aobox quietly, prints its maximum resident set in KiB
  /usr/bin/time -f '%M' -o "$out/time.txt" "$bin" "$@" --quiet >/dev/null 2>"$out/stderr.txt" ||
    { cat "$out/stderr.txt" >&2; return 1; }
  cat "$out/time.txt"
}

row() {  # row NAME POINTS_LABEL OUTPUT_EXT ARGS...
  local name="$1" ext="$2"
  shift 2
  local mc cache points
  mc=$(peak_kib bake "$@" --method mc --rays 8 -o "$out/mc.$ext")
  cache=$(peak_kib bake "$@" --method cache -o "$out/cache.$ext" --report "$out/report.json")
  points=$(python3 -c "import json; r = json.load(open('$out/report.json')); print(int(r['method_stats']['points']))")
  python3 - "$name" "$points" "$mc" "$cache" <<'PY'
import sys
name, points, mc, cache = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
extra = max(cache - mc, 0) * 1024 / max(points, 1)
print(f"| {name} | {points} | {mc / 1024:.0f} | {cache / 1024:.0f} | {cache / mc:.2f}x | {extra:.0f} |")
PY
}

echo "| input | points | Monte Carlo MiB | cache MiB | cache / MC | cache bytes per point over MC |"
echo "|---|--:|--:|--:|--:|--:|"
row "bunny" ply "$meshes/bunny.obj"
row "bunny00" ply "$shared/bunny00.ply"
row "armadillo scan" ply "$meshes/armadillo.ply"
row "human" ply "$shared/human.obj"
row "armadillo Loop x1" ply "$meshes/armadillo.ply" --subdivide 1
row "armadillo Loop x2" ply "$meshes/armadillo.ply" --subdivide 2
row "armadillo Loop x3" ply "$meshes/armadillo.ply" --subdivide 3
row "cellar lightmap 1024^2, D = 10%" exr "$meshes/cellar.obj" --texels 1024 --distance 10%
row "human lightmap --unwrap 1024^2" exr "$shared/human.obj" --texels 1024 --unwrap
if [ -n "${HOUSE_OBJ:-}" ]; then
  row "house lightmap --unwrap 2048^2, D = 10%" exr "$HOUSE_OBJ" --texels 2048 --unwrap --distance 10%
fi
