#!/usr/bin/env python3
"""Generates radiopt's glTF test scenes and their manifest.

Run from anywhere:  python3 testdata/generate_testdata.py
Writes (relative to this file's folder):
  analytic/*.gltf, analytic/spot_over_floor.glb   closed-form scenes
  default/conference_room.gltf + .bin             the paper-like default room
  office/en12464_office.gltf                      a cellular office for EN 12464-1 goals
  peers/splash2_room.gltf, peers/splash2_largeroom.gltf
                                                  SPLASH-2's room scenes
  manifest.json                                   what a reader must find

Conventions (docs/design.md, testdata/README.md): glTF 2.0, metres, +Y up; a mesh
node is a surface group named by the node; baseColorFactor rgb = diffuse
reflectance; emissiveFactor x KHR_materials_emissive_strength = luminance in
cd/m2 (exitance E = pi x luminance); KHR_lights_punctual intensity = on-axis
candela, spot exponent in the node's extras {"radiopt": {"exponent": n}} with
I(theta) = flux (n+1)/(2 pi) cos^n(theta), point light I = flux/(4 pi).

The manifest is computed from the very data written (float32 vertices, the
rounded JSON numbers) through the node transforms, so it is what a correct
reader computes, in world space, in depth-first node order.

Python 3 standard library only; the output is byte-identical on every run
(stable ordering, sorted JSON keys, floats written with 12 significant
digits in the scenes and 9 in the manifest).
"""

import argparse
import base64
import json
import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_PEERS_DIR = os.path.join(HERE, "peers")
GENERATOR = "radiopt testdata/generate_testdata.py"

# glTF enums.
FLOAT = 5126
UNSIGNED_SHORT = 5123
UNSIGNED_INT = 5125
ARRAY_BUFFER = 34962
ELEMENT_ARRAY_BUFFER = 34963
TRIANGLES = 4

LUMINANCE_WEIGHTS = (0.2126, 0.7152, 0.0722)


# ----------------------------------------------------------------------------
# Numbers and small linear algebra (3-vectors as tuples, 4x4 row-major lists).

def tidy(x, digits=12, snap=0.0):
    """A float rounded to `digits` significant digits, with |x| <= snap and
    negative zero written as 0."""
    y = float("%.*g" % (digits, x))
    return 0.0 if abs(y) <= snap else y


class Exact(float):
    """A float written exactly (shortest repr), e.g. a float32 accessor bound,
    which must equal the data to the last bit."""


def tidy_tree(obj, digits=12, snap=0.0):
    """Rounds every float in a JSON tree (ints, bools, strings and Exact
    floats stay)."""
    if isinstance(obj, (bool, int, str)) or obj is None:
        return obj
    if isinstance(obj, Exact):
        return float(obj)
    if isinstance(obj, float):
        return tidy(obj, digits, snap)
    if isinstance(obj, (list, tuple)):
        return [tidy_tree(v, digits, snap) for v in obj]
    if isinstance(obj, dict):
        return {k: tidy_tree(v, digits, snap) for k, v in obj.items()}
    raise TypeError("cannot serialise %r" % (obj,))


def dumps(obj, indent=0, width=100):
    """Deterministic JSON: sorted keys, and any value whose one-line form fits
    in `width` columns on one line (so vectors and short records stay
    readable and diffs stay small)."""
    flat = json.dumps(obj, sort_keys=True, separators=(", ", ": "), ensure_ascii=True)
    if len(flat) + indent <= width or not isinstance(obj, (list, dict)) or not obj:
        return flat
    pad = " " * (indent + 1)
    if isinstance(obj, list):
        items = [pad + dumps(v, indent + 1, width) for v in obj]
        return "[\n" + ",\n".join(items) + "\n" + " " * indent + "]"
    items = [pad + json.dumps(k) + ": " + dumps(obj[k], indent + 1, width) for k in sorted(obj)]
    return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = norm(a)
    if n == 0.0:
        raise ValueError("cannot normalise a zero vector")
    return mul(a, 1.0 / n)


def luminance_y(rgb):
    return sum(w * c for w, c in zip(LUMINANCE_WEIGHTS, rgb))


def quat_axis_angle(axis, angle_rad):
    """Unit quaternion (x, y, z, w) of a rotation by angle_rad about axis."""
    a = normalize(axis)
    s = math.sin(0.5 * angle_rad)
    return (a[0] * s, a[1] * s, a[2] * s, math.cos(0.5 * angle_rad))


def quat_mul(p, q):
    """Hamilton product p q (apply q first, then p)."""
    px, py, pz, pw = p
    qx, qy, qz, qw = q
    return (pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
            pw * qw - px * qx - py * qy - pz * qz)


def quat_conj(q):
    return (-q[0], -q[1], -q[2], q[3])


def quat_canonical(q):
    n = math.sqrt(sum(c * c for c in q))
    q = tuple(c / n for c in q)
    return q if q[3] >= 0.0 else tuple(-c for c in q)


def quat_to_mat3(q):
    x, y, z, w = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def quat_from_mat3(m):
    """Quaternion of a proper rotation matrix (rows m[i][j])."""
    trace = m[0][0] + m[1][1] + m[2][2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2])
        q = (0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s)
    elif m[1][1] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2])
        q = ((m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1])
        q = ((m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s, (m[1][0] - m[0][1]) / s)
    return quat_canonical(q)


def look_rotation(forward, up_hint=(0.0, 1.0, 0.0)):
    """Rotation taking local -Z to `forward` and local +Y as close to up_hint
    as possible (glTF cameras and lights look along -Z)."""
    back = mul(normalize(forward), -1.0)
    if abs(dot(back, normalize(up_hint))) > 0.999:
        up_hint = (0.0, 0.0, -1.0) if back[1] > 0 else (0.0, 0.0, 1.0)
    right = normalize(cross(up_hint, back))
    up = cross(back, right)
    m = [[right[0], up[0], back[0]], [right[1], up[1], back[1]], [right[2], up[2], back[2]]]
    return quat_from_mat3(m)


def mat4_identity():
    return [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]


def mat4_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def mat4_trs(t, r, s):
    """The glTF node matrix T * R * S."""
    rm = quat_to_mat3(r)
    m = mat4_identity()
    for i in range(3):
        for j in range(3):
            m[i][j] = rm[i][j] * s[j]
        m[i][3] = t[i]
    return m


def mat4_point(m, p):
    return tuple(m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3] for i in range(3))


