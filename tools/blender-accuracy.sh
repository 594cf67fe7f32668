#!/usr/bin/env bash
# The side-by-side of docs/accuracy.md: Blender's Cycles AO bake
# (tools/blender-bake.sh) against aobox's Monte Carlo baker and cache, time
# and RMSE against one 2048-ray aobox reference per case, and the speed-up at
# equal RMSE. Every run is `nice -n 10` and one at a time; times are wall
# seconds of the bake phase (Blender: the bake operator; aobox: seconds.bake)
# and of the whole process (Blender: started to exited, aobox: seconds.total).
#
#   tools/blender-accuracy.sh [--out DIR] [--aobox PATH] CASE...
#
#   CASE   NAME:D, NAME one of armadillo, bunny00-sub1, human, cellar-1024,
#          D "inf" or "25%"; e.g. armadillo:inf armadillo:25% cellar-1024:25%
#   --out  folder for the tables (default docs/blender); the bakes go to
#          $BLENDER_ACCURACY_WORK (default build/blender-accuracy)
#
# Per vertex case, the mesh is first written by `aobox bake --rays 1` as a
# PLY (positions, normals, faces in aobox's order) and Blender bakes that;
# Blender's output PLY carries Blender's normals, and aobox bakes it again
# (the *matched* convention: both use Blender's normals): the reference,
# Monte Carlo at K = 16..256 and the three cache presets. Blender is scored
# against that reference (matched) and against a reference on the original
# mesh with aobox's normals (unmatched). For cellar-1024 the lightmap is
# compared over covered texels (unmatched) and over texels aobox's inside
# test did not mark (`compare --skip-inside`, matched).
#
# Writes DIR/CASE.json (every run) and DIR/CASE.md (the tables).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$root/docs/blender" aobox="$root/build/aobox"
cases=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --aobox) aobox="$2"; shift 2 ;;
    -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    *) cases+=("$1"); shift ;;
  esac
