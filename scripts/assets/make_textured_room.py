# Authors tests/assets/textured_room.glb with Blender, as a user would (issue 31): a closed room
# with a tiled floor texture, walls of two colours, a window whose opening carries an alpha-masked
# grille, an emissive strip on the ceiling, a point light and a camera. Run by hand (CI never
# needs Blender):
#   blender -b --factory-startup --python scripts/assets/make_textured_room.py -- tests/assets/textured_room.glb
# Everything is made here from primitives and generated pixels: CC0, like the script.
import math
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)

# The room, in Blender's Z-up metres: x in [-2, 2], y in [-1.5, 1.5], z in [0, 2.5]. The window is
# an opening in the +x wall, y in [-0.6, 0.6], z in [0.8, 1.8].
W, D, H = 2.0, 1.5, 2.5
WIN_Y, WIN_Z0, WIN_Z1 = 0.6, 0.8, 1.8


def image(name, size, texel):
    img = bpy.data.images.new(name, size, size, alpha=True)
    px = []
    for j in range(size):
        for i in range(size):
            px.extend(texel(i, j))
    img.pixels = px
    img.pack()
    return img


def material(name, rgb, texture=None, emission=None, clip=False):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nodes = m.node_tree.nodes
    bsdf = nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Metallic"].default_value = 0.0
    bsdf.inputs["Roughness"].default_value = 0.9
    if texture is not None:
        tex = nodes.new("ShaderNodeTexImage")
        tex.image = texture
        tex.interpolation = "Linear"
        m.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
        if clip:
            m.node_tree.links.new(tex.outputs["Alpha"], bsdf.inputs["Alpha"])
    if clip:
        m.blend_method = "CLIP"
        m.alpha_threshold = 0.5
    if emission is not None:
        bsdf.inputs["Emission"].default_value = (*emission, 1.0)
        bsdf.inputs["Emission Strength"].default_value = 4.0
    return m


def quad(name, corners, mat, uv_repeat=(1.0, 1.0)):
    """A quad from four corners, counter-clockwise seen from the side it faces."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(corners, [], [(0, 1, 2, 3)])
    mesh.update()
    uv = mesh.uv_layers.new(name="UVMap")
    for loop, (u, v) in zip(mesh.loops, [(0, 0), (1, 0), (1, 1), (0, 1)]):
        uv.data[loop.index].uv = (u * uv_repeat[0], v * uv_repeat[1])
    mesh.materials.append(mat)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.collection.objects.link(obj)
    return obj


# Tiles: 64 x 64 texels, a light tile with a dark grout line, repeated 4 x 3 times over the floor.
tiles = image("Tiles", 64, lambda i, j: (0.25, 0.22, 0.2, 1.0) if i < 3 or j < 3 else
              (0.85, 0.8, 0.7, 1.0))
# The grille: 32 x 32 texels of bars, opaque over half the width, cut out in the other half.
bars = image("Bars", 32, lambda i, j: (0.1, 0.1, 0.1, 1.0 if (i // 4) % 2 == 0 else 0.0))

white = material("White", (0.8, 0.8, 0.8))
red = material("Red", (0.8, 0.1, 0.1))
green = material("Green", (0.1, 0.6, 0.1))
floor = material("Tiles", (1.0, 1.0, 1.0), texture=tiles)
grille = material("Grille", (1.0, 1.0, 1.0), texture=bars, clip=True)
strip = material("Strip", (0.0, 0.0, 0.0), emission=(1.0, 0.9, 0.7))

quad("Floor", [(-W, -D, 0), (W, -D, 0), (W, D, 0), (-W, D, 0)], floor, (4.0, 3.0))
quad("Ceiling", [(-W, -D, H), (-W, D, H), (W, D, H), (W, -D, H)], white)
quad("LeftWall", [(-W, -D, 0), (-W, D, 0), (-W, D, H), (-W, -D, H)], white)  # -x, facing +x
quad("RedWall", [(-W, D, 0), (W, D, 0), (W, D, H), (-W, D, H)], red)  # +y, facing -y
quad("FrontWall", [(-W, -D, 0), (-W, -D, H), (W, -D, H), (W, -D, 0)], green)  # -y, facing +y
# The +x wall, facing -x, around the window opening.
quad("WindowWallLow", [(W, -D, 0), (W, -D, WIN_Z0), (W, D, WIN_Z0), (W, D, 0)], white)
quad("WindowWallHigh", [(W, -D, WIN_Z1), (W, -D, H), (W, D, H), (W, D, WIN_Z1)], white)
quad("WindowWallLeft", [(W, -D, WIN_Z0), (W, -D, WIN_Z1), (W, -WIN_Y, WIN_Z1), (W, -WIN_Y, WIN_Z0)],
     white)
quad("WindowWallRight", [(W, WIN_Y, WIN_Z0), (W, WIN_Y, WIN_Z1), (W, D, WIN_Z1), (W, D, WIN_Z0)],
     white)
# The grille just inside the opening, facing the room.
g = 0.02
quad("Grille", [(W - g, -WIN_Y, WIN_Z0), (W - g, -WIN_Y, WIN_Z1), (W - g, WIN_Y, WIN_Z1),
                (W - g, WIN_Y, WIN_Z0)], grille, (2.0, 1.0))
# An emissive strip just under the ceiling, facing down.
quad("Strip", [(-1.2, -0.1, H - 0.01), (-1.2, 0.1, H - 0.01), (1.2, 0.1, H - 0.01),
               (1.2, -0.1, H - 0.01)], strip)

light = bpy.data.lights.new("Lamp", type="POINT")
light.energy = 60.0  # watts
light.shadow_soft_size = 0.1
lamp = bpy.data.objects.new("Lamp", light)
lamp.location = (-0.8, 0.4, 2.0)
bpy.context.collection.objects.link(lamp)

cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
cam.data.lens = 20.0
cam.location = (-1.8, -1.3, 1.6)
bpy.context.collection.objects.link(cam)
target = bpy.data.objects.new("Target", None)
target.location = (1.0, 0.5, 0.7)
bpy.context.collection.objects.link(target)
track = cam.constraints.new("TRACK_TO")
track.target = target
bpy.context.view_layer.update()
cam.matrix_world = cam.matrix_world.copy()
cam.constraints.remove(track)

bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", export_lights=True,
                          export_cameras=True, export_yup=True, export_apply=True)