def mat4_vector(m, v):
    return tuple(m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] for i in range(3))


# ----------------------------------------------------------------------------
# Geometry in a mesh's local frame. A triangle is a tuple of 3 points whose
# front (lit) side is the one from which they run counter-clockwise.

def grid_quad(origin, u, v, nu=1, nv=1):
    """The parallelogram origin + [0,1]u + [0,1]v as an nu x nv grid of quads,
    2 triangles each, facing along u x v."""
    tris = []
    for i in range(nu):
        for j in range(nv):
            p00 = add(origin, add(mul(u, i / nu), mul(v, j / nv)))
            p10 = add(origin, add(mul(u, (i + 1) / nu), mul(v, j / nv)))
            p11 = add(origin, add(mul(u, (i + 1) / nu), mul(v, (j + 1) / nv)))
            p01 = add(origin, add(mul(u, i / nu), mul(v, (j + 1) / nv)))
            tris.append((p00, p10, p11))
            tris.append((p00, p11, p01))
    return tris


# Box faces as (axis, side, u axis, v axis): u x v points out of the box.
_BOX_FACES = {
    "x0": (0, 0, 2, 1), "x1": (0, 1, 1, 2),
    "y0": (1, 0, 0, 2), "y1": (1, 1, 2, 0),
    "z0": (2, 0, 1, 0), "z1": (2, 1, 0, 1),
}


def box_face(lo, hi, face, inward=False, n=1):
    """One face of the axis-aligned box [lo, hi] ("x0" = the x = lo face ...),
    facing out of the box, or into it when inward."""
    axis, side, ua, va = _BOX_FACES[face]
    if inward:
        ua, va = va, ua
    origin = [lo[0], lo[1], lo[2]]
    origin[axis] = hi[axis] if side else lo[axis]
    u = [0.0, 0.0, 0.0]
    v = [0.0, 0.0, 0.0]
    u[ua] = hi[ua] - lo[ua]
    v[va] = hi[va] - lo[va]
    return grid_quad(tuple(origin), tuple(u), tuple(v), n, n)


def box(lo, hi, faces=("x0", "x1", "y0", "y1", "z0", "z1"), inward=False, n=1):
    tris = []
    for face in faces:
        tris += box_face(lo, hi, face, inward, n)
    return tris


# ----------------------------------------------------------------------------
# Scene description.

class Material:
    def __init__(self, name, reflectance, luminance_cd_per_m2=(0.0, 0.0, 0.0)):
        self.name = name
        self.reflectance = tuple(min(1.0, max(0.0, c)) for c in reflectance)
        self.luminance = tuple(luminance_cd_per_m2)


class Mesh:
    """One surface group's geometry: primitives (lists of triangles)."""

    def __init__(self, material, primitives, index_type=UNSIGNED_SHORT):
        self.material = material
        self.primitives = primitives
        self.index_type = index_type


class Node:
    def __init__(self, name, translation=None, rotation=None, scale=None, mesh=None,
                 light=None, camera=None, children=(), extras=None):
        self.name = name
        self.translation = translation
        self.rotation = rotation
        self.scale = scale
        self.mesh = mesh
        self.light = light
        self.camera = camera
        self.children = list(children)
        self.extras = extras


def spot_light(flux_lm, exponent, efficacy_lm_per_w=None):
    return {"type": "spot", "flux_lm": flux_lm, "exponent": exponent,
            "efficacy": efficacy_lm_per_w}


def point_light(flux_lm, efficacy_lm_per_w=None):
    return {"type": "point", "flux_lm": flux_lm, "efficacy": efficacy_lm_per_w}


def perspective_camera(yfov_rad, aspect_ratio, znear_m=0.05, zfar_m=100.0):
    return {"yfov": yfov_rad, "aspectRatio": aspect_ratio, "znear": znear_m, "zfar": zfar_m}


def spot_cone_angles(exponent):
    """glTF cone angles for other viewers: where cos^n falls to 0.9 / 0.1."""
    cap = 0.5 * math.pi - 1e-3
    if exponent <= 0.0:
        return cap - 1e-3, cap
    inner = min(math.acos(0.9 ** (1.0 / exponent)), cap - 1e-3)
    outer = min(math.acos(0.1 ** (1.0 / exponent)), cap)
    return inner, outer


class Scene:
    def __init__(self, name, roots, analytic=None, description=""):
        self.name = name
        self.roots = roots
        self.analytic = analytic
        self.description = description


# ----------------------------------------------------------------------------
# glTF writer.

def _pad4(data, fill=b"\x00"):
    return data + fill * ((4 - len(data) % 4) % 4)


