# Builds the test office in Blender and exports it with Blender's own glTF
# exporter (defaults + punctual lights), the way a designer would.
#
#   blender -b --factory-startup --python make_office.py -- office.glb
#   blender -b --factory-startup --python make_office.py -- office_inward.glb --inward
#   blender -b --factory-startup --python make_office.py -- office_instanced.glb --chairs
#
# Default: the room is ONE object (a scaled cube, normals outwards as Blender
# makes them) with three material slots Wall / Floor / Ceiling, all
# double-sided (Blender's default: backface culling off). --inward: the same
# room with its faces flipped inwards and single-sided materials (backface
# culling on). --chairs: adds four linked-duplicate chairs (one mesh, four
# nodes).
# Both variants: a textured desk (desk_wood.png, written beside the output)
# on four cylinder legs, two single-sided emissive ceiling panels, a spot
# light, a point light and a camera. Units: metres; Blender is +Z up, the
# exporter writes glTF's +Y up.
import math
import os
import sys

import bmesh
import bpy
from mathutils import Vector

argv = sys.argv[sys.argv.index("--") + 1:]
out_path = os.path.abspath(argv[0])
inward = "--inward" in argv
chairs = "--chairs" in argv

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


def material(name, rgb, double_sided=True, emission=None, strength=1.0, image=None):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    m.use_backface_culling = not double_sided
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Roughness"].default_value = 1.0
    if emission is not None:
        bsdf.inputs["Emission"].default_value = (*emission, 1.0)
        bsdf.inputs["Emission Strength"].default_value = strength
    if image is not None:
        tex = m.node_tree.nodes.new("ShaderNodeTexImage")
        tex.image = image
        m.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    return m


def link(obj):
    scene.collection.objects.link(obj)
    return obj


def box(name, lo, hi, materials, face_material=None, flip=False):
    """An axis-aligned box [lo, hi] (Blender coordinates) as one mesh object."""
    me = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=1.0)
    for v in bm.verts:
        v.co.x = lo[0] + (v.co.x + 0.5) * (hi[0] - lo[0])
        v.co.y = lo[1] + (v.co.y + 0.5) * (hi[1] - lo[1])
        v.co.z = lo[2] + (v.co.z + 0.5) * (hi[2] - lo[2])
    bm.normal_update()
    for f in bm.faces:
        f.material_index = face_material(f.normal) if face_material else 0
    if flip:
        bmesh.ops.reverse_faces(bm, faces=bm.faces[:])
    bm.to_mesh(me)
    bm.free()
    for m in materials:
        me.materials.append(m)
    # Blender's cube UVs are written by create_cube only with calc_uvs; give
    # every face the whole texture so that the texture's footprint is the
    # whole image.
    uv = me.uv_layers.new(name="UVMap")
    for poly in me.polygons:
        for k, li in enumerate(poly.loop_indices):
            uv.data[li].uv = [(0, 0), (1, 0), (1, 1), (0, 1)][k % 4]
    return link(bpy.data.objects.new(name, me))


# Room 5 x 4 x 3 m: x in [0, 5], y in [0, 4] (glTF -Z), z in [0, 3] (up).
wall = material("Wall", (0.6, 0.6, 0.6), double_sided=not inward)
floor = material("Floor", (0.3, 0.25, 0.2), double_sided=not inward)
ceiling = material("Ceiling", (0.8, 0.8, 0.8), double_sided=not inward)


def room_slot(normal):
    if normal.z < -0.5:
        return 1  # Floor (outward normal points down).
    if normal.z > 0.5:
        return 2  # Ceiling.
    return 0


box("Room", (0, 0, 0), (5, 4, 3), [wall, floor, ceiling], room_slot, flip=inward)

