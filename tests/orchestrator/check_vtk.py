#!/usr/bin/python3
"""Validates the ParaView files of a run directory against the VTK XML file format, independently
of the C++ writer: parses mesh.pvd / vessels.pvd, every frame they list, decodes each inline binary
array (base64 of a UInt64 byte count + little-endian values, or zlib-compressed blocks behind a
vtkZLibDataCompressor header) and checks sizes, connectivity,
offsets, cell types and that each file's TimeValue equals its timestep in the collection.

  check_vtk.py RUN_DIR [--require-mesh-arrays a,b] [--frames N]
Prints one JSON object (per series: times, arrays of the last frame with their sums) and exits
1 with the reason on the first violation."""
import base64
import json
import math
import os
import struct
import sys
import xml.etree.ElementTree as ET
import zlib

TYPES = {"Float64": ("d", 8), "Float32": ("f", 4), "Int64": ("q", 8), "Int32": ("i", 4),
         "UInt8": ("B", 1), "UInt32": ("I", 4), "UInt64": ("Q", 8)}


VALUES = {}  # DataArray element -> its decoded values


class Invalid(Exception):
    pass


def decompress(name, text, hcode, hsize):
    """vtkZLibDataCompressor inline layout: base64(header) + base64(blocks); header = [blocks,
    block size, last partial block size (0: full), compressed size of each block]."""
    first = base64.b64decode(text[:4 * math.ceil(3 * hsize / 3)], validate=True)[:3 * hsize]
    blocks, block, last = struct.unpack(f"<3{hcode}", first)
    header_chars = 4 * math.ceil((3 + blocks) * hsize / 3)
    header = base64.b64decode(text[:header_chars], validate=True)
    sizes = struct.unpack(f"<{blocks}{hcode}", header[3 * hsize:(3 + blocks) * hsize])
    packed = base64.b64decode(text[header_chars:], validate=True)
    if sum(sizes) != len(packed):
        raise Invalid(f"array {name}: compressed sizes {sum(sizes)} != data {len(packed)} bytes")
    out, at = b"", 0
    for i, size in enumerate(sizes):
        chunk = zlib.decompress(packed[at:at + size])
        expected = last if (i == blocks - 1 and last) else block
        if len(chunk) != expected:
            raise Invalid(f"array {name}: block {i} decompresses to {len(chunk)} bytes, header says {expected}")
        out += chunk
        at += size
    return out


def decode(array, header_type, compressor=None):
    fmt = array.get("format")
    kind = array.get("type")
    if kind not in TYPES:
        raise Invalid(f"array {array.get('Name')}: unknown type {kind}")
    code, size = TYPES[kind]
    text = (array.text or "").strip()
    if fmt == "ascii":
        return [float(v) for v in text.split()]
    if fmt != "binary":
        raise Invalid(f"array {array.get('Name')}: format {fmt} not handled")
    hcode, hsize = TYPES[header_type]
    if compressor == "vtkZLibDataCompressor":
        data = decompress(array.get("Name"), "".join(text.split()), hcode, hsize)
        if len(data) % size:
            raise Invalid(f"array {array.get('Name')}: {len(data)} bytes is not a whole number of {kind}")
        return list(struct.unpack(f"<{len(data) // size}{code}", data))
    if compressor:
        raise Invalid(f"array {array.get('Name')}: compressor {compressor} not handled")
    raw = base64.b64decode(text, validate=True)
    (nbytes,) = struct.unpack("<" + hcode, raw[:hsize])
    if nbytes != len(raw) - hsize or nbytes % size:
        raise Invalid(f"array {array.get('Name')}: header says {nbytes} bytes, block has {len(raw) - hsize}")
    return list(struct.unpack(f"<{nbytes // size}{code}", raw[hsize:]))


def check_arrays(section, count, what):
    out = {}
    if section is None:
        return out
    for a in section.findall("DataArray"):
        name = a.get("Name")
        comps = int(a.get("NumberOfComponents", "1"))
        values = VALUES[a]
        if len(values) != count * comps:
            raise Invalid(f"{what} array {name}: {len(values)} values for {count} x {comps}")
        if not all(math.isfinite(v) for v in values):
            raise Invalid(f"{what} array {name}: non-finite values")
        out[name] = {"components": comps, "sum": sum(values), "count": len(values)}
    return out