class GltfWriter:
    def __init__(self, scene):
        self.scene = scene
        self.buffer = bytearray()
        self.doc = {
            "asset": {"version": "2.0", "generator": GENERATOR},
            "scene": 0,
            "scenes": [],
            "nodes": [],
            "meshes": [],
            "materials": [],
            "accessors": [],
            "bufferViews": [],
            "buffers": [],
        }
        self.material_index = {}
        self.lights = []
        self.cameras = []
        self.extensions = set()
        roots = [self._add_node(n) for n in scene.roots]
        self.doc["scenes"].append({"name": scene.name, "nodes": roots})
        if self.lights:
            self.doc["extensions"] = {"KHR_lights_punctual": {"lights": self.lights}}
            self.extensions.add("KHR_lights_punctual")
        if self.cameras:
            self.doc["cameras"] = self.cameras
        for key in ("meshes", "materials", "accessors", "bufferViews"):
            if not self.doc[key]:
                del self.doc[key]
        if self.extensions:
            self.doc["extensionsUsed"] = sorted(self.extensions)

    # Nodes are numbered in depth-first pre-order, so the nodes array is also
    # the order in which a depth-first reader meets them.
    def _add_node(self, node):
        index = len(self.doc["nodes"])
        out = {"name": node.name}
        self.doc["nodes"].append(out)
        if node.translation is not None:
            out["translation"] = list(node.translation)
        if node.rotation is not None:
            out["rotation"] = list(node.rotation)
        if node.scale is not None:
            out["scale"] = list(node.scale)
        if node.mesh is not None:
            out["mesh"] = self._add_mesh(node.name, node.mesh)
        if node.light is not None:
            out["extensions"] = {"KHR_lights_punctual": {"light": self._add_light(node)}}
        if node.camera is not None:
            out["camera"] = len(self.cameras)
            self.cameras.append({"name": node.name, "type": "perspective",
                                 "perspective": dict(node.camera)})
        if node.extras is not None:
            out["extras"] = node.extras
        if node.children:
            out["children"] = [self._add_node(c) for c in node.children]
        return index

    def _add_light(self, node):
        spec = node.light
        light = {"name": node.name, "type": spec["type"], "color": [1.0, 1.0, 1.0]}
        radiopt = {}
        if spec["type"] == "spot":
            n = spec["exponent"]
            light["intensity"] = spec["flux_lm"] * (n + 1.0) / (2.0 * math.pi)
            inner, outer = spot_cone_angles(n)
            light["spot"] = {"innerConeAngle": inner, "outerConeAngle": outer}
            radiopt["exponent"] = float(n)
        else:
            light["intensity"] = spec["flux_lm"] / (4.0 * math.pi)
        if spec.get("efficacy") is not None:
            radiopt["luminous_efficacy_lm_per_w"] = float(spec["efficacy"])
        if radiopt:
            node.extras = dict(node.extras or {}, radiopt=radiopt)
        self.lights.append(light)
        return len(self.lights) - 1

    def _add_material(self, material):
        if material.name in self.material_index:
            return self.material_index[material.name]
        out = {"name": material.name,
               "pbrMetallicRoughness": {
                   "baseColorFactor": list(material.reflectance) + [1.0],
                   "metallicFactor": 0.0, "roughnessFactor": 1.0}}
        peak = max(material.luminance)
        if peak > 0.0:
            out["emissiveFactor"] = [c / peak for c in material.luminance]
            out["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": peak}}
            self.extensions.add("KHR_materials_emissive_strength")
        self.doc["materials"].append(out)
        self.material_index[material.name] = len(self.doc["materials"]) - 1
        return self.material_index[material.name]

    def _add_view(self, data, target):
        offset = len(self.buffer)
        self.buffer += _pad4(data)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": offset,
                                        "byteLength": len(data), "target": target})
        return len(self.doc["bufferViews"]) - 1

    def _add_accessor(self, view, component, count, kind, minmax=None):
        acc = {"bufferView": view, "componentType": component, "count": count, "type": kind}
        if minmax is not None:
            acc["min"], acc["max"] = minmax
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def _add_mesh(self, name, mesh):
        prims = []
        material = self._add_material(mesh.material)
        for tris in mesh.primitives:
            # Flat shading: vertices are shared only between triangles of the
            # same plane orientation (same position and normal).
            vertices, normals, indices, seen = [], [], [], {}
            for tri in tris:
                pts = [tuple(f32(c) for c in p) for p in tri]
                nrm = normalize(cross(sub(pts[1], pts[0]), sub(pts[2], pts[0])))
                nrm = tuple(f32(c) for c in nrm)
                for p in pts:
                    key = (p, nrm)
                    if key not in seen:
                        seen[key] = len(vertices)
                        vertices.append(p)
                        normals.append(nrm)
                    indices.append(seen[key])
            pos_bytes = b"".join(struct.pack("<3f", *p) for p in vertices)
            nrm_bytes = b"".join(struct.pack("<3f", *n) for n in normals)
            fmt = "<%dH" if mesh.index_type == UNSIGNED_SHORT else "<%dI"
            idx_bytes = struct.pack(fmt % len(indices), *indices)
            lo = [Exact(min(p[k] for p in vertices)) for k in range(3)]
            hi = [Exact(max(p[k] for p in vertices)) for k in range(3)]
            pos = self._add_accessor(self._add_view(pos_bytes, ARRAY_BUFFER), FLOAT,
                                     len(vertices), "VEC3", (lo, hi))
            nrm = self._add_accessor(self._add_view(nrm_bytes, ARRAY_BUFFER), FLOAT,
                                     len(normals), "VEC3")
            idx = self._add_accessor(self._add_view(idx_bytes, ELEMENT_ARRAY_BUFFER),
                                     mesh.index_type, len(indices), "SCALAR")
            prims.append({"attributes": {"NORMAL": nrm, "POSITION": pos}, "indices": idx,
                          "material": material, "mode": TRIANGLES})
        self.doc["meshes"].append({"name": name + "_mesh", "primitives": prims})
        return len(self.doc["meshes"]) - 1

    def _json_bytes(self):
        # snap: cos(90 degrees) and friends are written as 0.
        return dumps(tidy_tree(self.doc, snap=1e-13)).encode("ascii")

    def write_gltf(self, path, external_bin=None):
        if external_bin:
            uri = os.path.basename(external_bin)
            with open(external_bin, "wb") as f:
                f.write(bytes(self.buffer))
        else:
            uri = ("data:application/octet-stream;base64," +
                   base64.b64encode(bytes(self.buffer)).decode("ascii"))
        self.doc["buffers"] = [{"byteLength": len(self.buffer), "uri": uri}]
        with open(path, "wb") as f:
            f.write(self._json_bytes() + b"\n")

    def write_glb(self, path):
        self.doc["buffers"] = [{"byteLength": len(self.buffer)}]
        json_chunk = _pad4(self._json_bytes(), b" ")
        bin_chunk = _pad4(bytes(self.buffer))
        total = 12 + 8 + len(json_chunk) + 8 + len(bin_chunk)
        with open(path, "wb") as f:
            f.write(struct.pack("<4sII", b"glTF", 2, total))
            f.write(struct.pack("<I4s", len(json_chunk), b"JSON") + json_chunk)
            f.write(struct.pack("<I4s", len(bin_chunk), b"BIN\x00") + bin_chunk)


