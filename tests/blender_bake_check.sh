#!/usr/bin/env bash
# CTest `blender_bake_and_compare` (label blender, registered only when Blender
# is installed): one small vertex bake and one small image bake through
# tools/blender-bake.sh, each read back by `aobox compare` against an aobox
# bake of the same thing, with the channel it must take and a bound on the
# RMSE that a wrong channel, a flipped image or lost normals would exceed.
#
#   tests/blender_bake_check.sh AOBOX BLENDER_BAKE_SH MESHES_DIR
set -euo pipefail
aobox="$1" bake="$2" meshes="$3"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "blender_bake_check: $*" >&2; exit 1; }
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
below() { python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < float(sys.argv[2]) else 1)" "$1" "$2"; }

# Vertex bake: the bunny at 64 samples; aobox bakes Blender's output PLY (its
# normals) at 1024 rays. Noise of 64 samples alone is an RMSE of about 0.03.
"$bake" "$meshes/bunny.obj" -o "$work/blender.ply" --samples 64 > "$work/log" 2>&1 || { cat "$work/log"; fail "vertex bake"; }
"$aobox" bake "$work/blender.ply" -o "$work/aobox.ply" --rays 1024 -q
"$aobox" compare "$work/aobox.ply" "$work/blender.ply" --format json > "$work/vertex.json"
cat "$work/vertex.json"
[[ "$(field "$work/vertex.json" test_value)" == "R (float red)" ]] || fail "the vertex bake's value is not its float red"
[[ "$(field "$work/vertex.json" count)" == 1839 ]] || fail "not every vertex compared"
below "$(field "$work/vertex.json" rmse)" 0.06 || fail "vertex RMSE too large"

# Image bake: the cellar's lightmap UVs with its file normals, 128 x 128
# texels, 64 samples, D unbounded (a closed room: 0 almost everywhere; at a
# finite D Blender's sub-texel jitter brightens it, docs/accuracy.md). Both
# cover 1347 texels where the images register; a flipped or shifted image
# shares far fewer.
"$bake" "$meshes/cellar.obj" -o "$work/blender.exr" --texels 128 --samples 64 --normals file > "$work/log" 2>&1 ||
  { cat "$work/log"; fail "image bake"; }
"$aobox" bake "$meshes/cellar.obj" --texels 128 -o "$work/aobox.exr" --coverage --rays 256 -q
"$aobox" compare "$work/aobox.exr" "$work/blender.exr" --skip-inside --format json > "$work/image.json"
cat "$work/image.json"
[[ "$(field "$work/image.json" test_value)" == "R" ]] || fail "the image bake's value is not R (= G = B)"
below 1000 "$(field "$work/image.json" count)" || fail "fewer than 1000 texels compared"
below "$(field "$work/image.json" rmse)" 0.06 || fail "image RMSE too large"
echo "blender_bake_check: both bakes read and within bounds"
