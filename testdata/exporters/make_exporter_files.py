#!/usr/bin/env python3
"""Writes small glTF files shaped like what real exporters (Blender, SketchUp,
Revit/IFC converters, three.js editors, gltfpack, gltf-transform) write, each
showing one habit radiopt must read as its author meant or refuse clearly.

Run from anywhere:  python3 testdata/exporters/make_exporter_files.py
Writes the files below into this folder (and draco_required.gltf into
testdata/blender/); byte-identical on every run. Each starts from the bad
corpus' valid 1 m floor square (testdata/bad/make_bad_files.py base_scene) and
changes one thing. Checked by radiopt/scene/gltf_reader_test.cc
("GltfExporters") and, for the emissive-strength file, tests/solve_tool_test.cc.
"""

import copy
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "bad"))
import make_bad_files as bad  # noqa: E402


def write(name, gltf, folder=HERE):
    with open(os.path.join(folder, name), "wb") as out:
        out.write(bad.dumps(gltf).encode("utf-8"))


def main():
    # Two nodes named 'Floor' (SketchUp and three.js write duplicates).
    g = bad.base_scene()
    g["nodes"].append({"name": "Floor", "mesh": 0, "translation": [0.0, 1.0, 0.0]})
    g["scenes"][0]["nodes"].append(1)
    write("duplicate_node_names.gltf", g)

    # A mesh node with no name, its mesh neither.
    g = bad.base_scene()
    del g["nodes"][0]["name"]
    del g["meshes"][0]["name"]
    write("unnamed_mesh_node.gltf", g)

    # One mesh, two material slots (Blender's material slots).
    g = bad.base_scene()
    g["materials"].append({"name": "Red", "pbrMetallicRoughness": {
        "baseColorFactor": [0.6, 0.1, 0.1, 1.0]}})
    second = dict(g["meshes"][0]["primitives"][0], material=1)
    g["meshes"][0]["primitives"].append(second)
    g["nodes"][0]["translation"] = [0.0, 0.0, 0.0]
    write("mixed_materials.gltf", g)

    # KHR_mesh_quantization: uint16 positions 0..1000 with a node scale 1e-3.
    g = bad.base_scene()
    q = [(0, 0, 0), (1000, 0, 0), (1000, 0, 1000), (0, 0, 1000)]
    data = b"".join(struct.pack("<3Hxx", *p) for p in q)
    data += struct.pack("<6H", *bad.SQUARE_INDICES)
    g["accessors"][0].update({"componentType": 5123, "min": [0, 0, 0], "max": [1000, 0, 1000]})
    g["bufferViews"][0].update({"byteLength": 32, "byteStride": 8})
    g["bufferViews"][1].update({"byteOffset": 32, "byteLength": 12})
    g["buffers"][0].update({"byteLength": len(data), "uri": bad.data_uri(data)})
    g["nodes"][0]["scale"] = [1e-3, 1e-3, -1e-3]
    g["extensionsUsed"] = ["KHR_mesh_quantization"]
    g["extensionsRequired"] = ["KHR_mesh_quantization"]
    write("quantized_positions.gltf", g)

    # EXT_mesh_gpu_instancing: three instances of the floor, 2 m apart.
    g = bad.base_scene()
    base = bad.pack_geometry(bad.SQUARE, bad.SQUARE_INDICES)
    translations = struct.pack("<9f", 0, 0, 0, 2, 0, 0, 4, 0, 0)
    data = base + translations
    g["buffers"][0].update({"byteLength": len(data), "uri": bad.data_uri(data)})
    g["bufferViews"].append({"buffer": 0, "byteOffset": len(base), "byteLength": 36})
    g["accessors"].append({"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC3"})
    g["nodes"][0]["extensions"] = {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 2}}}
    g["extensionsUsed"] = ["EXT_mesh_gpu_instancing"]
    write("gpu_instanced.gltf", g)

    # An optional extension radiopt does not read (one warning), and a
    # required one (an error).
    g = bad.base_scene()
    g["extensionsUsed"] = ["KHR_materials_transmission"]
    g["materials"][0]["extensions"] = {"KHR_materials_transmission": {"transmissionFactor": 0.5}}
    write("unknown_optional_extension.gltf", g)
    g = copy.deepcopy(g)
    g["extensionsRequired"] = ["KHR_materials_transmission"]
    write("unknown_required_extension.gltf", g)

    # meshoptimizer compression (gltfpack -c).
    g = bad.base_scene()
    g["extensionsUsed"] = ["EXT_meshopt_compression"]
    g["extensionsRequired"] = ["EXT_meshopt_compression"]
    g["bufferViews"][0]["extensions"] = {"EXT_meshopt_compression": {
        "buffer": 0, "byteLength": 48, "byteStride": 12, "count": 4, "mode": "ATTRIBUTES"}}
    write("meshopt_required.gltf", g)

    # Hostile: a buffer outside the glTF's folder, whose byteLength matches
    # a file that exists on every Linux system (/etc/hostname's size varies,
    # so the check must not depend on the length).
    g = bad.base_scene()
    g["buffers"][0]["uri"] = "../../../../../../../../etc/passwd"
    write("buffer_outside_folder.gltf", g)
    g = bad.base_scene()
    g["buffers"][0]["uri"] = "/etc/passwd"
    write("buffer_absolute_path.gltf", g)

    # A base colour texture whose PNG is broken.
    g = bad.base_scene()
    junk = b"\x89PNG\r\n\x1a\nnot really a PNG"
    g["images"] = [{"name": "junk", "uri": "data:image/png;base64," +
                    bad.base64.b64encode(junk).decode("ascii")}]
    g["textures"] = [{"source": 0}]
    g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    write("undecodable_texture.gltf", g)

    # Hostile: a node scale that overflows the world geometry to infinity.
    g = bad.base_scene()
    g["nodes"][0]["scale"] = [1e308, 1.0, 1e308]
    write("huge_scale.gltf", g)

    # Extreme: a 1 m emitting square of luminance 1e300 cd/m2 over a floor.
    g = bad.base_scene()
    g["materials"].append({"name": "Blinding", "emissiveFactor": [1.0, 1.0, 1.0], "extensions": {
        "KHR_materials_emissive_strength": {"emissiveStrength": 1e300}}})
    g["meshes"].append({"name": "lamp_mesh", "primitives": [
        {"attributes": {"POSITION": 0}, "indices": 1, "material": 1, "mode": 4}]})
    # The lamp faces down: rotated 180 degrees about X, 1 m up.
    g["nodes"].append({"name": "Lamp", "mesh": 1, "translation": [0.0, 1.0, -1.0],
                       "rotation": [1.0, 0.0, 0.0, 0.0]})
    g["scenes"][0]["nodes"].append(1)
    g["extensionsUsed"] = ["KHR_materials_emissive_strength"]
    write("emissive_strength_1e300.gltf", g)

    # A room modelled as a plain cube: normals outwards, single-sided (what
    # a Blender cube with Backface Culling on exports), a point light inside.
    g = bad.base_scene()
    corners = [(x, y, z) for x in (0.0, 3.0) for y in (0.0, 3.0) for z in (0.0, -3.0)]
    # Each face as 4 corner indices, counter-clockwise seen from inside.
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    indices = []
    for a, b, c, d in faces:
        indices += [a, d, c, a, c, b]  # Reversed: the list above is inward.
    data = bad.pack_geometry(corners, indices)
    g["accessors"][0].update({"count": 8, "min": [0.0, 0.0, -3.0], "max": [3.0, 3.0, 0.0]})
    g["accessors"][1]["count"] = len(indices)
    g["bufferViews"][0]["byteLength"] = 96
    g["bufferViews"][1].update({"byteOffset": 96, "byteLength": 2 * len(indices)})
    g["buffers"][0].update({"byteLength": len(data), "uri": bad.data_uri(data)})
    g["nodes"][0]["name"] = "Room"
    g = bad.with_light(g, {"name": "bulb", "type": "point", "intensity": 100.0},
                       node_name="Bulb")
    g["nodes"][1]["translation"] = [1.5, 1.5, -1.5]
    write("inside_out_room.gltf", g)

    # Draco (Blender's "Compression" export option; Debian's Blender lacks
    # the Draco library, so this one is written by hand): the primitive's
    # geometry is only in the Draco bitstream.
    g = bad.base_scene()
    g["extensionsUsed"] = ["KHR_draco_mesh_compression"]
    g["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    prim = g["meshes"][0]["primitives"][0]
    prim["extensions"] = {"KHR_draco_mesh_compression": {"bufferView": 0,
                                                         "attributes": {"POSITION": 0}}}
    del g["accessors"][0]["bufferView"]
    del g["accessors"][1]["bufferView"]
    g["asset"]["generator"] = "Khronos glTF Blender I/O (hand-written Draco stand-in)"
    write("draco_required.gltf", g, os.path.join(HERE, "..", "blender"))
    print("wrote the exporter corpus to", HERE)


if __name__ == "__main__":
    main()