# ----------------------------------------------------------------------------
# Manifest: what a reader must find, recomputed from the written document.

def manifest_entry(file_name, writer):
    doc = tidy_tree(writer.doc, snap=1e-13)  # exactly the numbers in the file
    buf = bytes(writer.buffer)

    def read_accessor(index):
        acc = doc["accessors"][index]
        view = doc["bufferViews"][acc["bufferView"]]
        code = {FLOAT: "f", UNSIGNED_SHORT: "H", UNSIGNED_INT: "I"}[acc["componentType"]]
        width = {"SCALAR": 1, "VEC3": 3}[acc["type"]]
        values = struct.unpack_from("<%d%s" % (acc["count"] * width, code), buf,
                                    view["byteOffset"])
        if width == 1:
            return list(values)
        return [tuple(values[i:i + 3]) for i in range(0, len(values), 3)]

    surfaces, lights, cameras = [], [], []
    totals = {"triangles": 0, "area_m2": 0.0, "emitted_flux_lm": 0.0}

    def visit(index, parent):
        node = doc["nodes"][index]
        world = mat4_mul(parent, mat4_trs(node.get("translation", (0, 0, 0)),
                                          node.get("rotation", (0, 0, 0, 1)),
                                          node.get("scale", (1, 1, 1))))
        if "mesh" in node:
            surfaces.append(surface_entry(node, world))
        light_ref = node.get("extensions", {}).get("KHR_lights_punctual")
        if light_ref is not None:
            lights.append(light_entry(node, world, light_ref["light"]))
        if "camera" in node:
            cameras.append(camera_entry(node, world))
        for child in node.get("children", []):
            visit(child, world)

    def surface_entry(node, world):
        mesh = doc["meshes"][node["mesh"]]
        material = doc["materials"][mesh["primitives"][0]["material"]]
        count, area, centroid, normal_sum = 0, 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        lo, hi = [math.inf] * 3, [-math.inf] * 3
        for prim in mesh["primitives"]:
            positions = read_accessor(prim["attributes"]["POSITION"])
            indices = read_accessor(prim["indices"])
            for t in range(0, len(indices), 3):
                pts = [mat4_point(world, positions[i]) for i in indices[t:t + 3]]
                scaled = cross(sub(pts[1], pts[0]), sub(pts[2], pts[0]))
                a = 0.5 * norm(scaled)
                count += 1
                area += a
                centroid = add(centroid, mul(add(add(pts[0], pts[1]), pts[2]), a / 3.0))
                normal_sum = add(normal_sum, mul(scaled, 0.5))
                for p in pts:
                    for k in range(3):
                        lo[k] = min(lo[k], p[k])
                        hi[k] = max(hi[k], p[k])
        pbr = material["pbrMetallicRoughness"]
        strength = material.get("extensions", {}).get(
            "KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
        luminance = [c * strength for c in material.get("emissiveFactor", [0.0, 0.0, 0.0])]
        flux = math.pi * luminance_y(luminance) * area
        totals["triangles"] += count
        totals["area_m2"] += area
        totals["emitted_flux_lm"] += flux
        return {"name": node["name"], "triangles": count, "area_m2": area,
                "reflectance": pbr["baseColorFactor"][:3],
                "emission_luminance_cd_per_m2": luminance,
                "emitted_flux_lm": flux,
                "centroid_m": mul(centroid, 1.0 / area),
                "area_weighted_normal_m2": normal_sum,
                "bounds_min_m": lo, "bounds_max_m": hi}

    def light_entry(node, world, index):
        light = doc["extensions"]["KHR_lights_punctual"]["lights"][index]
        extras = node.get("extras", {}).get("radiopt", {})
        out = {"name": node["name"], "type": light["type"],
               "position_m": mat4_point(world, (0.0, 0.0, 0.0)),
               "intensity_cd": light["intensity"]}
        if light["type"] == "spot":
            n = extras["exponent"]
            out["exponent"] = n
            out["flux_lm"] = 2.0 * math.pi * light["intensity"] / (n + 1.0)
            out["direction"] = normalize(mat4_vector(world, (0.0, 0.0, -1.0)))
        else:
            out["flux_lm"] = 4.0 * math.pi * light["intensity"]
        if "luminous_efficacy_lm_per_w" in extras:
            out["luminous_efficacy_lm_per_w"] = extras["luminous_efficacy_lm_per_w"]
        totals["emitted_flux_lm"] += out["flux_lm"]
        return out

    def camera_entry(node, world):
        cam = doc["cameras"][node["camera"]]["perspective"]
        return {"name": node["name"],
                "position_m": mat4_point(world, (0.0, 0.0, 0.0)),
                "forward": normalize(mat4_vector(world, (0.0, 0.0, -1.0))),
                "up": normalize(mat4_vector(world, (0.0, 1.0, 0.0))),
                "yfov_rad": cam["yfov"], "aspect_ratio": cam.get("aspectRatio", 0.0)}

    for root in doc["scenes"][0]["nodes"]:
        visit(root, mat4_identity())
    entry = {"file": file_name, "description": writer.scene.description,
             "surface_count": len(surfaces), "light_count": len(lights),
             "triangle_count": totals["triangles"], "total_area_m2": totals["area_m2"],
             "emitted_flux_lm": totals["emitted_flux_lm"],
             "surfaces": surfaces, "lights": lights, "cameras": cameras}
    if writer.scene.analytic is not None:
        entry["analytic"] = writer.scene.analytic
    # Manifest numbers: 9 digits, and rounding noise of the written
    # quaternions (~1e-12) shown as 0.
    return tidy_tree(entry, digits=9, snap=1e-9)


# ----------------------------------------------------------------------------
# Closed forms (Howell's catalogue of configuration factors).

def parallel_squares_form_factor(a, b, c):
    """Directly opposed a x b rectangles a distance c apart."""
    x, y = a / c, b / c
    return 2.0 / (math.pi * x * y) * (
        math.log(math.sqrt((1 + x * x) * (1 + y * y) / (1 + x * x + y * y)))
        + x * math.sqrt(1 + y * y) * math.atan(x / math.sqrt(1 + y * y))
        + y * math.sqrt(1 + x * x) * math.atan(y / math.sqrt(1 + x * x))
        - x * math.atan(x) - y * math.atan(y))


def perpendicular_form_factor(h, w, l):
    """From a w x l rectangle to an h x l rectangle sharing its edge of length
    l at 90 degrees."""
    H, W = h / l, w / l
    a = (1 + W * W) * (1 + H * H) / (1 + W * W + H * H)
    b = W * W * (1 + W * W + H * H) / ((1 + W * W) * (W * W + H * H))
    c = H * H * (1 + H * H + W * W) / ((1 + H * H) * (H * H + W * W))
    return 1.0 / (math.pi * W) * (
        W * math.atan(1 / W) + H * math.atan(1 / H)
        - math.sqrt(H * H + W * W) * math.atan(1 / math.sqrt(H * H + W * W))
        + 0.25 * (math.log(a) + W * W * math.log(b) + H * H * math.log(c)))


def rectangle_solid_angle_sr(half_x, half_z, h):
    """Solid angle of a 2half_x x 2half_z rectangle seen from a point at
    height h above its centre."""
    return 4.0 * math.asin(half_x * half_z /
                           math.sqrt((half_x ** 2 + h * h) * (half_z ** 2 + h * h)))


# ----------------------------------------------------------------------------
# The scenes.

BLACK = (0.0, 0.0, 0.0)


def grey(v):
    return (v, v, v)


def scene_parallel_squares():
    e = 100.0  # exitance, lm/m2
    emitter = Material("EmitterBlack", BLACK, grey(e / math.pi))
    black = Material("ReceiverBlack", BLACK)
    f = parallel_squares_form_factor(1.0, 1.0, 1.0)
    return Scene("parallel_squares", [
        Node("Emitter", mesh=Mesh(emitter, [grid_quad((-0.5, 1.0, -0.5), (1, 0, 0), (0, 0, 1))])),
        Node("Receiver", mesh=Mesh(black, [grid_quad((-0.5, 0.0, -0.5), (0, 0, 1), (1, 0, 0))])),
    ], analytic={
        "form_factor_emitter_to_receiver": f,
        "receiver_mean_illuminance_lux": f * e,
        "emitter_exitance_lm_per_m2": e,
    }, description="Two black unit squares 1 m apart, facing each other; the upper one emits "
                   "100 lm/m2. Howell's closed form F = 0.19982.")


def scene_perpendicular_squares():
    e = 100.0
    emitter = Material("EmitterBlack", BLACK, grey(e / math.pi))
    black = Material("ReceiverBlack", BLACK)
    f = perpendicular_form_factor(1.0, 1.0, 1.0)
    return Scene("perpendicular_squares", [
        # Vertical, in the plane z = 0, facing +z (over the receiver).
        Node("Emitter", mesh=Mesh(emitter, [grid_quad((-0.5, 0.0, 0.0), (1, 0, 0), (0, 1, 0))])),
        # Horizontal, z in [0, 1], facing up; the two share the edge z = y = 0.
        Node("Receiver", mesh=Mesh(black, [grid_quad((-0.5, 0.0, 0.0), (0, 0, 1), (1, 0, 0))])),
    ], analytic={
        "form_factor_emitter_to_receiver": f,
        "receiver_mean_illuminance_lux": f * e,
        "emitter_exitance_lm_per_m2": e,
    }, description="Two black unit squares sharing an edge at 90 degrees; the vertical one "
                   "emits 100 lm/m2. Howell's closed form F = 0.20004.")


CUBE_FACES = (("Floor", "y0"), ("Ceiling", "y1"), ("WallX0", "x0"), ("WallX1", "x1"),
              ("WallZ0", "z0"), ("WallZ1", "z1"))


def scene_furnace_box():
    rho, e = 0.5, 1.0
    mat = Material("FurnaceGrey", grey(rho), grey(e / math.pi))
    lo, hi = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)
    nodes = [Node(name, mesh=Mesh(mat, [box_face(lo, hi, face, inward=True, n=2)]))
             for name, face in CUBE_FACES]
    return Scene("furnace_box", nodes, analytic={
        "reflectance": rho, "emitted_exitance_lm_per_m2": e,
        "radiosity_lm_per_m2": e / (1.0 - rho),
        "illuminance_lux": e / (1.0 - rho),
    }, description="Closed 1 m cube, inward, every face reflects 0.5 and emits 1 lm/m2: "
                   "B = E/(1 - rho) = 2 lm/m2 everywhere.")


