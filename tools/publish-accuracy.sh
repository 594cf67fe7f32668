#!/usr/bin/env bash
# Publishes aobox's accuracy-against-time numbers: runs `aobox sweep` on the
# benchmark meshes and writes docs/accuracy.md, with per mesh a plot
# (docs/plots/NAME.svg), the raw numbers (NAME.csv, NAME.json) and the
# section of the page (NAME.md), each recording machine, threads and commit.
#
#   tools/publish-accuracy.sh                 # every mesh; the last one has 1.7 M vertices
#                                             # (estimated from armadillo: half an hour on 2 cores)
#   tools/publish-accuracy.sh bunny armadillo # only these; the page keeps the other sections
#   tools/publish-accuracy.sh --list          # the mesh names
#
# Options (before the names):
#   --aobox PATH   use this binary instead of building build/ with tools/build.sh
#   --threads T    worker threads (default 0 = all cores)
#   --repeat N     bake each run N times and keep the fastest (default 3; 1 for
#                  the subdivided armadillo, where one run is long enough to time)
#   --quick        aobox sweep --quick (fewer runs; for trying the script out)
#   --commit TEXT  the commit the --aobox binary was built from (default: HEAD
#                  of this tree, "+ uncommitted changes" when src/ or tools/ differ)
#
# Run it on an otherwise idle machine: every time in the tables is wall time,
# and the load average at the start and end of each sweep is recorded.
# References are cached (~/.cache/aobox), so a rerun only re-times the bakes.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

# name | mesh | extra sweep options
meshes=(
  "bunny|meshes/bunny.obj|"
  "bunny00|../shared/meshes/bunny00.ply|"
  "armadillo|meshes/armadillo.ply|"
  "human|../shared/meshes/human.obj|"
  "armadillo-sub3|meshes/armadillo.ply|--subdivide 3 --mc-rays 32,64,128,256,512,1024"
  # A CAD assembly: assimp-testmodels' engine, 1410 touching and intersecting
  # parts, open, with degenerate faces; sharing cannot pay there.
  "engine|/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb|"
  # Lightmaps (issue 16): the cellar's own UVs (a chart per triangle), the
  # human and the FZK house laid out by --unwrap. The house is assimp-testmodels'
  # IFC exported to OBJ by assimp-utils (made once, below).
  "cellar-lightmap|meshes/cellar.obj|--texels 1024 --distance 10% --mc-rays 16,32,64,128,256 --cache quality=fast --cache quality=default --cache quality=accurate"
  "human-lightmap|../shared/meshes/human.obj|--texels 1024 --unwrap --distance 10% --mc-rays 16,32,64,128,256 --cache quality=fast --cache quality=default --cache quality=accurate"
  "house-lightmap|build/bench-meshes/fzk-house.obj|--texels 2048 --unwrap --distance 10% --mc-rays 16,32,64,128,256 --cache quality=default"
)

# The house: Debian's assimp-testmodels IFC, turned into OBJ by assimp-utils'
# `assimp export` (36 k triangles, 382 parts) when a run wants it.
house_ifc=/usr/share/assimp/models/IFC/AC14-FZK-Haus.ifc
make_house_obj() {
  [[ -f build/bench-meshes/fzk-house.obj ]] && return 0
  local sudo=""
  [[ "$(id -u)" -eq 0 ]] || sudo=sudo
  command -v assimp >/dev/null ||
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends assimp-utils >&2
  mkdir -p build/bench-meshes
  assimp export "$house_ifc" build/bench-meshes/fzk-house.obj >&2
}

aobox=""
threads=0
repeat=""
quick=""
commit_override=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --aobox) aobox="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    --quick) quick="--quick"; shift ;;
    --commit) commit_override="$2"; shift 2 ;;
    --list) for m in "${meshes[@]}"; do echo "${m%%|*}"; done; exit 0 ;;
    -h|--help) sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --*) echo "publish-accuracy: unknown option $1 (see --help)" >&2; exit 1 ;;
    *) break ;;
  esac
