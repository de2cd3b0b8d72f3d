#!/usr/bin/env python3
"""Writes radiopt's bad-input corpus: small glTF files, each broken in one way.

Run from anywhere:  python3 testdata/bad/make_bad_files.py
Writes every *.gltf / *.glb in this folder and README.md, which lists each
file and the message radiopt's reader must produce for it. The reader's tests
(radiopt/scene/gltf_reader_test.cc) assert the same messages, and
tests/scene_info_tool_test.cc runs radiopt_scene_info on every file here.

Each file starts from one valid scene -- a 1 m grey floor square named
'Floor' (mesh 'floor_mesh', material 'Grey') facing +Y, embedded as a base64
buffer -- and changes one thing. Python 3 standard library only; the output
is byte-identical on every run.
"""

import base64
import copy
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))

FLOAT = 5126
UNSIGNED_SHORT = 5123

# A unit square at y = 0, counter-clockwise seen from +Y.
SQUARE = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 0.0, -1.0), (0.0, 0.0, -1.0)]
SQUARE_INDICES = [0, 1, 2, 0, 2, 3]


def pack_geometry(positions, indices):
    """Bytes of float32 positions followed by uint16 indices (padded to 4)."""
    data = b"".join(struct.pack("<3f", *p) for p in positions)
    data += struct.pack("<%dH" % len(indices), *indices)
    while len(data) % 4:
        data += b"\0"
    return data


def data_uri(data):
    return "data:application/octet-stream;base64," + base64.b64encode(data).decode("ascii")


