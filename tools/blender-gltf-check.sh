#!/usr/bin/env bash
# Blender 3.4 (Debian's `blender`) imports aobox's glTF output headless, and
# what aobox wrote is there (issue 20): a vertex bake's COLOR_0 as a colour
# attribute on every mesh, and a lightmap bake's PNG as an image texture
# feeding the material's Occlusion input (the importer's glTF Settings group).
# Run by tools/test.sh when Blender is installed, and as the CTest
# `blender_gltf_import` (label blender): ctest --test-dir build -L blender -R gltf.
#
#   tools/blender-gltf-check.sh AOBOX [INPUT.glb]
#
# INPUT defaults to BoxTextured.glb of Debian's assimp-testmodels (a textured
# box with UVs). Exit codes: 0 both imports carry the bake, 1 they do not,
# 2 Blender, python3-numpy or the input missing.
set -euo pipefail
aobox="$1"
input="${2:-/usr/share/assimp/models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb}"
fail() { echo "blender-gltf-check: $2" >&2; exit "$1"; }
command -v blender > /dev/null || fail 2 "blender is not installed (apt-get install blender)"
[[ -f "$input" ]] || fail 2 "$input: no such file (apt-get install assimp-testmodels, or name a .glb)"
# Blender's glTF importer needs numpy (Debian: python3-numpy, not a
# dependency of the blender package).
/usr/bin/python3 -c "import numpy" 2> /dev/null || fail 2 "python3-numpy is not installed (Blender's glTF importer needs it)"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$aobox" bake "$input" -o "$work/vertex.glb" --rays 32 -q
"$aobox" bake "$input" -o "$work/lightmap.glb" --texels 64 --rays 32 -q

cat > "$work/check.py" << 'PY'
import sys
import numpy
# Blender 3.4's importer uses numpy.bool, which numpy 1.24 (Debian 12) removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool
import bpy

def imported(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    return [m for m in bpy.data.meshes], [m for m in bpy.data.materials if m.node_tree]

def feeds_occlusion(material):
    # The lightmap image -> (Separate Color, R) -> the glTF Settings group's Occlusion input.
    links = material.node_tree.links
    reached = {n for n in material.node_tree.nodes
               if n.type == "TEX_IMAGE" and n.image and n.image.name.startswith("aobox_occlusion")}
    for _ in range(2):
        reached |= {l.to_node for l in links if l.from_node in reached}
    return any(l.to_socket.name == "Occlusion" and l.from_node in reached for l in links)

vertex, lightmap = sys.argv[sys.argv.index("--") + 1:]
meshes, _ = imported(vertex)
without_colour = [m.name for m in meshes if len(m.color_attributes) == 0]
print("vertex bake:", len(meshes), "meshes; without a colour attribute:", without_colour)
_, materials = imported(lightmap)
with_occlusion = [m.name for m in materials if feeds_occlusion(m)]
print("lightmap bake:", len(materials), "materials; with the aobox occlusion texture:", with_occlusion)
ok = meshes and not without_colour and materials and len(with_occlusion) == len(materials)
sys.exit(0 if ok else 1)
PY
blender -b --factory-startup --python-exit-code 1 --python "$work/check.py" -- "$work/vertex.glb" "$work/lightmap.glb" \
  > "$work/log" 2>&1 || { cat "$work/log"; fail 1 "Blender's import lacks the colour attribute or the occlusion texture"; }
grep -E "^(vertex|lightmap) bake:" "$work/log"
echo "blender-gltf-check: Blender imports the colour attribute and the occlusion texture"