done
wanted=("$@")
if [[ ${#wanted[@]} -eq 0 ]]; then
  for m in "${meshes[@]}"; do wanted+=("${m%%|*}"); done
fi
for w in "${wanted[@]}"; do
  found=0
  for m in "${meshes[@]}"; do [[ "${m%%|*}" == "$w" ]] && found=1; done
  [[ $found -eq 1 ]] || { echo "publish-accuracy: unknown mesh '$w' (--list shows the names)" >&2; exit 1; }
done

if [[ -z "$aobox" ]]; then
  "$root/tools/build.sh"
  aobox="$root/build/aobox"
fi
[[ -x "$aobox" ]] || { echo "publish-accuracy: $aobox is not an executable" >&2; exit 1; }

cpu="$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //' || true)"
[[ -n "$cpu" ]] || cpu="$(uname -m)"
memory_gb="$(awk '/MemTotal/ {printf "%.0f", $2 / 1048576}' /proc/meminfo)"
commit="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
if ! git diff --quiet HEAD -- src tools CMakeLists.txt 2>/dev/null; then
  commit="$commit + uncommitted changes"
fi
[[ -z "$commit_override" ]] || commit="$commit_override"

version="$("$aobox" --version)"
load() { cut -d' ' -f1-3 /proc/loadavg; }

mkdir -p docs/plots
for m in "${meshes[@]}"; do
  IFS='|' read -r name mesh extra <<< "$m"
  skip=1
  for w in "${wanted[@]}"; do [[ "$w" == "$name" ]] && skip=0; done
  [[ $skip -eq 0 ]] || continue
  [[ "$name" != house-lightmap ]] || make_house_obj
  [[ -f "$mesh" ]] || { echo "publish-accuracy: $mesh is missing" >&2; exit 2; }
  n_repeat="${repeat:-3}"
  [[ -z "$repeat" && "$extra" == *--subdivide* ]] && n_repeat=1
  # shellcheck disable=SC2206 # extra is a list of options
  args=("$mesh" -o "docs/plots/$name" --threads "$threads" --repeat "$n_repeat" $extra $quick)
  echo "publish-accuracy: aobox sweep ${args[*]}" >&2
  load_before="$(load)"
  started="$(date -u '+%Y-%m-%d %H:%M UTC')"
  table="$("$aobox" sweep "${args[@]}" --format markdown --plot-link "plots/$name.svg")"
  load_after="$(load)"
  {
    echo "## $name: \`$mesh\`${extra:+ with \`$extra\`}"
    echo
    echo "Measured $started with $version at commit $commit on $(nproc) hardware threads ($cpu, $memory_gb GB);"
    echo "load average $load_before at the start, $load_after at the end. Command:"
    echo "\`aobox sweep ${args[*]}\`. Raw numbers: [CSV](plots/$name.csv), [JSON](plots/$name.json)."
    echo
    echo "$table"
  } > "docs/plots/$name.md"
done

{
  cat <<'EOF'
# Accuracy against time

Generated by `tools/publish-accuracy.sh` (do not edit by hand: rerun it). Each
section is one `aobox sweep` ([tools.md](tools.md#aobox-sweep-mesh)) of a
benchmark mesh and records when, where and at which commit it was measured.

How to read the tables:

- **Reference**: a Monte Carlo bake with many rays per point (2048 unless the
  section says otherwise) of a seeded random subset of 2000 vertices. It is
  itself noisy (about sqrt(A(1-A)/2048) per point, less with its stratified
  directions), which puts a floor under every RMSE: below a few thousandths
  the numbers compare the methods with the reference's noise as much as with
  the truth.
- **Runs**: the Monte Carlo baker at K = 8 .. 256 rays per point, the cache's
  presets (`fast`, `default`, `accurate`), and the default preset with the box
  size k or the buffer resolution R changed. Every run bakes **every** vertex,
  as `aobox bake` would, and is scored on the subset.
- **bake s**: wall time of the bake phase alone (fastest of the repeats);
  **whole s** adds the load and scene build that every method pays once
  (load + build + bake; writing the output is the same for all methods and
  left out). rays/pt counts every ray traced, per vertex.
- **Errors** are in accessibility units (0..1) against the reference:
  RMSE, MAE, mean signed error (> 0: too open), 95th/99th percentile and
  maximum of |error|, share of points off by more than 0.05 (~13 grey levels).
- **Speed-up at equal RMSE**: the Monte Carlo bake time at the cache's RMSE,
  interpolated log-log between the Monte Carlo runs, divided by the cache's
  time, for the bake phase and for the whole process. Outside the Monte Carlo
  range the curve's end slope is continued (clamped between RMSE ~ K^-1/2
  and K^-3/4) by at most a factor 2 in RMSE and marked `*`; further out the
  table says "outside the MC range" instead of guessing.

EOF
  for m in "${meshes[@]}"; do
    name="${m%%|*}"
    if [[ -f "docs/plots/$name.md" ]]; then
      cat "docs/plots/$name.md"
    else
      echo "## $name"
      echo
      echo "Not measured yet: \`tools/publish-accuracy.sh $name\`."
    fi
    echo
  done
  # The side-by-side with Blender (tools/blender-accuracy.sh; written by hand
  # from its tables, kept across reruns of this script).
  if [[ -f docs/blender/section.md ]]; then cat docs/blender/section.md; fi
} > docs/accuracy.md
echo "publish-accuracy: wrote docs/accuracy.md and docs/plots/" >&2