def scene_lamp_box():
    rho, e = 0.5, 1000.0
    wall = Material("BoxGrey", grey(rho))
    lamp = Material("LampPanel", grey(rho), grey(e / math.pi))
    lo, hi = (-1.0, 0.0, -1.0), (1.0, 2.0, 1.0)
    nodes = []
    for name, face in CUBE_FACES:
        if name == "Ceiling":
            continue
        nodes.append(Node(name, mesh=Mesh(wall, [box_face(lo, hi, face, inward=True, n=4)])))
    lamp_tile = (1, 2)  # (i along x, j along z): off centre on purpose
    tiles, lamp_tris = [], []
    for i in range(4):
        for j in range(4):
            tri = grid_quad((-1.0 + 0.5 * i, 2.0, -1.0 + 0.5 * j), (0.5, 0, 0), (0, 0, 0.5))
            (lamp_tris if (i, j) == lamp_tile else tiles).extend(tri)
    nodes.insert(1, Node("Ceiling", mesh=Mesh(wall, [tiles], index_type=UNSIGNED_INT)))
    nodes.insert(2, Node("Lamp", mesh=Mesh(lamp, [lamp_tris])))
    area = 6 * 4.0
    flux = e * 0.25
    return Scene("lamp_box", nodes, analytic={
        "reflectance": rho, "lamp_flux_lm": flux,
        # Closed box, uniform rho: everything emitted is absorbed, so
        # sum(H A) (1 - rho) = flux.
        "area_weighted_mean_illuminance_lux": flux / ((1.0 - rho) * area),
        "total_radiosity_flux_lm": flux / (1.0 - rho),
    }, description="Closed 2 m box, inward, reflectance 0.5; one 0.5 m ceiling tile 'Lamp' "
                   "emits 1000 lm/m2 (250 lm), the other 15 tiles are 'Ceiling'.")


