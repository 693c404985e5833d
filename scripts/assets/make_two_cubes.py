# Authors tests/assets/two_cubes.glb with Blender, as a user would: a floor, a red and a green
# cube, a point light and a camera, exported as GLB with lights and cameras. Run by hand (CI
# never needs Blender):
#   blender -b --factory-startup --python scripts/assets/make_two_cubes.py -- tests/assets/two_cubes.glb
# The output is made here from primitives and is CC0, like the script.
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)


def material(name, rgb):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Metallic"].default_value = 0.0
    bsdf.inputs["Roughness"].default_value = 0.8
    return m


def add(obj, mat):
    obj.data.materials.append(mat)
    return obj


bpy.ops.mesh.primitive_plane_add(size=4.0, location=(0, 0, 0))
add(bpy.context.object, material("Floor", (0.5, 0.5, 0.5))).name = "Floor"
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(-0.8, 0, 0.5))
add(bpy.context.object, material("Red", (0.8, 0.05, 0.05))).name = "RedCube"
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.8, 0, 0.5))
add(bpy.context.object, material("Green", (0.05, 0.8, 0.05))).name = "GreenCube"

light = bpy.data.lights.new("Lamp", type="POINT")
light.energy = 100.0  # watts
light.shadow_soft_size = 0.1
lamp = bpy.data.objects.new("Lamp", light)
lamp.location = (0, -1, 2.5)
bpy.context.collection.objects.link(lamp)

cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
cam.location = (0, -6, 3)
bpy.context.collection.objects.link(cam)
track = cam.constraints.new("TRACK_TO")
track.target = bpy.data.objects["RedCube"]
bpy.context.view_layer.update()
# Bake the constraint into the transform: the exporter writes the evaluated matrix either way.
cam.matrix_world = cam.matrix_world.copy()

bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", export_lights=True,
                          export_cameras=True, export_yup=True, export_apply=True)