def base_scene(positions=SQUARE, indices=SQUARE_INDICES):
    """The valid starting scene as a dict."""
    data = pack_geometry(positions, indices)
    pos_bytes = 12 * len(positions)
    return {
        "asset": {"version": "2.0", "generator": "radiopt testdata/bad/make_bad_files.py"},
        "scene": 0,
        "scenes": [{"name": "scene", "nodes": [0]}],
        "nodes": [{"name": "Floor", "mesh": 0}],
        "meshes": [{"name": "floor_mesh", "primitives": [
            {"attributes": {"POSITION": 0}, "indices": 1, "material": 0, "mode": 4}]}],
        "materials": [{"name": "Grey", "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0}}],
        "accessors": [
            {"name": "floor_positions", "bufferView": 0, "componentType": FLOAT,
             "count": len(positions), "type": "VEC3",
             "min": [min(p[k] for p in positions) for k in range(3)],
             "max": [max(p[k] for p in positions) for k in range(3)]},
            {"name": "floor_indices", "bufferView": 1, "componentType": UNSIGNED_SHORT,
             "count": len(indices), "type": "SCALAR"},
        ],
        "bufferViews": [
            {"name": "positions_view", "buffer": 0, "byteOffset": 0, "byteLength": pos_bytes},
            {"name": "indices_view", "buffer": 0, "byteOffset": pos_bytes,
             "byteLength": 2 * len(indices)},
        ],
        "buffers": [{"name": "floor_buffer", "byteLength": len(data), "uri": data_uri(data)}],
    }


def with_light(gltf, light, node_extras=None, node_name="Spot"):
    """Adds a KHR_lights_punctual light on a new root node 2 m above the floor."""
    g = copy.deepcopy(gltf)
    g["extensionsUsed"] = ["KHR_lights_punctual"]
    g["extensions"] = {"KHR_lights_punctual": {"lights": [light]}}
    node = {"name": node_name, "translation": [0.5, 2.0, -0.5],
            "rotation": [-0.7071067811865476, 0.0, 0.0, 0.7071067811865476],
            "extensions": {"KHR_lights_punctual": {"light": 0}}}
    if node_extras is not None:
        node["extras"] = node_extras
    g["nodes"].append(node)
    g["scenes"][0]["nodes"].append(len(g["nodes"]) - 1)
    return g


def dumps(gltf):
    return json.dumps(gltf, indent=1, sort_keys=True) + "\n"


def glb(gltf, bin_data):
    """A GLB container holding `gltf` (whose buffer 0 is the BIN chunk)."""
    js = json.dumps(gltf, sort_keys=True, separators=(",", ":")).encode("utf-8")
    while len(js) % 4:
        js += b" "
    while len(bin_data) % 4:
        bin_data += b"\0"
    body = struct.pack("<II", len(js), 0x4E4F534A) + js
    body += struct.pack("<II", len(bin_data), 0x004E4942) + bin_data
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


SPOT = {"name": "spot_light", "type": "spot", "intensity": 500.0,
        "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}}


def make_files():
    """Returns [(file name, bytes, status code, [expected message parts])]."""
    files = []

    def add(name, content, code, message):
        if isinstance(content, dict):
            content = dumps(content)
        if isinstance(content, str):
            content = content.encode("utf-8")
        files.append((name, content, code, message if isinstance(message, list) else [message]))

    text = dumps(base_scene())
    add("truncated_json.gltf", text[: len(text) // 2], "INVALID_ARGUMENT",
        ["truncated_json.gltf: not valid JSON", "unexpected end of input"])

    add("not_json.gltf", "This is a text file, not a glTF scene.\n", "INVALID_ARGUMENT",
        ["not_json.gltf: not valid JSON", "invalid literal"])

    g = base_scene()
    g["buffers"][0]["uri"] = "missing_buffer.bin"
    add("missing_buffer.gltf", g, "NOT_FOUND",
        "missing_buffer.gltf: external buffer file 'missing_buffer.bin' not found")

    g = base_scene()
    g["bufferViews"][0]["byteOffset"] = 40
    add("short_buffer.gltf", g, "INVALID_ARGUMENT",
        "short_buffer.gltf: accessor 0 'floor_positions' (POSITION of mesh 0 'floor_mesh' "
        "primitive 0): buffer view 0 'positions_view' spans bytes [40, 88) but buffer 0 "
        "'floor_buffer' has only 60 bytes")

    g = base_scene()
    g["accessors"][0]["count"] = 100
    add("accessor_out_of_range.gltf", g, "INVALID_ARGUMENT",
        "accessor_out_of_range.gltf: accessor 0 'floor_positions' (POSITION of mesh 0 "
        "'floor_mesh' primitive 0): out of range")

    add("index_out_of_range.gltf", base_scene(indices=[0, 1, 2, 0, 2, 9]), "INVALID_ARGUMENT",
        "index_out_of_range.gltf: accessor 1 'floor_indices' (indices of mesh 0 'floor_mesh' "
        "primitive 0): 1 index value(s) out of range, first 9 at position 5, but POSITION "
        "has 4 vertices")

    g = base_scene()
    g["meshes"][0]["primitives"][0]["mode"] = 1
    add("lines_mode.gltf", g, "INVALID_ARGUMENT",
        "lines_mode.gltf: mesh 0 'floor_mesh' primitive 0: mode 1 (LINES) is not supported; "
        "only triangles (mode 4)")

    nan_square = list(SQUARE)
    nan_square[3] = (float("nan"), 0.0, -1.0)
    g = base_scene(positions=nan_square)
    g["accessors"][0]["min"][0] = 0.0  # JSON cannot hold NaN; only the buffer does.
    g["accessors"][0]["max"][0] = 1.0
    add("nan_vertex.gltf", g, "INVALID_ARGUMENT",
        "nan_vertex.gltf: node 0 'Floor' (mesh 0 'floor_mesh'): 1 triangle(s) have NaN or "
        "infinite vertices")

    g = base_scene()
    g["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = [-0.1, 0.5, 0.5, 1.0]
    add("reflectance_negative.gltf", g, "INVALID_ARGUMENT",
        "reflectance_negative.gltf: material 0 'Grey': reflectance (-0.1  0.5  0.5) must be "
        "finite and within [0, 1]")

    g = base_scene()
    g["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = [0.5, 1.25, 0.5, 1.0]
    add("reflectance_above_one.gltf", g, "INVALID_ARGUMENT",
        "reflectance_above_one.gltf: material 0 'Grey': reflectance ( 0.5 1.25  0.5) must be "
        "finite and within [0, 1]")

    g = base_scene()
    g["extensionsUsed"] = ["KHR_materials_emissive_strength"]
    g["materials"][0]["emissiveFactor"] = [1.0, 1.0, 1.0]
    g["materials"][0]["extensions"] = {
        "KHR_materials_emissive_strength": {"emissiveStrength": -2.0}}
    add("negative_emissive_strength.gltf", g, "INVALID_ARGUMENT",
        "negative_emissive_strength.gltf: material 0 'Grey': emissive strength -2 must be "
        "finite and >= 0")

    flat = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.0), (3.0, 0.0, 0.0)]
    add("degenerate_triangles.gltf", base_scene(positions=flat), "INVALID_ARGUMENT",
        "degenerate_triangles.gltf: node 0 'Floor' (mesh 0 'floor_mesh'): 2 triangle(s) have "
        "zero area")

    add("unknown_light_type.gltf",
        with_light(base_scene(), {"name": "area_light", "type": "area", "intensity": 10.0},
                   node_name="Panel"),
        "INVALID_ARGUMENT",
        "unknown_light_type.gltf: node 1 'Panel' (light 0 'area_light'): unknown light type "
        "'area'")

    add("directional_light.gltf",
        with_light(base_scene(), {"name": "sun", "type": "directional", "intensity": 3.0},
                   node_name="Sun"),
        "INVALID_ARGUMENT",
        "directional_light.gltf: node 1 'Sun' (light 0 'sun'): directional lights are not "
        "supported yet (daylight is planned)")

    g = base_scene()
    g["meshes"][0]["primitives"][0]["material"] = 5
    add("missing_material.gltf", g, "INVALID_ARGUMENT",
        "missing_material.gltf: mesh 0 'floor_mesh' primitive 0: material 5 does not exist "
        "(the file has 1 materials)")

    add("unknown_extras_key.gltf",
        with_light(base_scene(), SPOT, node_extras={"radiopt": {"exponnet": 10}}),
        "INVALID_ARGUMENT",
        "unknown_extras_key.gltf: node 1 'Spot': unknown key 'exponnet' in extras.radiopt")

    add("extras_not_object.gltf",
        with_light(base_scene(), SPOT, node_extras={"radiopt": [10]}),
        "INVALID_ARGUMENT",
        "extras_not_object.gltf: node 1 'Spot': extras.radiopt must be a JSON object")

    add("negative_spot_exponent.gltf",
        with_light(base_scene(), SPOT, node_extras={"radiopt": {"exponent": -3}}),
        "INVALID_ARGUMENT",
        "negative_spot_exponent.gltf: node 1 'Spot' (light 0 'spot_light'): "
        "extras.radiopt.exponent -3 must be finite and >= 0")

    add("zero_luminance_light.gltf",
        with_light(base_scene(), dict(SPOT, color=[0.0, 0.0, 0.0])),
        "INVALID_ARGUMENT",
        "zero_luminance_light.gltf: node 1 'Spot' (light 0 'spot_light'): colour (0 0 0) has "
        "zero luminance")

    g = base_scene()
    bin_data = pack_geometry(SQUARE, SQUARE_INDICES)
    g["buffers"] = [{"byteLength": len(bin_data)}]
    whole = glb(g, bin_data)
    add("truncated.glb", whole[: len(whole) - 30], "INVALID_ARGUMENT",
        "truncated.glb: truncated .glb: the header declares %d bytes but the file has %d"
        % (len(whole), len(whole) - 30))

    g = base_scene()
    g["nodes"] = [{"name": "Room", "children": [1]},
                  {"name": "Floor", "mesh": 0, "children": [0]}]
    add("node_cycle.gltf", g, "INVALID_ARGUMENT",
        "node_cycle.gltf: node 0 'Room': node cycle: node 0 'Room' -> node 1 'Floor' -> "
        "node 0 'Room'")

    g = base_scene()
    g["cameras"] = [{"name": "plan_view", "type": "orthographic",
                     "orthographic": {"xmag": 2.0, "ymag": 2.0, "znear": 0.1, "zfar": 10.0}}]
    g["nodes"].append({"name": "PlanCamera", "camera": 0, "translation": [0.5, 5.0, -0.5],
                       "rotation": [-0.7071067811865476, 0.0, 0.0, 0.7071067811865476]})
    g["scenes"][0]["nodes"].append(1)
    add("orthographic_camera.gltf", g, "INVALID_ARGUMENT",
        "orthographic_camera.gltf: node 1 'PlanCamera' (camera 0 'plan_view'): orthographic "
        "cameras are not supported")

    g = base_scene()
    g["accessors"][0]["componentType"] = UNSIGNED_SHORT
    g["accessors"][0]["count"] = 4
    add("position_not_float.gltf", g, "INVALID_ARGUMENT",
        "position_not_float.gltf: accessor 0 'floor_positions' (POSITION of mesh 0 'floor_mesh' "
        "primitive 0): POSITION must be float VEC3")

    # Duplicate and missing node names and meshes with several materials
    # were errors here; they are accepted now and live in
    # testdata/exporters/ (make_exporter_files.py).
    return files


README_HEAD = """# Bad-input corpus

Small glTF files, each broken in exactly one way, and the error radiopt's
reader (`ReadGltfScene`, radiopt/scene/gltf_reader.h) must give for it: the
status code and a substring of the message, which always starts with the
file's path and names the element (node, mesh, primitive, accessor, material,
light) by index and name. `radiopt_scene_info --scene=FILE` prints the same
message on stderr and exits 1.

Generated by `python3 testdata/bad/make_bad_files.py` (standard library only,
byte-identical output); do not edit the files by hand. Each starts from a valid
1 m floor square ('Floor', mesh 'floor_mesh', material 'Grey', embedded base64
buffer) and changes one thing. Checked by radiopt/scene/gltf_reader_test.cc
(one test per file) and tests/scene_info_tool_test.cc.

| file | status code | message contains |
| --- | --- | --- |
"""


def main():
    files = make_files()
    names = [f[0] for f in files]
    assert len(set(names)) == len(names), "duplicate file names"
    for name, content, _, _ in files:
        with open(os.path.join(HERE, name), "wb") as out:
            out.write(content)
    with open(os.path.join(HERE, "README.md"), "w", encoding="utf-8") as out:
        out.write(README_HEAD)
        for name, _, code, parts in files:
            cell = " and ".join("`%s`" % p.replace("|", "\\|") for p in parts)
            out.write("| `%s` | %s | %s |\n" % (name, code, cell))
    print("wrote %d files to %s" % (len(files), HERE))


if __name__ == "__main__":
    main()