def floor_20m(material):
    return Node("Floor", mesh=Mesh(material, [grid_quad((-10.0, 0.0, -10.0), (0, 0, 20),
                                                        (20, 0, 0), 4, 4)]))


def scene_spot_over_floor():
    n, flux, h = 10.0, 1000.0, 2.0
    i0 = flux * (n + 1) / (2 * math.pi)
    points = []
    for x in (0.0, 1.0, 2.0, 5.0):
        d2 = x * x + h * h
        cos_t = h / math.sqrt(d2)
        points.append({"point_m": [x, 0.0, 0.0],
                       "illuminance_lux": i0 * cos_t ** n * cos_t / d2})
    # The floor receives all but the flux beyond its inscribed circle's cone:
    # the exact floor flux lies in [flux (1 - cos^(n+1) t0), flux].
    cos_t0 = h / math.sqrt(100.0 + h * h)
    return Scene("spot_over_floor", [
        floor_20m(Material("FloorBlack", BLACK)),
        Node("Spot", translation=(0.0, h, 0.0), rotation=look_rotation((0, -1, 0)),
             light=spot_light(flux, n)),
    ], analytic={
        "direct_illuminance": points,
        "floor_flux_lm_min": flux * (1 - cos_t0 ** (n + 1)), "floor_flux_lm_max": flux,
    }, description="A black 20 m floor (4x4 quads) under a spot 2 m up pointing down, "
                   "exponent 10, 1000 lm: E(x) = I0 cos^(n+1)(t) / r^2.")


def scene_point_over_floor():
    flux, h = 1000.0, 2.0
    i0 = flux / (4 * math.pi)
    points = []
    for x in (0.0, 1.0, 2.0, 5.0):
        d2 = x * x + h * h
        points.append({"point_m": [x, 0.0, 0.0],
                       "illuminance_lux": i0 * (h / math.sqrt(d2)) / d2})
    return Scene("point_over_floor", [
        floor_20m(Material("FloorBlack", BLACK)),
        Node("Bulb", translation=(0.0, h, 0.0), light=point_light(flux)),
    ], analytic={
        "direct_illuminance": points,
        "floor_flux_lm": flux * rectangle_solid_angle_sr(10.0, 10.0, h) / (4 * math.pi),
    }, description="A black 20 m floor (4x4 quads) under a 1000 lm point light 2 m up: "
                   "E(x) = I cos(t) / r^2, floor flux = flux x solid angle / 4 pi.")


def yaw(deg):
    return quat_axis_angle((0, 1, 0), math.radians(deg))


