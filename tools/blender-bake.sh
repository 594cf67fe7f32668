#!/usr/bin/env bash
# What users run today, for the side-by-side of docs/accuracy.md: Blender's
# Cycles ambient-occlusion bake of a mesh to per-vertex colours, headless on
# the CPU, written as a PLY with a float `ao` per vertex that `aobox compare`
# reads like a bake of aobox's own. Optional: nothing in aobox needs Blender
# and no test runs this script.
#
#   tools/blender-bake.sh MESH -o OUT.ply [--samples N] [--distance D|P%] [--threads T]
#                         [--reference REF.ply] [--aobox PATH]
#
#   MESH          .obj, .ply or .stl (Blender has no OFF importer); vertices must
#                 keep their order through Blender's importer, which holds for
#                 PLY and for OBJ without per-corner normals or UVs that split
#                 vertices (`aobox compare` refuses a different vertex count)
#   -o OUT.ply    the bake; a JSON report with the times beside it (OUT.json)
#   --samples N   Cycles AO samples per vertex (default 256, as `aobox bake --rays`)
#   --distance    occluder distance: world units, or P% of the bounding-box
#                 diagonal as in aobox; default unbounded (a distance of 1e30)
#   --threads T   Cycles render threads (default 0 = all cores)
#   --reference   after the bake, print `aobox compare REF.ply OUT.ply`
#   --aobox PATH  the aobox binary for --reference (default build/aobox)
#
# Exit codes as aobox's: 1 usage, 2 Blender missing or a file missing, 4 the
# bake failed inside Blender.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"

usage() { sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "blender-bake: $2" >&2; exit "$1"; }

mesh="" out="" samples=256 distance="" threads=0 reference="" aobox="$root/build/aobox"
while [[ $# -gt 0 ]]; do
  case "$1" in
    -o|--output) out="${2:-}"; shift 2 ;;
    --samples) samples="${2:-}"; shift 2 ;;
    --distance) distance="${2:-}"; shift 2 ;;
    --threads) threads="${2:-}"; shift 2 ;;
    --reference) reference="${2:-}"; shift 2 ;;
    --aobox) aobox="${2:-}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    -*) die 1 "unknown option $1 (see --help)" ;;
    *) [[ -z "$mesh" ]] || die 1 "one mesh only (got '$mesh' and '$1')"; mesh="$1"; shift ;;
  esac
done
[[ -n "$mesh" && -n "$out" ]] || { usage >&2; exit 1; }
[[ "$out" == *.ply ]] || die 1 "$out: the output is a .ply (it carries the float 'ao')"
[[ "$samples" =~ ^[1-9][0-9]*$ ]] || die 1 "--samples must be a positive integer, got '$samples'"
[[ "$threads" =~ ^[0-9]+$ ]] || die 1 "--threads must be a non-negative integer, got '$threads'"
[[ -z "$distance" || "$distance" =~ ^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?%?$ ]] ||
  die 1 "--distance must be a positive number or a percentage, got '$distance'"
[[ -f "$mesh" ]] || die 2 "$mesh: no such file"
case "${mesh,,}" in
  *.obj|*.ply|*.stl) ;;
  *) die 1 "$mesh: Blender imports .obj, .ply and .stl here" ;;
esac
[[ -d "$(dirname "$out")" ]] || die 2 "$out: folder '$(dirname "$out")' does not exist"

blender="$(command -v blender || true)"
if [[ -z "$blender" ]]; then
  die 2 "blender is not installed, so there is nothing to compare with (Debian: apt-get install blender); nothing was written"
fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat > "$work/bake.py" <<'PYTHON'
# Runs inside Blender: import, bake Cycles AO to a per-vertex colour
# attribute, write an ascii PLY with float ao, and a JSON report.
import json
import math
import sys
import time

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
mesh_path, out_path, report_path, samples, distance_text, threads = args
samples, threads = int(samples), int(threads)
t_start = time.perf_counter()

bpy.ops.wm.read_factory_settings(use_empty=True)
lower = mesh_path.lower()
if lower.endswith(".obj"):
    if hasattr(bpy.ops.wm, "obj_import"):  # Blender 3.2 and later
        bpy.ops.wm.obj_import(filepath=mesh_path)
    else:
        bpy.ops.import_scene.obj(filepath=mesh_path, split_mode="OFF")
elif lower.endswith(".ply"):
    if hasattr(bpy.ops.wm, "ply_import"):  # Blender 4
        bpy.ops.wm.ply_import(filepath=mesh_path)
    else:
        bpy.ops.import_mesh.ply(filepath=mesh_path)
