#!/usr/bin/env python3
"""Writes the small seed corpora for the fuzz targets into fuzz/corpus/{ply,xyz}: a few valid files
of each flavour (every PLY encoding, lists and elements before and after the vertices, the header
shapes of common writers, CRLF; XYZ with spaces, tabs, commas, header lines, comments)."""
import os
import struct

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fuzz", "corpus")

CODES = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I",
         "float": "f", "double": "d", "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
         "int32": "i", "uint32": "I", "float32": "f", "float64": "d"}


def ply(fmt, elements, comments=(), eol="\n"):
    """elements: [(name, [(type, name) or (type, name, count_type)], rows)]"""
    lines = ["ply", f"format {fmt} 1.0", *comments]
    for name, props, rows in elements:
        lines.append(f"element {name} {len(rows)}")
        for p in props:
            lines.append(f"property list {p[2]} {p[0]} {p[1]}" if len(p) == 3 else f"property {p[0]} {p[1]}")
    lines.append("end_header")
    out = (eol.join(lines) + eol).encode()
    order = ">" if fmt == "binary_big_endian" else "<"
    for name, props, rows in elements:
        for row in rows:
            values, texts, k = [], [], 0
            for p in props:
                if len(p) == 3:
                    n = row[k]
                    values.append((p[2], n))
                    values += [(p[0], v) for v in row[k + 1:k + 1 + n]]
                    k += 1 + n
                else:
                    values.append((p[0], row[k]))
                    k += 1
            if fmt == "ascii":
                out += (" ".join(repr(v) if isinstance(v, float) else str(v) for _, v in values) + eol).encode()
            else:
                for t, v in values:
                    out += struct.pack(order + CODES[t], v)
    return out


xyz3 = [("float", "x"), ("float", "y"), ("float", "z")]
normals = [("float", "nx"), ("float", "ny"), ("float", "nz")]
pts = [[0.5 * i, -1.25 * i, 2.0 + i] for i in range(4)]
files = {}
for fmt in ("ascii", "binary_little_endian", "binary_big_endian"):
    short = {"ascii": "ascii", "binary_little_endian": "le", "binary_big_endian": "be"}[fmt]
    files[f"ply/points_{short}.ply"] = ply(fmt, [("vertex", xyz3, pts)])
    files[f"ply/mesh_{short}.ply"] = ply(fmt, [
        ("material", [("uchar", "tags", "uchar"), ("float", "shine")], [[2, 1, 2, 0.5]]),
        ("vertex", xyz3 + normals + [("uchar", "red"), ("uchar", "green"), ("uchar", "blue"), ("double", "time")],
         [p + [0.0, 0.0, 1.0, 255, 128, 0, 0.25 * i] for i, p in enumerate(pts)]),
        ("face", [("int", "vertex_indices", "uchar")], [[3, 0, 1, 2], [4, 0, 1, 2, 3]]),
        ("edge", [("int", "vertex1"), ("int", "vertex2")], [[0, 1]]),
    ], comments=["comment fuzz seed", "obj_info seed"])
    files[f"ply/every_type_{short}.ply"] = ply(fmt, [("vertex", [
        ("int8", "x"), ("uint16", "y"), ("int32", "z"), ("uint8", "a"), ("int16", "b"), ("uint32", "c"),
        ("float32", "d"), ("float64", "e"), ("char", "f"), ("ushort", "g")],
        [[-5, 7, 100000, 255, -300, 4000000000, 0.1, 0.2, -128, 65535]])])
files["ply/open3d_double_le.ply"] = ply("binary_little_endian", [(
    "vertex", [("double", "x"), ("double", "y"), ("double", "z"), ("double", "nx"), ("double", "ny"),
               ("double", "nz"), ("uchar", "red"), ("uchar", "green"), ("uchar", "blue")],
    [p + [1.0, 0.0, 0.0, 1, 2, 3] for p in pts])], comments=["comment Created by Open3D"])
files["ply/pcl_camera_le.ply"] = ply("binary_little_endian", [
    ("vertex", xyz3 + normals + [("float", "curvature")], [p + [0.0, 1.0, 0.0, 0.5] for p in pts]),
    ("face", [], []),
    ("camera", [("float", "view_px"), ("float", "focal"), ("int", "viewportx"), ("int", "viewporty")],
     [[0.0, 1.0, 640, 480]])], comments=["comment PCL generated"])
files["ply/crlf_ascii.ply"] = ply("ascii", [("vertex", xyz3, pts)], eol="\r\n")
files["ply/faces_first_le.ply"] = ply("binary_little_endian", [
    ("face", [("uint", "vertex_indices", "uchar")], [[3, 0, 1, 2]]),
    ("vertex", xyz3, pts)], comments=["comment Created in Blender version 4.1.0"])

files["xyz/spaces.xyz"] = b"1 2 3\n4.5 -6 7e2\n  8 9 10\n"
files["xyz/tabs_extra.xyz"] = b"1\t2\t3\t255\t0\t0\n4\t5\t6\t0\t255\t0\n"
files["xyz/csv_header.csv"] = b"x,y,z,intensity,time\n1,2,3,40,0.5\n4, 5, 6,41,0.75\n"
files["xyz/cloudcompare.txt"] = b"//X Y Z Rf Gf Bf\n1.5 2.5 3.5 0.1 0.2 0.3\n"
files["xyz/comments_crlf.xyz"] = b"# scan\r\n\r\n1 2 3 rest of line\r\n# mid\r\n4 5 6\r\n"
files["xyz/no_final_newline.xyz"] = b"1 2 3\n4 5 6"
# Double text (map coordinates) and a named column; the last line makes the input's hash pick the
# unshifted pass that is also written as PLY (fuzz_knobs.hpp: variant & 7 == 2).
files["xyz/map_doubles_to_ply.xyz"] = (b"x y z intensity\n4000000.12 -3999999.5 12.25 7\n"
                                       b"4000001.5 -3999998 12 8.5\n# seed 7\n")
# A UTF-8 byte-order mark before a header, lone CR line ends (old Mac tools), and a corrupt first
# row that must be an error rather than a header.
files["xyz/bom_header.xyz"] = b"\xef\xbb\xbfx y z t\n1 2 3 0.5\n4 5 6 0.75\n"
files["xyz/lone_cr.xyz"] = b"x y z\r1 2 3\r# c\r4 5 6\r\n7 8 9"
files["xyz/corrupt_first_row.xyz"] = b"1;2;3\n4 5 6\n"

for name, data in files.items():
    path = os.path.join(root, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)
print(f"wrote {len(files)} seed files under fuzz/corpus/")