def scene_conference_room():
    """Modelled on Kawai, Painter & Cohen's conference room: 6 x 3 x 4 m,
    table, six chairs, a television, a painting, four ceiling panels and
    three spots. World frame: x in [-3, 3], y in [0, 3], z in [-2, 2];
    North wall at z = -2, South z = 2, East x = 3, West x = -3."""
    carpet = Material("Carpet", (0.24, 0.20, 0.16))
    ceiling_tile = Material("CeilingTile", grey(0.8))
    paint = Material("WallPaint", (0.64, 0.60, 0.54))
    wood = Material("Wood", (0.50, 0.38, 0.26))
    steel = Material("TableSteel", grey(0.30))
    fabric = Material("ChairFabric", (0.15, 0.22, 0.40))
    casing = Material("TelevisionCasing", grey(0.05))
    screen = Material("TelevisionGlass", grey(0.02))
    canvas = Material("PaintingCanvas", (0.55, 0.30, 0.20))

    # Room surfaces, modelled in [0,6]x[0,3]x[0,4] under a translated parent.
    room = Node("Room", translation=(-3.0, 0.0, -2.0), children=[
        Node("Floor", mesh=Mesh(carpet, [grid_quad((0, 0, 0), (0, 0, 4), (6, 0, 0), 2, 3)],
                                index_type=UNSIGNED_INT)),
        Node("Ceiling",
             mesh=Mesh(ceiling_tile, [grid_quad((0, 3, 0), (6, 0, 0), (0, 0, 4), 3, 2)])),
        Node("WallNorth", mesh=Mesh(paint, [grid_quad((0, 0, 0), (6, 0, 0), (0, 3, 0), 3, 2)])),
        Node("WallSouth", mesh=Mesh(paint, [grid_quad((0, 0, 4), (0, 3, 0), (6, 0, 0), 2, 3)])),
        Node("WallEast", mesh=Mesh(paint, [grid_quad((6, 0, 0), (0, 0, 4), (0, 3, 0), 2, 2)])),
        Node("WallWest", mesh=Mesh(paint, [grid_quad((0, 0, 0), (0, 3, 0), (0, 0, 4), 2, 2)])),
    ])

    # Table: modelled with its long side along local z, turned 90 degrees so
    # that it runs along world x. The desk top is a closed slab; the legs are
    # open tubes from the floor to the slab's underside (no coincident faces).
    legs = []
    for sx in (-1, 1):
        for sz in (-1, 1):
            cx, cz = 0.5 * sx, 1.1 * sz
            legs += box((cx - 0.03, 0.0, cz - 0.03), (cx + 0.03, 0.71, cz + 0.03),
                        faces=("x0", "x1", "z0", "z1"))
    table = Node("Table", translation=(0.25, 0.0, 0.0), rotation=yaw(90), children=[
        Node("DeskTop", translation=(0.0, 0.73, 0.0),
             mesh=Mesh(wood, [box((-0.6, -0.02, -1.2), (0.6, 0.02, 1.2))])),
        Node("TableBase", mesh=Mesh(steel, [legs])),
    ])

    # Chairs: a seat block and a backrest block (two primitives of one mesh),
    # 1 cm above the floor and 1 cm apart; the sitter faces local -z.
    seat = box((-0.225, 0.01, -0.225), (0.225, 0.46, 0.225))
    back = box((-0.225, 0.01, 0.235), (0.225, 0.95, 0.305))
    placements = [((-0.35, 0.95), 0.0), ((0.85, 0.95), 0.0), ((-0.35, -0.95), 180.0),
                  ((0.85, -0.95), 172.0), ((1.85, 0.0), 90.0), ((-1.35, 0.05), -84.0)]
    chairs = [Node("Chair%d" % (k + 1), translation=(x, 0.0, z), rotation=yaw(deg),
                   mesh=Mesh(fabric, [seat, back]))
              for k, ((x, z), deg) in enumerate(placements)]

    # Television on the East wall: a closed box 3 cm off the wall whose local
    # +z (the screen side) faces into the room, and a screen panel 1 cm in
    # front of it.
    television = Node("Television", translation=(2.92, 1.3, 0.0), rotation=yaw(-90),
                      mesh=Mesh(casing, [box((-0.6, -0.35, -0.05), (0.6, 0.35, 0.05))]),
                      children=[Node("TelevisionScreen", translation=(0.0, 0.0, 0.06),
                                     mesh=Mesh(screen, [grid_quad((-0.55, -0.3, 0.0),
                                                                  (1.1, 0, 0), (0, 0.6, 0))]))])

    # Painting on the West wall: a unit cube scaled to 3 cm x 0.8 m x 1.2 m
    # (non-uniform node scale), 1 cm off the wall.
    painting = Node("Painting", translation=(-2.975, 1.6, 0.0), scale=(0.03, 0.8, 1.2),
                    mesh=Mesh(canvas, [box((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5))]))

    # Ceiling panels: 0.6 m squares 2 cm below the ceiling, facing down,
    # 3000 lm each.
    # Luminance from the float32 panel's own area, so that a reader finds
    # 3000 lm to the last digit.
    panel_area = f32(0.6) ** 2
    panel_luminance = 3000.0 / (math.pi * panel_area)
    panels = []
    for k, (x, z) in enumerate(((-1.5, -1.0), (1.5, -1.0), (-1.5, 1.0), (1.5, 1.0))):
        mat = Material("CeilingLight%dDiffuser" % (k + 1), grey(0.75), grey(panel_luminance))
        panels.append(Node("CeilingLight%d" % (k + 1), translation=(x, 2.98, z),
                           mesh=Mesh(mat, [grid_quad((-0.3, 0, -0.3), (0.6, 0, 0), (0, 0, 0.6))])))

    # Spots on a lighting track turned 30 degrees: each child's local pose is
    # derived from its intended world pose, so the reader has to compose.
    track_t, track_r = (0.0, 2.85, 0.0), yaw(30)
    track_inv = quat_conj(track_r)
    spots = []
    for name, pos, target, n, flux in (
            ("Spot1", (0.25, 2.85, 0.0), (0.25, 0.75, 0.0), 15.0, 1000.0),   # the desk
            ("Spot2", (2.0, 2.85, -1.0), (3.0, 1.3, -1.2), 8.0, 800.0),      # TV wall
            ("Spot3", (-1.9, 2.85, 0.0), (-2.96, 1.6, 0.0), 40.0, 600.0)):   # painting
        world_r = look_rotation(sub(target, pos))
        local_r = quat_canonical(quat_mul(track_inv, world_r))
        local_t = mat4_vector(mat4_trs((0, 0, 0), track_inv, (1, 1, 1)), sub(pos, track_t))
        spots.append(Node(name, translation=local_t, rotation=local_r,
                          light=spot_light(flux, n, efficacy_lm_per_w=80.0)))
    track = Node("LightingTrack", translation=track_t, rotation=track_r, children=spots)

    eye, look_at = (-2.6, 1.6, 1.6), (0.25, 0.75, 0.0)
    camera = Node("Camera", translation=eye, rotation=look_rotation(sub(look_at, eye)),
                  camera=perspective_camera(0.9, 1.5, 0.05, 50.0))

    return Scene("conference_room",
                 [room, table] + chairs + [television, painting] + panels + [track, camera],
                 description="The default scene: a 6 x 3 x 4 m conference room after Kawai, "
                             "Painter & Cohen 1993, with table, six chairs, television, "
                             "painting, four 3000 lm ceiling panels and three spots.")


