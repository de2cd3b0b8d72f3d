#!/usr/bin/env python3
"""Writes the bad-file corpus of testdata/photometry/bad/ from the good files.

Each bad file is a real manufacturer's file (testdata/photometry/) with one
defect, so that its reader's message names exactly that defect. Run from
anywhere:  python3 testdata/photometry/bad/make_bad_files.py
Output is byte-identical on every run (CRLF kept as in the originals).
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
GOOD = os.path.dirname(HERE)


def read(name):
    with open(os.path.join(GOOD, name), "rb") as f:
        return f.read()


def write(name, data):
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


def replace_once(data, old, new):
    assert data.count(old) >= 1, old
    return data.replace(old, new, 1)


rab7 = read("RAB_7.ies")
lines = rab7.split(b"\r\n")
# Cut inside the line of counts after TILT=NONE (line 22).
write("truncated.ies", b"\r\n".join(lines[:21]) + b"\r\n24 -1\r\n")
# 38 vertical angles announced, 37 present.
write("wrong_counts.ies", replace_once(rab7, b"24 -1 1 37 1 1 1", b"24 -1 1 38 1 1 1"))
# A letter O for a zero in the candela values (line 27).
write("non_numeric.ies", replace_once(rab7, b" 102 90 79 68", b" 102 9O 79 68"))
# A tilt file that is not there.
write("tilt_file_missing.ies", replace_once(rab7, b"TILT=NONE", b"TILT=DLED6R8Y.TLT"))
# A negative candela value.
write("negative_candela.ies", replace_once(rab7, b"269 268 266", b"269 -268 266"))
# Photometric type 4 does not exist (1 = C, 2 = B, 3 = A).
write("unknown_photometric_type.ies", replace_once(rab7, b"24 -1 1 37 1 1 1", b"24 -1 1 37 1 4 1"))
# Type B (floodlights): valid LM-63 that radiopt does not read.
write("type_b.ies", replace_once(rab7, b"24 -1 1 37 1 1 1", b"24 -1 1 37 1 2 1"))
# No TILT line at all (a text file that is not IES).
write("no_tilt.ies", b"IESNA:LM-63-2002\r\n[TEST]no tilt line\r\n1 2 3\r\n")

deko = read("DekoLight_acrux_565315.ldt")
deko_lines = deko.split(b"\r\n")
# Cut in the middle of the intensities.
write("truncated.ldt", b"\r\n".join(deko_lines[:500]) + b"\r\n")
# Isym 7 does not exist.
write("unknown_symmetry.ldt", b"\r\n".join(deko_lines[:2] + [b"7"] + deko_lines[3:]))
# Mc 34 instead of 36: two planes' worth of lines left over.
write("wrong_counts.ldt", b"\r\n".join(deko_lines[:3] + [b"34"] + deko_lines[4:]))
# A gamma angle written as text.
g = deko_lines.index(b"0", 26 + 6 + 10 + 36)  # First gamma angle.
write("non_numeric.ldt", b"\r\n".join(deko_lines[:g] + [b"zero"] + deko_lines[g + 1:]))
# A negative intensity (first value of plane C0).
v = 26 + 6 + 10 + 36 + 19
write("negative_intensity.ldt",
      b"\r\n".join(deko_lines[:v] + [b"-" + deko_lines[v]] + deko_lines[v + 1:]))
