#!/usr/bin/env bash
# What users run today, for the side-by-side of docs/accuracy.md: Blender's
# Cycles ambient-occlusion bake, headless on the CPU (`blender -b --python`),
# either per vertex (to a point-domain colour attribute, written as a PLY
# with Blender's normals and float vertex colours and no `ao`) or to an
# image over the mesh's first UV map (written as Blender writes it: RGBA
# OpenEXR, alpha 1 on baked texels, 0 elsewhere). `aobox compare` reads both
# like bakes of its own. Installs Blender with apt-get when it is missing
# (Debian 12: 3.4.1); not part of tools/install-deps.sh or tools/test.sh.
#
#   tools/blender-bake.sh MESH -o OUT.ply [--samples N] [--distance D|P%] [--threads T]
#                         [--reference REF.ply] [--aobox PATH]
#   tools/blender-bake.sh MESH -o OUT.exr --texels N [same options]
#
#   MESH          .obj, .ply or .stl (Blender has no OFF importer); for a vertex
#                 bake the vertices must keep their order through Blender's
#                 importer, which holds for PLY and for single-object OBJ
#                 (`aobox compare` refuses a different vertex count)
#   -o OUT        .ply: per-vertex bake; .exr: image bake (needs --texels);
#                 a JSON report with the times beside it (OUT.json)
#   --texels N    image bake of N x N texels (1..16384)
#   --samples N   Cycles AO samples per vertex or texel (default 256, as `aobox bake --rays`)
#   --distance    occluder distance: world units, or P% of the bounding-box
#                 diagonal as in aobox; default unbounded (a distance of 1e30)
#   --threads T   Cycles render threads (default 0 = all cores)
#   --normals blender|file
#                 blender (default): every face smooth with Blender's own vertex
#                 normals (file normals cleared); file: the file's normals as
#                 Blender imports them (custom split normals), as aobox uses
#                 them; needed where the file's normals disagree with the
#                 winding (cellar.obj: normals into the room, winding out)
#   --reference   after the bake, print `aobox compare REF OUT`
#   --aobox PATH  the aobox binary for --reference (default build/aobox)
#
# Conventions (docs/accuracy.md): every face is shaded smooth; by default
# custom (file) normals are cleared, so Cycles uses Blender's own vertex
# normals; the PLY carries them (nx, ny, nz), so `aobox bake OUT.ply` bakes
# with the same normals. The image bake has no margin: texels whose centre no
# triangle covers stay at alpha 0.
#
# Exit codes as aobox's: 1 usage, 2 Blender missing (and not installable)
# or a file missing, 4 the bake failed inside Blender.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"

usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"; }
die() { echo "blender-bake: $2" >&2; exit "$1"; }

mesh="" out="" texels=0 samples=256 normals=blender distance="" threads=0 reference="" aobox="$root/build/aobox"
while [[ $# -gt 0 ]]; do
  case "$1" in
    -o|--output) out="${2:-}"; shift 2 ;;
    --samples) samples="${2:-}"; shift 2 ;;
    --texels) texels="${2:-}"; shift 2 ;;
    --normals) normals="${2:-}"; shift 2 ;;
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
case "$out" in
  *.ply) [[ "$texels" == 0 ]] || die 1 "--texels makes an image: the output is .exr" ;;
  *.exr) [[ "$texels" =~ ^[1-9][0-9]*$ && "$texels" -le 16384 ]] || die 1 "an .exr output is an image bake: give --texels N (1..16384)" ;;
  *) die 1 "$out: the output is .ply (per-vertex bake) or .exr (image bake with --texels)" ;;
esac
[[ "$samples" =~ ^[1-9][0-9]*$ ]] || die 1 "--samples must be a positive integer, got '$samples'"
[[ "$normals" == blender || "$normals" == file ]] || die 1 "--normals is blender or file, got '$normals'"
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
  # Debian's package (3.4.1 on Debian 12); root runs apt-get itself, others through sudo.
  echo "blender-bake: blender is not installed; installing Debian's package (apt-get install -y blender)" >&2
  sudo=""
  [[ "$(id -u)" == 0 ]] || sudo="sudo"
  if ! $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y blender >&2; then
    $sudo apt-get update >&2 && $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y blender >&2 ||
      die 2 "blender could not be installed with apt-get; nothing was written"
  fi
  blender="$(command -v blender || true)"
  [[ -n "$blender" ]] || die 2 "blender is still not on PATH after apt-get; nothing was written"
fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat > "$work/bake.py" <<'PYTHON'
# Runs inside Blender: import, bake Cycles AO to a point-domain colour
# attribute (or to an image over the first UV map), write the result and a
# JSON report.
import json
import math
import struct
import sys
import time

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
mesh_path, out_path, report_path, samples, distance_text, threads, texels, named_out, normals = args
samples, threads, texels = int(samples), int(threads), int(texels)
t_start = time.perf_counter()

bpy.ops.wm.read_factory_settings(use_empty=True)
lower = mesh_path.lower()
if lower.endswith(".obj"):
    if "obj_import" in dir(bpy.ops.wm):  # Blender 3.2 and later
        bpy.ops.wm.obj_import(filepath=mesh_path)
    else:
        bpy.ops.import_scene.obj(filepath=mesh_path, split_mode="OFF")
elif lower.endswith(".ply"):
    if "ply_import" in dir(bpy.ops.wm):  # Blender 4
        bpy.ops.wm.ply_import(filepath=mesh_path)
    else:
        bpy.ops.import_mesh.ply(filepath=mesh_path)
else:
    if "stl_import" in dir(bpy.ops.wm):
        bpy.ops.wm.stl_import(filepath=mesh_path)
    else:
        bpy.ops.import_mesh.stl(filepath=mesh_path)
objects = [o for o in bpy.context.scene.objects if o.type == "MESH"]
if not objects:
    raise SystemExit("no mesh object after import")
bpy.ops.object.select_all(action="DESELECT")
for o in objects:
    o.select_set(True)
bpy.context.view_layer.objects.active = objects[0]
if len(objects) > 1:
    if not texels:
        raise SystemExit(f"{len(objects)} mesh objects after import: a vertex bake needs one (vertex order)")
    bpy.ops.object.join()  # an image bake needs no vertex order
obj = bpy.context.view_layer.objects.active
mesh = obj.data
# Importers may rotate (OBJ: Y up to Z up); baking in the object's own frame
# keeps the geometry as it is, and AO does not depend on the frame anyway.
# Smooth shading; with --normals blender, Blender's own vertex normals (file
# normals, imported as custom split normals, are cleared): the normals the
# PLY below carries. With --normals file, the custom normals shade (auto
# smooth at 180 degrees keeps every one of them).
if normals == "blender":
    if mesh.has_custom_normals:
        bpy.ops.mesh.customdata_custom_splitnormals_clear()
    mesh.use_auto_smooth = False
else:
    if not mesh.has_custom_normals:
        raise SystemExit("--normals file: the importer gave no custom normals (the file has none?)")
    mesh.use_auto_smooth = True
    mesh.auto_smooth_angle = math.pi
    # Cycles turns a shading normal to the side of the face's winding, so a
    # face whose file normals point against its winding (cellar.obj) would be
    # baked from its other side: such faces are flipped, keeping the normals.
    mesh.calc_normals_split()
    corner = {}
    flip = set()
    for p in mesh.polygons:
        ns = [mesh.loops[i].normal.copy() for i in p.loop_indices]
        for i, n in zip(p.loop_indices, ns):
            corner[(p.index, mesh.loops[i].vertex_index)] = n
        if p.normal.dot(sum(ns, ns[0] * 0)) < 0:
            flip.add(p.index)
    if flip:
        import bmesh
        bm = bmesh.new()
        bm.from_mesh(mesh)
        bm.faces.ensure_lookup_table()
        for i in flip:
            bm.faces[i].normal_flip()
        bm.to_mesh(mesh)
        bm.free()
        mesh.normals_split_custom_set([corner[(p.index, mesh.loops[i].vertex_index)]
                                       for p in mesh.polygons for i in p.loop_indices])
    print(f"aobox: {len(flip)} of {len(mesh.polygons)} faces flipped to agree with their file normals")
for p in mesh.polygons:
    p.use_smooth = True
mesh.update()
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
scene.cycles.use_adaptive_sampling = False  # exactly `samples` per point, as aobox's --rays
scene.cycles.use_denoising = False
if threads > 0:
    scene.render.threads_mode = "FIXED"
    scene.render.threads = threads
if scene.world is None:
    scene.world = bpy.data.worlds.new("World")
scene.world.light_settings.distance = max_distance  # Cycles' AO bake distance