def scene_en12464_office():
    """A 4.8 x 3.6 x 2.8 m cellular office (x in [0, 4.8], z in [0, 3.6]) with
    a 1.6 x 0.8 m desk near the west wall and four 600 x 600 ceiling panels
    in a 2 x 2 layout. The panels stand in for the LEDVANCE PANEL 600
    (about 4400 lm, 40 W, so 110 lm/W) as downward cos^1 (Lambertian) spots
    1 cm below the ceiling until the photometric files can be read.
    Reflectances as EN 12464-1 assumes: ceiling 0.7, walls 0.5, floor 0.2."""
    ceiling = Material("OfficeCeiling", grey(0.7))
    walls = Material("OfficeWalls", grey(0.5))
    floor = Material("OfficeFloor", grey(0.2))
    desk = Material("DeskLaminate", grey(0.4))
    lo, hi = (0.0, 0.0, 0.0), (4.8, 2.8, 3.6)
    room = [
        Node("Office_floor", mesh=Mesh(floor, [box_face(lo, hi, "y0", inward=True, n=2)])),
        Node("Office_ceiling", mesh=Mesh(ceiling, [box_face(lo, hi, "y1", inward=True, n=2)])),
    ]
    for face in ("x0", "x1", "z0", "z1"):
        room.append(Node("Office_wall_" + face,
                         mesh=Mesh(walls, [box_face(lo, hi, face, inward=True, n=2)])))
    desk_node = Node("Desk", mesh=Mesh(desk, [box((0.8, 0.71, 1.4), (2.4, 0.75, 2.2))]))
    panels = []
    for k, (x, z) in enumerate(((1.2, 0.9), (3.6, 0.9), (1.2, 2.7), (3.6, 2.7))):
        panels.append(Node("Panel%d" % (k + 1), translation=(x, 2.79, z),
                           rotation=look_rotation((0.0, -1.0, 0.0), up_hint=(0.0, 0.0, -1.0)),
                           light=spot_light(4400.0, 1.0, efficacy_lm_per_w=110.0)))
    eye, look_at = (4.5, 1.7, 3.3), (1.6, 0.75, 1.8)
    camera = Node("Camera", translation=eye, rotation=look_rotation(sub(look_at, eye)),
                  camera=perspective_camera(1.0, 1.5, 0.05, 50.0))
    return Scene("en12464_office", room + [desk_node] + panels + [camera],
                 description="A 4.8 x 3.6 x 2.8 m cellular office with a desk and four "
                             "4400 lm, 40 W ceiling panels (cos^1 stand-ins) for EN 12464-1 "
                             "grid goals.")


def scene_splash2(model_path, scene_name):
    with open(model_path) as f:
        model = json.load(f)
    materials, nodes = {}, []
    for patch in model["patches"]:
        rho = tuple(min(1.0, max(0.0, float(c))) for c in patch["reflectance"])
        emission = tuple(max(0.0, float(c)) for c in patch["emission"])
        key = (rho, emission)
        if key not in materials:
            materials[key] = Material("%s_material_%d" % (scene_name, len(materials)), rho,
                                      tuple(c / math.pi for c in emission))
        tris = [tuple(tuple(0.01 * float(c) for c in p) for p in t)
                for t in patch["triangles_as_used_by_code"]]
        nodes.append(Node(patch["name"], mesh=Mesh(materials[key], [tris])))
    return Scene(scene_name, nodes,
                 description="SPLASH-2 radiosity's %s (%s), one surface per input polygon, "
                             "model units x 0.01 = metres, exitance E -> luminance E/pi."
                             % (model.get("model", scene_name), os.path.basename(model_path)))


# ----------------------------------------------------------------------------

def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--peers_dir", default=os.environ.get("RADIOPT_PEERS_DIR",
                                                              DEFAULT_PEERS_DIR),
                        help="folder holding splash2/room_model.json (default %(default)s)")
    args = parser.parse_args()

    jobs = [
        ("analytic/parallel_squares.gltf", scene_parallel_squares, "embedded"),
        ("analytic/perpendicular_squares.gltf", scene_perpendicular_squares, "embedded"),
        ("analytic/furnace_box.gltf", scene_furnace_box, "embedded"),
        ("analytic/lamp_box.gltf", scene_lamp_box, "embedded"),
        ("analytic/spot_over_floor.glb", scene_spot_over_floor, "glb"),
        ("analytic/point_over_floor.gltf", scene_point_over_floor, "embedded"),
        ("default/conference_room.gltf", scene_conference_room, "external"),
        ("office/en12464_office.gltf", scene_en12464_office, "embedded"),
    ]
    for file_name, model in (("peers/splash2_room.gltf", "room_model.json"),
                             ("peers/splash2_largeroom.gltf", "largeroom_model.json")):
        path = os.path.join(args.peers_dir, "splash2", model)
        name = os.path.splitext(os.path.basename(file_name))[0]
        jobs.append((file_name, (lambda p=path, n=name: scene_splash2(p, n)), "embedded", path))

    old_manifest = {}
    manifest_path = os.path.join(HERE, "manifest.json")
    if os.path.exists(manifest_path):
        with open(manifest_path) as f:
            old_manifest = {s["file"]: s for s in json.load(f).get("scenes", [])}

    entries = []
    for job in jobs:
        file_name, make, kind = job[:3]
        if len(job) > 3 and not os.path.exists(job[3]):
            # No peer data here: leave the committed scene and its manifest
            # entry as they are rather than dropping them.
            print("skipping %s: %s not found" % (file_name, job[3]), file=sys.stderr)
            if file_name in old_manifest:
                entries.append(old_manifest[file_name])
            continue
        out_path = os.path.join(HERE, file_name)
        os.makedirs(os.path.dirname(out_path), exist_ok=True)
        writer = GltfWriter(make())
        if kind == "glb":
            writer.write_glb(out_path)
        elif kind == "external":
            writer.write_gltf(out_path, external_bin=os.path.splitext(out_path)[0] + ".bin")
        else:
            writer.write_gltf(out_path)
        entry = manifest_entry(file_name, writer)
        entries.append(entry)
        print("wrote %-38s %4d surfaces %5d triangles %2d lights %10.3f lm emitted"
              % (file_name, entry["surface_count"], entry["triangle_count"],
                 entry["light_count"], entry["emitted_flux_lm"]))

    manifest = {"generator": GENERATOR,
                "units": "metres, +Y up, world space; luminance cd/m2, flux lm, "
                         "intensity cd; floats rounded to 9 significant digits",
                "scenes": entries}
    with open(manifest_path, "w") as f:
        f.write(dumps(manifest, width=400) + "\n")


if __name__ == "__main__":
    main()