else:
    if hasattr(bpy.ops.wm, "stl_import"):
        bpy.ops.wm.stl_import(filepath=mesh_path)
    else:
        bpy.ops.import_mesh.stl(filepath=mesh_path)
objects = [o for o in bpy.context.scene.objects if o.type == "MESH"]
if len(objects) != 1:
    raise SystemExit(f"expected one mesh object after import, got {len(objects)}")
obj = objects[0]
mesh = obj.data
# Importers may rotate (OBJ: Y up to Z up); baking in the object's own frame
# keeps the geometry as it is, and AO does not depend on the frame anyway.
t_import = time.perf_counter() - t_start

lo = [min(v.co[i] for v in mesh.vertices) for i in range(3)]
hi = [max(v.co[i] for v in mesh.vertices) for i in range(3)]
diagonal = math.dist(lo, hi)
if not distance_text:
    max_distance = 1e30  # unbounded, as aobox's default
elif distance_text.endswith("%"):
    max_distance = float(distance_text[:-1]) / 100.0 * diagonal
else:
    max_distance = float(distance_text)

scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = samples
scene.cycles.use_denoising = False
if threads > 0:
    scene.render.threads_mode = "FIXED"
    scene.render.threads = threads
if scene.world is None:
    scene.world = bpy.data.worlds.new("World")
scene.world.light_settings.distance = max_distance  # Cycles' AO bake distance
scene.render.bake.target = "VERTEX_COLORS"

# Per-vertex (point-domain) float colour, the bake's target.
attribute = mesh.color_attributes.new(name="ao", type="FLOAT_COLOR", domain="POINT")
mesh.color_attributes.active_color = attribute
if not mesh.materials:
    mesh.materials.append(bpy.data.materials.new("aobox-bake"))
bpy.ops.object.select_all(action="DESELECT")
obj.select_set(True)
bpy.context.view_layer.objects.active = obj

t_bake = time.perf_counter()
bpy.ops.object.bake(type="AO", target="VERTEX_COLORS")
t_bake = time.perf_counter() - t_bake

values = [c.color[0] for c in mesh.color_attributes["ao"].data]
if len(values) != len(mesh.vertices):
    raise SystemExit(f"the bake gave {len(values)} values for {len(mesh.vertices)} vertices")
with open(out_path, "w") as f:
    f.write("ply\nformat ascii 1.0\n")
    f.write(f"comment Blender {bpy.app.version_string} Cycles AO bake, samples={samples}, distance={max_distance:g}\n")
    f.write(f"element vertex {len(mesh.vertices)}\n")
    f.write("property float x\nproperty float y\nproperty float z\nproperty float ao\n")
    f.write("property uchar red\nproperty uchar green\nproperty uchar blue\n")
    f.write(f"element face {len(mesh.polygons)}\nproperty list uchar int vertex_indices\nend_header\n")
    for v, a in zip(mesh.vertices, values):
        grey = max(0, min(255, round(255 * a)))
        f.write(f"{v.co.x:.9g} {v.co.y:.9g} {v.co.z:.9g} {a:.9g} {grey} {grey} {grey}\n")
    for p in mesh.polygons:
        f.write(f"{len(p.vertices)} " + " ".join(str(i) for i in p.vertices) + "\n")
with open(report_path, "w") as f:
    json.dump({"blender_version": bpy.app.version_string, "input": mesh_path, "output": out_path,
               "samples": samples, "threads": threads, "max_distance_world": max_distance,
               "vertices": len(mesh.vertices), "faces": len(mesh.polygons),
               "seconds": {"import": t_import, "bake": t_bake, "total": time.perf_counter() - t_start}}, f, indent=2)
PYTHON

report="${out%.ply}.json"
# Write beside the target and rename, as aobox does: no half-written output.
tmp_out="$work/out.ply" tmp_report="$work/out.json"
if ! "$blender" --background --factory-startup --python-exit-code 1 --python "$work/bake.py" -- \
    "$(realpath "$mesh")" "$tmp_out" "$tmp_report" "$samples" "$distance" "$threads" > "$work/blender.log" 2>&1; then
  tail -20 "$work/blender.log" >&2
  die 4 "the Blender bake failed (log above)"
fi
cp "$tmp_out" "$out.tmp-$$" && mv "$out.tmp-$$" "$out"
cp "$tmp_report" "$report.tmp-$$" && mv "$report.tmp-$$" "$report"
echo "blender-bake: wrote $out and $report"
cat "$report"
if [[ -n "$reference" ]]; then
  "$aobox" compare "$reference" "$out"
fi