material = bpy.data.materials.new("aobox-bake")
material.use_nodes = True
mesh.materials.clear()
mesh.materials.append(material)
if texels:
    if not mesh.uv_layers:
        raise SystemExit("the mesh has no UV map: an image bake needs one")
    mesh.uv_layers.active_index = 0
    # Float RGBA, cleared to alpha 0: texels the bake does not reach stay 0.
    image = bpy.data.images.new("aobox-bake", width=texels, height=texels, alpha=True, float_buffer=True)
    image.generated_color = (0.0, 0.0, 0.0, 0.0)
    node = material.node_tree.nodes.new("ShaderNodeTexImage")
    node.image = image
    material.node_tree.nodes.active = node
    scene.render.bake.target = "IMAGE_TEXTURES"
    scene.render.bake.margin = 0  # no dilation: coverage is what the bake reached
    scene.render.bake.use_clear = False  # keep the generated alpha 0 where nothing is baked
else:
    # Per-vertex (point-domain) float colour, the bake's target.
    attribute = mesh.color_attributes.new(name="ao", type="FLOAT_COLOR", domain="POINT")
    mesh.color_attributes.active_color = attribute
    scene.render.bake.target = "VERTEX_COLORS"

t_bake = time.perf_counter()
bpy.ops.object.bake(type="AO", target=scene.render.bake.target)
t_bake = time.perf_counter() - t_bake

t_write = time.perf_counter()
if texels:
    image.filepath_raw = out_path
    image.file_format = "OPEN_EXR"
    image.use_half_precision = False  # 32-bit float, as aobox's default EXR
    image.save()
else:
    colours = mesh.color_attributes["ao"].data
    if len(colours) != len(mesh.vertices):
        raise SystemExit(f"the bake gave {len(colours)} values for {len(mesh.vertices)} vertices")
    # Binary PLY: positions, Blender's vertex normals (what Cycles shaded
    # with), the baked colour as float red, green, blue (linear, as baked).
    with open(out_path, "wb") as f:
        f.write(b"ply\nformat binary_little_endian 1.0\n")
        f.write(f"comment Blender {bpy.app.version_string} Cycles AO bake, samples={samples}, distance={max_distance:g}\n".encode())
        f.write(f"element vertex {len(mesh.vertices)}\n".encode())
        f.write(b"property float x\nproperty float y\nproperty float z\n")
        f.write(b"property float nx\nproperty float ny\nproperty float nz\n")
        f.write(b"property float red\nproperty float green\nproperty float blue\n")
        f.write(f"element face {len(mesh.polygons)}\nproperty list uchar int vertex_indices\nend_header\n".encode())
        record = struct.Struct("<9f")
        shading = [v.normal for v in mesh.vertices]
        if normals == "file":  # the custom normal of each vertex's first corner, as the bake takes it
            mesh.calc_normals_split()
            seen = set()
            for loop in mesh.loops:
                if loop.vertex_index not in seen:
                    seen.add(loop.vertex_index)
                    shading[loop.vertex_index] = loop.normal
        f.write(b"".join(record.pack(*v.co, *n, *c.color[:3]) for v, n, c in zip(mesh.vertices, shading, colours)))
        f.write(b"".join(struct.pack(f"<B{len(p.vertices)}i", len(p.vertices), *p.vertices) for p in mesh.polygons))
t_write = time.perf_counter() - t_write
with open(report_path, "w") as f:
    json.dump({"blender_version": bpy.app.version_string, "input": mesh_path, "output": named_out,
               "kind": "image" if texels else "vertex", "texels": texels, "normals": normals,
               "samples": samples, "threads": threads, "max_distance_world": max_distance,
               "vertices": len(mesh.vertices), "faces": len(mesh.polygons),
               "seconds": {"import": t_import, "bake": t_bake, "write": t_write,
                           "total": time.perf_counter() - t_start}}, f, indent=2)
PYTHON

report="${out%.*}.json"
# Write beside the target and rename, as aobox does: no half-written output.
tmp_out="$work/out.${out##*.}" tmp_report="$work/out.json"
if ! "$blender" --background --factory-startup --python-exit-code 1 --python "$work/bake.py" -- \
    "$(realpath "$mesh")" "$tmp_out" "$tmp_report" "$samples" "$distance" "$threads" "$texels" "$out" "$normals" > "$work/blender.log" 2>&1; then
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
