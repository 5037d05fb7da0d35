# Blender's side of the whole-bake comparison (`benches/bake.rs` prints Patina's side):
# a Cycles CPU bake of an emission shader, Noise Texture (fBm, 8 octaves: Blender's
# "Detail" 7) -> Color Ramp, onto a 2048 x 2048 image, 1 sample, saved as PNG.
#
#   blender -b --factory-startup -noaudio --python benches/blender_bake.py -- OUT.png [SIZE] [THREADS]
#
# Prints the bake's own time (bpy.ops.object.bake) and the save's; the whole process,
# start-up included, is what `/usr/bin/time` around the command gives.
import sys
import time

import bpy

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
out = args[0] if args else "/tmp/blender_bake.png"
size = int(args[1]) if len(args) > 1 else 2048
threads = int(args[2]) if len(args) > 2 else 0

scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 1
scene.cycles.use_denoising = False
scene.cycles.bake_type = "EMIT"
if threads:
    scene.render.threads_mode = "FIXED"
    scene.render.threads = threads

for o in list(bpy.data.objects):
    bpy.data.objects.remove(o, do_unlink=True)
bpy.ops.mesh.primitive_plane_add(size=2)
plane = bpy.context.active_object

mat = bpy.data.materials.new("noise_ramp")
mat.use_nodes = True
nodes, links = mat.node_tree.nodes, mat.node_tree.links
nodes.clear()
coord = nodes.new("ShaderNodeTexCoord")
noise = nodes.new("ShaderNodeTexNoise")
noise.noise_dimensions = "3D"
noise.inputs["Scale"].default_value = 4.0
noise.inputs["Detail"].default_value = 7.0
noise.inputs["Roughness"].default_value = 0.5
ramp = nodes.new("ShaderNodeValToRGB")
ramp.color_ramp.elements[0].color = (0.1, 0.05, 0.02, 1.0)
ramp.color_ramp.elements[1].color = (0.9, 0.7, 0.4, 1.0)
emit = nodes.new("ShaderNodeEmission")
output = nodes.new("ShaderNodeOutputMaterial")
links.new(coord.outputs["UV"], noise.inputs["Vector"])
links.new(noise.outputs["Fac"], ramp.inputs["Fac"])
links.new(ramp.outputs["Color"], emit.inputs["Color"])
links.new(emit.outputs["Emission"], output.inputs["Surface"])
image = bpy.data.images.new("bake", width=size, height=size)
target = nodes.new("ShaderNodeTexImage")
target.image = image
nodes.active = target
plane.data.materials.append(mat)

t = time.perf_counter()
bpy.ops.object.bake(type="EMIT")
baked = time.perf_counter() - t
image.filepath_raw = out
image.file_format = "PNG"
t = time.perf_counter()
image.save()
saved = time.perf_counter() - t
print(f"blender bake {size}x{size}: bake {baked:.3f} s, save {saved:.3f} s, total {baked + saved:.3f} s")