def check_dataset(path, kind, timestep):
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != kind:
        raise Invalid(f"{path}: not a VTKFile of type {kind}")
    if root.get("byte_order") != "LittleEndian":
        raise Invalid(f"{path}: byte_order {root.get('byte_order')}")
    header_type = root.get("header_type", "UInt32")
    for a in root.iter("DataArray"):
        VALUES[a] = decode(a, header_type, root.get("compressor"))
    grid = root.find(kind)
    times = [VALUES[a] for a in grid.findall("FieldData/DataArray") if a.get("Name") == "TimeValue"]
    if len(times) != 1 or len(times[0]) != 1 or abs(times[0][0] - timestep) > 1e-12 * max(1, abs(timestep)):
        raise Invalid(f"{path}: TimeValue {times} != pvd timestep {timestep}")
    piece = grid.find("Piece")
    n_points = int(piece.get("NumberOfPoints"))
    points = piece.find("Points/DataArray")
    if int(points.get("NumberOfComponents")) != 3 or len(VALUES[points]) != 3 * n_points:
        raise Invalid(f"{path}: Points do not match NumberOfPoints={n_points}")
    cells_tag, n_cells_attr, per_cell = (("Cells", "NumberOfCells", 8) if kind == "UnstructuredGrid"
                                        else ("Lines", "NumberOfLines", 2))
    n_cells = int(piece.get(n_cells_attr))
    cells = {a.get("Name"): VALUES[a] for a in piece.find(cells_tag).findall("DataArray")}
    conn, offsets = cells["connectivity"], cells["offsets"]
    if len(offsets) != n_cells or (n_cells and offsets[-1] != len(conn)):
        raise Invalid(f"{path}: offsets do not close the connectivity")
    if any(offsets[i] - (offsets[i - 1] if i else 0) != per_cell for i in range(n_cells)):
        raise Invalid(f"{path}: a cell without {per_cell} points")
    if any(c < 0 or c >= n_points for c in conn):
        raise Invalid(f"{path}: connectivity outside the points")
    if kind == "UnstructuredGrid" and set(cells["types"]) - {12}:
        raise Invalid(f"{path}: cell types {set(cells['types'])}, expected 12 (hexahedron)")
    return {"points": n_points, "cells": n_cells,
            "point_data": check_arrays(piece.find("PointData"), n_points, "point"),
            "cell_data": check_arrays(piece.find("CellData"), n_cells, "cell")}


def check_series(run_dir, pvd, kind):
    path = os.path.join(run_dir, pvd)
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        raise Invalid(f"{path}: not a VTK Collection")
    frames = root.findall("Collection/DataSet")
    times = [float(f.get("timestep")) for f in frames]
    if not frames or times[0] != 0.0:
        raise Invalid(f"{path}: frame 0 at time 0 missing")
    if any(b < a for a, b in zip(times, times[1:])):
        raise Invalid(f"{path}: times not in order: {times}")
    last = None
    for f in frames:
        last = check_dataset(os.path.join(run_dir, f.get("file")), kind, float(f.get("timestep")))
    return {"times": times, "last": last}


def main(argv):
    run_dir = argv[1]
    required = []
    frames = None
    args = argv[2:]
    while args:
        flag = args.pop(0)
        if flag == "--require-mesh-arrays":
            required = args.pop(0).split(",")
        elif flag == "--frames":
            frames = int(args.pop(0))
    try:
        result = {"mesh": check_series(run_dir, "mesh.pvd", "UnstructuredGrid"),
                  "vessels": check_series(run_dir, "vessels.pvd", "PolyData")}
        last = result["mesh"]["last"]
        present = set(last["point_data"]) | set(last["cell_data"])
        missing = [a for a in required if a not in present]
        if missing:
            raise Invalid(f"mesh arrays missing: {missing} (present: {sorted(present)})")
        if frames is not None and len(result["mesh"]["times"]) != frames:
            raise Invalid(f"{len(result['mesh']['times'])} frames, expected {frames}")
        if result["mesh"]["times"] != result["vessels"]["times"]:
            raise Invalid("mesh.pvd and vessels.pvd list different times")
    except (Invalid, ET.ParseError, KeyError, AttributeError, ValueError) as e:
        print(f"check_vtk: {e}", file=sys.stderr)
        return 1
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
