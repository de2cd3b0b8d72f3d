#!/usr/bin/env python3
"""Writes the tilt fixtures of testdata/photometry/ from the real RAB_7.ies.

RAB_7.ies (RAB Lighting, TILT=NONE) gets a made-up tilt table, as lamps whose
output depends on their burning position publish (metal halide, some
fluorescents; LM-63-2002 section 3.3): the candela values are those of the
real file, the multipliers are invented and round so that a test can state
them. Two forms:
  RAB_7_tilt_include.ies  TILT=INCLUDE, the table in the file
  RAB_7_tilt_file.ies     TILT=RAB_7_tilt.tlt, the table in that file beside it
Table: lamp-to-luminaire geometry 1, angles 0 30 60 90 (degrees from the
nadir), factors 1 0.9 0.75 0.6. Run from anywhere:
  python3 testdata/photometry/make_tilt_files.py
Output is byte-identical on every run (CRLF as in the original).
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
TABLE = b"1\r\n4\r\n0 30 60 90\r\n1 0.9 0.75 0.6\r\n"


def write(name, data):
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


with open(os.path.join(HERE, "RAB_7.ies"), "rb") as f:
    rab7 = f.read()
assert rab7.count(b"TILT=NONE\r\n") == 1
write("RAB_7_tilt_include.ies", rab7.replace(b"TILT=NONE\r\n", b"TILT=INCLUDE\r\n" + TABLE))
write("RAB_7_tilt_file.ies", rab7.replace(b"TILT=NONE\r\n", b"TILT=RAB_7_tilt.tlt\r\n"))
write("RAB_7_tilt.tlt", TABLE)
