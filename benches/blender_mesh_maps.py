"""Bakes a mesh's ambient occlusion (or its normal map from a high-poly mesh) with Blender's
Cycles, and compares it with Patina's bake of the same map, texel by texel.

    blender -b --factory-startup --python benches/blender_mesh_maps.py -- \
        ao MESH.obj SIZE SAMPLES DISTANCE PATINA.png
    blender -b --factory-startup --python benches/blender_mesh_maps.py -- \
        normal LOW.obj SIZE HIGH.obj DISTANCE PATINA.png

An optional seventh argument writes Cycles' bake there as a PNG. Patina's map must be baked with `--margin 0` (texels outside the uv islands are left out of
the comparison, which uses only texels both bakes cover). Prints Cycles' bake time and the
mean and 99th-percentile absolute difference, in 8-bit levels.
"""

import sys
import time

import bpy
import numpy as np

args = sys.argv[sys.argv.index("--") + 1:]
kind, mesh_path, size = args[0], args[1], int(args[2])
third, distance, patina_png = args[3], float(args[4]), args[5]

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.render.bake.margin = 0
# This build has no denoiser, and a bake that asks for one comes out black.
scene.cycles.use_denoising = False


def import_obj(path):
    # Patina's meshes are z up, as written: keep the file's axes.
    bpy.ops.wm.obj_import(filepath=path, forward_axis="NEGATIVE_Y", up_axis="Z")
    obj = bpy.context.selected_objects[0]
    return obj


low = import_obj(mesh_path)
image = bpy.data.images.new("bake", size, size, alpha=False, float_buffer=True)
image.generated_color = (1.0, 0.0, 1.0, 1.0)
image.colorspace_settings.name = "Non-Color"
for slot in low.material_slots or [None]:
    material = slot.material if slot else None
    if material is None:
        material = bpy.data.materials.new("bake")
        low.data.materials.append(material)
    material.use_nodes = True
    node = material.node_tree.nodes.new("ShaderNodeTexImage")
    node.image = image
    material.node_tree.nodes.active = node

bpy.ops.object.select_all(action="DESELECT")
if kind == "ao":
    scene.world = bpy.data.worlds.new("world")
    scene.world.light_settings.distance = distance
    scene.cycles.samples = int(third)
    low.select_set(True)
    bpy.context.view_layer.objects.active = low
    start = time.time()
    bpy.ops.object.bake(type="AO", margin=0)
else:
    high = import_obj(third)
    scene.cycles.samples = 1
    for o in bpy.context.selected_objects:
        o.select_set(False)
    high.select_set(True)
    low.select_set(True)
    bpy.context.view_layer.objects.active = low
    start = time.time()
    bpy.ops.object.bake(
        type="NORMAL", normal_space="TANGENT", use_selected_to_active=True,
        cage_extrusion=distance, max_ray_distance=2 * distance, margin=0,
    )
seconds = time.time() - start
if len(args) > 6:
    # A copy of Cycles' bake to look at.
    image.filepath_raw = args[6]
    image.file_format = "PNG"
    image.save()

# Blender's rows run from the bottom of the image: flip them to a file's order.
theirs = np.array(image.pixels[:], dtype=np.float32).reshape(size, size, 4)[::-1, :, :3]
covered = ~((theirs[..., 0] > 0.99) & (theirs[..., 1] < 0.01) & (theirs[..., 2] > 0.99))
ours_image = bpy.data.images.load(patina_png)
ours_image.colorspace_settings.name = "Non-Color"
channels = ours_image.channels
ours = np.array(ours_image.pixels[:], dtype=np.float32).reshape(size, size, channels)[::-1]
if kind == "ao":
    a, b = ours[..., 0][covered], theirs[..., 0][covered]
else:
    a, b = ours[..., :3][covered].ravel(), theirs[covered].ravel()
diff = np.abs(a - b) * 255.0
print(
    f"RESULT {kind}: cycles {seconds:.2f} s; {covered.mean() * 100:.1f}% of texels compared; "
    f"mean |patina - cycles| {diff.mean():.2f} levels, 99th percentile {np.percentile(diff, 99):.1f}, "
    f"patina mean {a.mean() * 255:.1f}, cycles mean {b.mean() * 255:.1f}"
)