# The desk texture: 4 x 4 texels of two wood tones, sRGB 8-bit.
tex_path = os.path.join(os.path.dirname(out_path), "desk_wood.png")
img = bpy.data.images.new("desk_wood", 4, 4, alpha=False)
light_wood, dark_wood = (0.78, 0.57, 0.35), (0.47, 0.30, 0.16)
pixels = []
for y in range(4):
    for x in range(4):
        pixels += [*(light_wood if (x + y) % 2 == 0 else dark_wood), 1.0]
img.pixels = pixels
img.filepath_raw = tex_path
img.file_format = "PNG"
img.save()
desk_mat = material("DeskWood", (1.0, 1.0, 1.0), image=img)
leg_mat = material("Steel", (0.4, 0.4, 0.42))

# Desk top 1.6 x 0.8 x 0.04 m with its top at 0.74 m; legs stop 1 cm below
# the top and 1 cm above the floor would float, so they touch both.
box("Desk", (1.7, 1.6, 0.70), (3.3, 2.4, 0.74), [desk_mat])
for i, (x, y) in enumerate([(1.8, 1.7), (3.2, 1.7), (1.8, 2.3), (3.2, 2.3)]):
    bpy.ops.mesh.primitive_cylinder_add(vertices=12, radius=0.025, depth=0.70,
                                        location=(x, y, 0.35))
    leg = bpy.context.active_object
    leg.name = "DeskLeg" if i == 0 else "DeskLeg"  # Duplicate names on purpose.
    leg.data.materials.append(leg_mat)

# Two emissive ceiling panels 1.2 x 0.6 m, 1 cm below the ceiling, facing down.
panel_mat = material("Panel", (0.8, 0.8, 0.8), double_sided=False,
                     emission=(1.0, 1.0, 1.0), strength=400.0)
for name, y in (("PanelA", 1.2), ("PanelB", 2.8)):
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(2.5, y, 2.99))
    p = bpy.context.active_object
    p.name = name
    p.scale = (1.2, 0.6, 1.0)
    p.rotation_euler = (math.pi, 0, 0)  # Normal -Z: facing the room.
    p.data.materials.append(panel_mat)

spot_data = bpy.data.lights.new("SpotData", type="SPOT")
spot_data.energy = 60.0
spot_data.spot_size = math.radians(50)
spot_data.spot_blend = 0.3
spot = link(bpy.data.objects.new("Spot", spot_data))
spot.location = (2.5, 2.0, 2.9)  # Blender lights point along their -Z: down.
point_data = bpy.data.lights.new("PointData", type="POINT")
point_data.energy = 40.0
lamp = link(bpy.data.objects.new("Point", point_data))
lamp.location = (0.8, 3.2, 1.8)

cam = link(bpy.data.objects.new("Camera", bpy.data.cameras.new("CameraData")))
cam.location = (4.8, 0.2, 2.4)
# Aim at the far corner above the desk (Blender cameras look along -Z).
cam.rotation_euler = (Vector((1.0, 3.6, 0.6)) - cam.location).to_track_quat("-Z", "Y").to_euler()
cam.data.lens = 18.0

if chairs:
    seat = material("ChairSeat", (0.2, 0.3, 0.6))
    bpy.ops.mesh.primitive_cube_add(size=0.45, location=(2.5, 1.0, 0.45))
    chair = bpy.context.active_object
    chair.name = "Chair"
    chair.scale = (1.0, 1.0, 0.1)
    chair.data.materials.append(seat)
    for i, (x, y) in enumerate([(2.0, 3.0), (3.0, 3.0), (1.2, 1.0)]):
        c = chair.copy()  # Linked duplicate: the same mesh data.
        c.name = "Chair.%03d" % (i + 1)
        c.location = (x, y, 0.45)
        link(c)

# Blender 3.4's exporter has no GPU-instancing option (it arrived in 3.6):
# linked duplicates become nodes sharing one mesh. EXT_mesh_gpu_instancing
# is tested with the hand-written make_gpu_instanced.py.
bpy.ops.export_scene.gltf(filepath=out_path, export_format="GLB", export_lights=True,
                          export_cameras=True)
print("wrote", out_path)
