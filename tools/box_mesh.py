#!/usr/bin/python3
"""Writes the box angio-run builds for `domain: {size, divisions}` as a mesh file, in angiocosim's
own order (node (i, j, k) is i + (nx+1)(j + (ny+1)k), elements x fastest, the six face sets
x_min ... z_max with their quads outward): an FEBio .feb (format 4.0, or 2.5) or a gmsh .msh
(format 4.1, ASCII). Reading it back with `domain: {mesh: FILE}` gives the very mesh of the
built-in box, so the two runs are the same run (test `MeshImport.*`). Also a starting point to
edit in FEBio Studio or gmsh.

    tools/box_mesh.py --size 10250 2750 1500 --divisions 28 7 4 --out lac_box.feb [--feb-version 2.5]
"""
import argparse
import sys

FACES = ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"]


def box(size, n):
    """Nodes, hex8 elements (0-based) and {face: [quads]} exactly as geometry/hex_mesh.cpp makes them."""
    lo, hi = (0.0, 0.0, 0.0), tuple(float(s) for s in size)
    p = [d + 1 for d in n]
    idx = lambda i, j, k: i + p[0] * (j + p[1] * k)

    def coord(d, s):  # the same floating-point operations as make_box_mesh
        return hi[d] if s == n[d] else lo[d] + (hi[d] - lo[d]) * s / n[d]

    nodes = [(coord(0, i), coord(1, j), coord(2, k)) for k in range(p[2]) for j in range(p[1]) for i in range(p[0])]
    elements = [(idx(i, j, k), idx(i + 1, j, k), idx(i + 1, j + 1, k), idx(i, j + 1, k),
                 idx(i, j, k + 1), idx(i + 1, j, k + 1), idx(i + 1, j + 1, k + 1), idx(i, j + 1, k + 1))
                for k in range(n[2]) for j in range(n[1]) for i in range(n[0])]
    faces = {}
    for axis in range(3):
        a1, a2 = (axis + 1) % 3, (axis + 2) % 3
        for side in range(2):
            fixed = n[axis] if side else 0

            def node(s1, s2):
                ijk = [0, 0, 0]
                ijk[axis], ijk[a1], ijk[a2] = fixed, s1, s2
                return idx(*ijk)

            quads = []
            for s2 in range(n[a2]):
                for s1 in range(n[a1]):
                    q = [node(s1, s2), node(s1 + 1, s2), node(s1 + 1, s2 + 1), node(s1, s2 + 1)]
                    quads.append(q if side else q[::-1])
            faces[FACES[2 * axis + side]] = quads
    return nodes, elements, faces


def write_feb(path, nodes, elements, faces, version):
    section = "Geometry" if version == "2.5" else "Mesh"
    out = ['<?xml version="1.0" encoding="ISO-8859-1"?>', f'<febio_spec version="{version}">', f"  <{section}>",
           '    <Nodes name="gel">']
    out += [f'      <node id="{i + 1}">{x!r},{y!r},{z!r}</node>' for i, (x, y, z) in enumerate(nodes)]
    out += ["    </Nodes>", '    <Elements type="hex8" name="gel">' if version != "2.5" else
            '    <Elements type="hex8" mat="1" elset="gel">']
    out += [f'      <elem id="{e + 1}">{",".join(str(a + 1) for a in conn)}</elem>' for e, conn in enumerate(elements)]
    out.append("    </Elements>")
    for name in FACES:
        out.append(f'    <Surface name="{name}">')
        out += [f'      <quad4 id="{q + 1}">{",".join(str(a + 1) for a in quad)}</quad4>' for q, quad in enumerate(faces[name])]
        out.append("    </Surface>")
    out += [f"  </{section}>", "</febio_spec>", ""]
    with open(path, "w") as f:
        f.write("\n".join(out))


def write_msh(path, nodes, elements, faces, size):
    sx, sy, sz = (float(s) for s in size)
    bounds = {"x_min": (0, 0, 0, 0, sy, sz), "x_max": (sx, 0, 0, sx, sy, sz), "y_min": (0, 0, 0, sx, 0, sz),
              "y_max": (0, sy, 0, sx, sy, sz), "z_min": (0, 0, 0, sx, sy, 0), "z_max": (0, 0, sz, sx, sy, sz)}
    out = ["$MeshFormat", "4.1 0 8", "$EndMeshFormat", "$PhysicalNames", str(len(FACES) + 1)]
    out += [f'2 {t + 1} "{name}"' for t, name in enumerate(FACES)] + [f'3 {len(FACES) + 1} "gel"', "$EndPhysicalNames"]
    # One surface entity per face set (tag = its physical tag), one volume; no points or curves.
    out += ["$Entities", f"0 0 {len(FACES)} 1"]
    out += [f"{t + 1} {' '.join(repr(float(b)) for b in bounds[name])} 1 {t + 1} 0" for t, name in enumerate(FACES)]
    out += [f"1 0.0 0.0 0.0 {sx!r} {sy!r} {sz!r} 1 {len(FACES) + 1} {len(FACES)} " + " ".join(str(t + 1) for t in range(len(FACES))),
            "$EndEntities"]
    out += ["$Nodes", f"1 {len(nodes)} 1 {len(nodes)}", f"3 1 0 {len(nodes)}"]
    out += [str(i + 1) for i in range(len(nodes))] + [f"{x!r} {y!r} {z!r}" for x, y, z in nodes] + ["$EndNodes"]
    quad_count = sum(len(q) for q in faces.values())
    out += ["$Elements", f"{len(FACES) + 1} {quad_count + len(elements)} 1 {quad_count + len(elements)}"]
    tag = 0
    for t, name in enumerate(FACES):
        out.append(f"2 {t + 1} 3 {len(faces[name])}")
        for quad in faces[name]:
            tag += 1
            out.append(f"{tag} " + " ".join(str(a + 1) for a in quad))
    out.append(f"3 1 5 {len(elements)}")
    for conn in elements:
        tag += 1
        out.append(f"{tag} " + " ".join(str(a + 1) for a in conn))
    out += ["$EndElements", ""]
    with open(path, "w") as f:
        f.write("\n".join(out))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=float, nargs=3, required=True, metavar=("X", "Y", "Z"), help="µm")
    ap.add_argument("--divisions", type=int, nargs=3, required=True, metavar=("NX", "NY", "NZ"))
    ap.add_argument("--out", required=True, help="FILE.feb or FILE.msh")
    ap.add_argument("--feb-version", default="4.0", choices=["4.0", "3.0", "2.5"])
    a = ap.parse_args(argv)
    if min(a.divisions) < 1 or min(a.size) <= 0:
        ap.error("--size must be positive and --divisions at least 1")
    nodes, elements, faces = box(a.size, a.divisions)
    if a.out.lower().endswith(".feb"):
        write_feb(a.out, nodes, elements, faces, a.feb_version)
    elif a.out.lower().endswith(".msh"):
        write_msh(a.out, nodes, elements, faces, a.size)
    else:
        ap.error("--out must end in .feb or .msh")


if __name__ == "__main__":
    main(sys.argv[1:])