done
[[ ${#cases[@]} -gt 0 ]] || { echo "blender-accuracy: give at least one CASE (see --help)" >&2; exit 1; }
mkdir -p "$out"
work="${BLENDER_ACCURACY_WORK:-$root/build/blender-accuracy}"  # the bakes themselves (large; not published)
mkdir -p "$work"
shared="$root/../shared/meshes"
ref_seed=24301  # 0x5eed, the seed aobox sweep gives its references: not the runs' seed 0
mc_rays=(8 16 32 64 128 256 512)
# BLENDER_SAMPLES="16 64" for a subset (Blender at 256 samples is the slow part).
read -r -a blender_samples <<< "${BLENDER_SAMPLES:-16 64 256}"
presets=(fast default accurate)

run() { nice -n 10 "$@"; }
# Whole-process wall seconds of a command, into the file named by $1.
timed() {
  local file="$1"
  shift
  local t0 t1
  t0=$(date +%s.%N)
  run "$@" > /dev/null
  t1=$(date +%s.%N)
  python3 -c "print(${t1} - ${t0})" > "$file"
}
compare_json() { run "$aobox" compare "$@" --format json -q; }

for case in "${cases[@]}"; do
  name="${case%%:*}" d="${case#*:}"
  dist=() dist_blender=()
  if [[ "$d" != inf ]]; then dist=(--distance "$d"); dist_blender=(--distance "$d"); fi
  tag="$name-${d%\%}"
  w="$work/$tag"
  mkdir -p "$w"
  echo "== $case ($(date -u +%H:%M) UTC, load $(cut -d' ' -f1-3 /proc/loadavg))" >&2
  if [[ "$name" == cellar-1024 ]]; then
    mesh="$root/meshes/cellar.obj"
    tex=(--texels 1024 --coverage)
    run "$aobox" bake "$mesh" "${tex[@]}" "${dist[@]}" --rays 2048 --seed "$ref_seed" -o "$w/ref.exr" -q --report "$w/ref.report.json"
    for s in "${blender_samples[@]}"; do
      timed "$w/blender-$s.wall" "$root/tools/blender-bake.sh" "$mesh" -o "$w/blender-$s.exr" --texels 1024 --samples "$s" --normals file "${dist_blender[@]}"
      compare_json "$w/ref.exr" "$w/blender-$s.exr" > "$w/blender-$s.unmatched.json"
      compare_json "$w/ref.exr" "$w/blender-$s.exr" --skip-inside > "$w/blender-$s.matched.json"
    done
    for k in "${mc_rays[@]}"; do
      run "$aobox" bake "$mesh" "${tex[@]}" "${dist[@]}" --rays "$k" -o "$w/mc-$k.exr" -q --report "$w/mc-$k.report.json"
      compare_json "$w/ref.exr" "$w/mc-$k.exr" --skip-inside > "$w/mc-$k.matched.json"
      compare_json "$w/ref.exr" "$w/mc-$k.exr" > "$w/mc-$k.unmatched.json"
    done
    for q in "${presets[@]}"; do
      run "$aobox" bake "$mesh" "${tex[@]}" "${dist[@]}" --method cache --quality "$q" -o "$w/cache-$q.exr" -q --report "$w/cache-$q.report.json"
      compare_json "$w/ref.exr" "$w/cache-$q.exr" --skip-inside > "$w/cache-$q.matched.json"
      compare_json "$w/ref.exr" "$w/cache-$q.exr" > "$w/cache-$q.unmatched.json"
    done
  else
    case "$name" in
      armadillo) src="$root/meshes/armadillo.ply" sub=() ;;
      bunny00-sub1) src="$shared/bunny00.ply" sub=(--subdivide 1) ;;
      human) src="$shared/human.obj" sub=() ;;
      *) echo "blender-accuracy: unknown case $name" >&2; exit 1 ;;
    esac
    # The mesh as aobox sees it (subdivided, its normals), in a PLY Blender imports.
    [[ -f "$w/input.ply" ]] || run "$aobox" bake "$src" "${sub[@]}" --rays 1 -o "$w/input.ply" -q
    run "$aobox" bake "$w/input.ply" "${dist[@]}" --rays 2048 --seed "$ref_seed" -o "$w/ref-aobox-normals.ply" -q --report "$w/ref-aobox-normals.report.json"
    for s in "${blender_samples[@]}"; do
      timed "$w/blender-$s.wall" "$root/tools/blender-bake.sh" "$w/input.ply" -o "$w/blender-$s.ply" --samples "$s" "${dist_blender[@]}"
    done
    # Blender's normals (the same for every sample count): the matched mesh.
    run "$aobox" bake "$w/blender-${blender_samples[0]}.ply" "${dist[@]}" --rays 2048 --seed "$ref_seed" -o "$w/ref.ply" -q --report "$w/ref.report.json"
    for s in "${blender_samples[@]}"; do
      compare_json "$w/ref.ply" "$w/blender-$s.ply" > "$w/blender-$s.matched.json"
      compare_json "$w/ref-aobox-normals.ply" "$w/blender-$s.ply" > "$w/blender-$s.unmatched.json"
    done
    for k in "${mc_rays[@]}"; do
      run "$aobox" bake "$w/blender-${blender_samples[0]}.ply" "${dist[@]}" --rays "$k" -o "$w/mc-$k.ply" -q --report "$w/mc-$k.report.json"
      compare_json "$w/ref.ply" "$w/mc-$k.ply" > "$w/mc-$k.matched.json"
    done
    for q in "${presets[@]}"; do
      run "$aobox" bake "$w/blender-${blender_samples[0]}.ply" "${dist[@]}" --method cache --quality "$q" -o "$w/cache-$q.ply" -q --report "$w/cache-$q.report.json"
      compare_json "$w/ref.ply" "$w/cache-$q.ply" > "$w/cache-$q.matched.json"
    done
  fi
  python3 "$root/tools/blender_accuracy_table.py" "$w" "$case" "$out/$tag.json" "$out/$tag.md"
  echo "== $case done ($(date -u +%H:%M) UTC, load $(cut -d' ' -f1-3 /proc/loadavg))" >&2
done
