#!/usr/bin/env python3
"""Writes testdata/photometry/conference_room_deko.gltf from the default room.

The default conference room (testdata/default/, made by generate_testdata.py)
with its three cos^n spots replaced by Deko-Light Acrux downlights
(DekoLight_acrux_565315.ldt, EULUMDAT): each spot node keeps its place and
aim and gets node extras {"radiopt": {"photometry": "DekoLight_acrux_565315.ldt"}}
and `intensity` 1 (as measured). The buffer is embedded (base64), so the file
needs nothing beside it but the .ldt. Byte-identical on every run:
  python3 testdata/photometry/make_example.py
"""
import base64
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOM = os.path.join(os.path.dirname(HERE), "default", "conference_room.gltf")
LDT = "DekoLight_acrux_565315.ldt"

with open(ROOM) as f:
    gltf = json.load(f)
with open(os.path.join(os.path.dirname(ROOM), gltf["buffers"][0]["uri"]), "rb") as f:
    data = f.read()
gltf["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
for light in gltf["extensions"]["KHR_lights_punctual"]["lights"]:
    light["intensity"] = 1.0
    light["name"] = light["name"].replace("Spot", "Downlight")
for node in gltf["nodes"]:
    if "KHR_lights_punctual" in node.get("extensions", {}):
        node["name"] = node["name"].replace("Spot", "Downlight")
        node["extras"] = {"radiopt": {"photometry": LDT}}
gltf["asset"]["generator"] = "radiopt testdata/photometry/make_example.py"
with open(os.path.join(HERE, "conference_room_deko.gltf"), "w") as f:
    json.dump(gltf, f, indent=1, sort_keys=True)
    f.write("\n")
