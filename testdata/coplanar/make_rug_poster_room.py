#!/usr/bin/env python3
"""Writes rug_poster_room.gltf: a closed room with a rug on its floor and a
poster on a wall, both lying exactly in the plane of the surface under them.

Run from anywhere:  python3 testdata/coplanar/make_rug_poster_room.py

A 4 x 3 x 5 m room (inward, grey 0.6; floor 0.3), lit by a 2000 lm point
light under the ceiling; a 2 x 1.5 m red rug on the floor (front +y, like
the floor) and a 1 x 0.8 m blue poster on the west wall x = 0 (front +x).
Closed, so every lumen is absorbed on front faces. Without coplanar clipping
the floor under the rug and the wall under the poster are lit and reflect
too, so the light reflected there is counted twice. Uses the writer of
testdata/generate_testdata.py (byte-identical output on every run).
"""

import os
import sys

sys.dont_write_bytecode = True  # No __pycache__ in testdata/.

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import generate_testdata as g  # noqa: E402


def scene_rug_poster_room():
    lo, hi = (0.0, 0.0, 0.0), (4.0, 3.0, 5.0)
    wall = g.Material("WallGrey", g.grey(0.6))
    floor = g.Material("FloorGrey", g.grey(0.3))
    rug = g.Material("RugRed", (0.5, 0.1, 0.08))
    poster = g.Material("PosterBlue", (0.1, 0.2, 0.6))
    faces = (("Floor", "y0", floor), ("Ceiling", "y1", wall), ("WallWest", "x0", wall),
             ("WallEast", "x1", wall), ("WallNorth", "z0", wall), ("WallSouth", "z1", wall))
    nodes = [g.Node(name, mesh=g.Mesh(m, [g.box_face(lo, hi, face, inward=True, n=2)]))
             for name, face, m in faces]
    # u x v = +y (the floor's front) and +x (the west wall's front).
    nodes.append(g.Node("Rug", mesh=g.Mesh(rug, [g.grid_quad((1.0, 0.0, 1.5), (0.0, 0.0, 1.5),
                                                             (2.0, 0.0, 0.0))])))
    nodes.append(g.Node("Poster", mesh=g.Mesh(poster, [g.grid_quad((0.0, 1.2, 2.0),
                                                                   (0.0, 0.8, 0.0),
                                                                   (0.0, 0.0, 1.0))])))
    nodes.append(g.Node("Lamp", translation=(2.5, 2.7, 2.0), light=g.point_light(2000.0)))
    return g.Scene("rug_poster_room", nodes, description=(
        "Closed 4 x 3 x 5 m room, a 2000 lm point light, a 2 x 1.5 m rug in the floor's "
        "plane and a 1 x 0.8 m poster in the west wall's plane."))


def main():
    out = os.path.join(HERE, "rug_poster_room.gltf")
    g.GltfWriter(scene_rug_poster_room()).write_gltf(out)
    print("wrote", out)


if __name__ == "__main__":
    main()
