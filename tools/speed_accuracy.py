#!/usr/bin/python3
"""Mechanics cost against mechanics error, path by path: one recorded run's mechanics requests
(its sprouts, φ and ρ of every solve) replayed under each setting against a reference setting.

The coupled model is chaotic, so two settings run as two runs give two realisations; replaying
the same recorded requests removes that: every setting solves exactly the same loads, and the
difference of its displacements from the reference setting's is its error alone.

  1. `angio-trace replay RUN/trace.pb --set <reference> --record REF` against a fresh
     angio-mechanics: the reference setting's replies to the recorded requests (REF, a trace).
  2. For each case, `angio-trace replay REF --set <case> --record CASE`: the case's replies to the
     same requests, and its compute seconds (the service's own Timing). The two recordings are
     then compared here (Recording, compare):
  error = max over all solves and nodes of |u − u_ref| / max |u_ref|; contraction error = max over
  all solves of the largest |ε − ε_ref| of the box's ε_xx, ε_yy, ε_zz (model.md §1, strain units);
  cost = compute seconds per solve (one thread: backend_properties.threads = 1 in the reference
  and so in every case).
  3. With a `finer:` setting in the cases file, the reference itself against it: how well the
     reference is known (the table's error floor).
  The mesh as the knob (`reference_mesh: [nx, ny, nz]`, a case's `mesh: [...]`): the reference
  and every case replay RUN's own requests, each on its mesh (`angio-trace replay --remesh`), u is
  compared at the nodes two meshes share and the box strains each on its own mesh.

  --fidelity-table F writes what `fidelity:` in a scene chooses from (docs/speed_accuracy.md,
  "Fidelity per scene"): each case's whole mechanics setting, its cost and both errors, each error
  with the floor added (a bound against the finer setting, by the triangle inequality).

  tools/speed_accuracy.py RUN [--cases FILE] [--markdown F] [--png F] [--json F]
                          [--fidelity-table F --scene NAME] [--bin BUILD/bin] [--replot JSON]
RUN is a run directory with a trace.pb (e.g. of `angio-run configs/lac.yaml`). The cases file is
YAML: `reference: [path=value, ...]`, optional `finer: [path=value, ...]` and `cases: [{name,
set: [path=value, ...], mesh: [nx, ny, nz]}]` (set and mesh optional), each case's (and finer's)
settings applied on top of the reference's; default configs/speed_accuracy/lac_mechanics.yaml.
Needs the build's angio-mechanics and angio-trace (build/bin) and python3-yaml."""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import textwrap
import time

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from angio_study.analysis import finish_cost_error_chart, pareto  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_BIN = os.path.join(HERE, "..", "build", "bin")


def replay(bin_dir, trace, settings, workdir, name, record=None, mesh=None):
    """One replay against a fresh angio-mechanics (on the box with divisions `mesh`, if given);
    its JSON result."""
    stem = "".join(c if c.isalnum() else "_" for c in name)  # a case name may hold "/" or spaces
    sock = os.path.join(workdir, stem + ".sock")
    log = open(os.path.join(workdir, stem + ".log"), "w")
    service = subprocess.Popen([os.path.join(bin_dir, "angio-mechanics"), "--bind", "ipc://" + sock], stdout=log, stderr=log)
    try:
        for _ in range(100):
            if os.path.exists(sock):
                break
            time.sleep(0.05)
        cmd = [os.path.join(bin_dir, "angio-trace"), "replay", trace, "--endpoint", "ipc://" + sock, "--json",
               "--silence-timeout", "120"]
        for s in settings:
            cmd += ["--set", s]
        if record:
            cmd += ["--record", record]
        if mesh:
            cmd += ["--remesh", ",".join(str(int(d)) for d in mesh)]
        out = subprocess.run(cmd, capture_output=True, text=True)
        if out.returncode not in (0, 1):  # 1: differs (a case's error), anything else: no answer
            raise RuntimeError(f"{name}: angio-trace replay exit {out.returncode}: {out.stdout[-400:]} {out.stderr[-400:]}")
        result = json.loads(out.stdout.strip().splitlines()[-1])
        if result["failure"]:
            raise RuntimeError(f"{name}: {result['failure']}")
        return result
    finally:
        service.terminate()
        service.wait(timeout=30)
        log.close()


def trace_module(bin_dir):
    sys.path.insert(0, os.path.join(bin_dir, "..", "python"))  # the build's package, with its generated messages_pb2
    from angiocosim import trace
    return trace


class Recording:
    """A trace's mechanics replies on its own mesh: u of every solve (3 per node), the node
    positions (of the mechanics Init, which a --remesh replay records rewritten) and the box
    strains."""

    def __init__(self, bin_dir, path):
        with trace_module(bin_dir).open(path) as t:
            envelopes = [r.envelope() for r in t.records()]
        mesh = next(e.init.mesh for e in envelopes if e.HasField("init") and e.init.HasField("mechanics"))
        xyz = mesh.node_coordinates
        self.nodes = [tuple(xyz[3 * i:3 * i + 3]) for i in range(len(xyz) // 3)]
        self.u = [list(e.mechanics_reply.kinematics.displacement) for e in envelopes if e.HasField("mechanics_reply")]
        self.strains = BoxStrains(self.nodes)

    def shared_nodes(self, other):
        """(own index, other's index) of the nodes both meshes have (all of them on one mesh;
        the coarser mesh's nodes under a nested refinement)."""
        key = lambda x: tuple(round(c, 6) for c in x)  # noqa: E731  the same point up to roundoff of the box's spacing
        theirs = {key(x): i for i, x in enumerate(other.nodes)}
        return [(i, theirs[key(x)]) for i, x in enumerate(self.nodes) if key(x) in theirs]


class BoxStrains:
    """The box's ε_xx, ε_yy, ε_zz of model.md §1 as geometry/probes.cpp takes them: the contraction
    from the corner where the symmetry planes meet (the coordinates' maxima) to the node with that
    axis at its minimum. Both nodes must exist."""

    def __init__(self, nodes):
        lo = [min(n[a] for n in nodes) for a in range(3)]
        hi = [max(n[a] for n in nodes) for a in range(3)]
        size = max(h - l for h, l in zip(hi, lo))

        def node_at(point):
            best = min(range(len(nodes)), key=lambda i: max(abs(nodes[i][a] - point[a]) for a in range(3)))
            if max(abs(nodes[best][a] - point[a]) for a in range(3)) > 1e-9 * size:
                raise RuntimeError(f"the box's contraction needs a mesh node at {point}; this mesh has none")
            return best
        self.corner = node_at(hi)
        self.ends = [node_at([lo[a] if a == axis else hi[a] for a in range(3)]) for axis in range(3)]
        self.lengths = [hi[a] - lo[a] for a in range(3)]

    def __call__(self, u):
        return [(u[3 * self.ends[a] + a] - u[3 * self.corner + a]) / self.lengths[a] for a in range(3)]


def compare(case, ref):
    """(max |Δu| over every solve and shared node, max |Δε| over every solve and box axis, the
    number of shared nodes): each recording's strains on its own mesh."""
    if len(case.u) != len(ref.u):
        raise RuntimeError(f"{len(case.u)} solves against the reference's {len(ref.u)}")
    shared = case.shared_nodes(ref)
    du = max(max(abs(c[3 * i + k] - r[3 * j + k]) for i, j in shared for k in range(3)) for c, r in zip(case.u, ref.u))
    de = max(max(abs(a - b) for a, b in zip(case.strains(c), ref.strains(r))) for c, r in zip(case.u, ref.u))
    return du, de, len(shared)


def plot(rows, png, title):
    """Cost against each error (displacement, box contraction), side by side; the points are
    numbered, the names listed below, so that close settings stay readable."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 6.2))
    for ax, key, label in ((axes[0], "error", "max |u − u_ref| / max |u_ref| over all solves"),
                           (axes[1], "contraction_error", "max |ε − ε_ref| of the box over all solves")):
        points = [(r["seconds_per_solve"], max(r[key], 1e-16)) for r in rows]
        front = pareto(points)
        ax.plot([points[i][0] for i in front], [points[i][1] for i in front], "k--", lw=1, label="non-dominated front")
        for n, (r, (c, e)) in enumerate(zip(rows, points), 1):
            style = dict(marker="*", s=160, c="tab:red") if r["name"] == "default" else dict(marker="o", s=36, c="tab:blue")
            ax.scatter([c], [e], zorder=3, **style)
            ax.annotate(str(n), (c, e), textcoords="offset points", xytext=(4, 3), fontsize=7)
        if ax is axes[0]:
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("mechanics compute seconds per solve (one thread)")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=8)
    names = "   ".join(f"{n} {r['name']}" for n, r in enumerate(rows, 1))
    fig.text(0.01, 0.01, "\n".join(textwrap.wrap(names + "   (zero errors drawn at 1e-16; the red star is the default)", 190)),
             fontsize=7, va="bottom")
    finish_cost_error_chart(fig, axes[1], "mechanics compute seconds per solve (one thread)",
                            "max |ε − ε_ref| of the box over all solves", title, png)
    fig.subplots_adjust(bottom=0.2)  # room for the list of names under the tight layout
    fig.savefig(png, dpi=110)


def replot(args):
    """--replot JSON: the table and the chart again from a saved --json, without replaying."""
    with open(args.replot) as f:
        saved = json.load(f)
    return saved["rows"], saved.get("finer"), saved["solves"], saved["max_u_ref"], saved["reference"]


def setting_text(r):
    text = " ".join(r["set"]) or "—"
    return text + (f" on {'×'.join(str(d) for d in r['mesh'])}" if r.get("mesh") else "")


def markdown(rows, reference, run, solves, floor):
    front = set(pareto([(r["seconds_per_solve"], r["error"]) for r in rows]))
    meshes = any(r.get("mesh") for r in rows)
    lines = [f"<!-- made by tools/speed_accuracy.py {run} -->", "",
             f"Reference: `{setting_text({'set': reference, 'mesh': rows[0].get('mesh')})}`; {solves} solves replayed per setting.", ""]
    if floor:
        lines += [f"The reference against the finer `{' '.join(floor['set'])}`: max |Δu| / max |u_ref| "
                  f"{floor['error']:.2e}, max |Δε| {floor['contraction_error']:.2e} (the fidelity table's floor).", ""]
    if meshes:
        lines += ["On another mesh, u is compared at the nodes both meshes share (their number is given); the box "
                  "strains each on its own mesh.", ""]
    lines += ["| setting | on top of the reference | compute s per solve | max \\|Δu\\| / max \\|u_ref\\| | max \\|Δu\\| (µm) "
              "| max \\|Δε\\| (box) |" + (" nodes compared |" if meshes else "") + " on the front |",
              "|---|---|---|---|---|---|" + ("---|" if meshes else "") + "---|"]
    for i, r in enumerate(rows):
        nodes = f" {r.get('shared_nodes', '—')} |" if meshes else ""
        lines.append(f"| {r['name']} | `{setting_text(r)}` | {r['seconds_per_solve']:.3f} | {r['error']:.2e} | "
                     f"{r['max_abs']:.3g} | {r['contraction_error']:.2e} |{nodes} {'yes' if i in front else ''} |")
    return "\n".join(lines) + "\n"


def whole_setting(reference, case_set):
    """The reference's settings overlaid by a case's, without the thread count (a cost
    normalisation, not part of the setting), as path=value strings sorted by path."""
    merged = {}
    for s in list(reference) + list(case_set):
        path, value = s.split("=", 1)
        merged[path] = value
    merged.pop("backend_properties.threads", None)
    return [f"{k}={v}" for k, v in sorted(merged.items())]


def round_up(x, digits=3):
    """x to `digits` significant figures, never below x: a rounded bound is still a bound."""
    if x <= 0:
        return 0.0
    scale = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.ceil(x / scale - 1e-9) * scale  # the 1e-9: x already on the grid up to rounding stays


def fidelity_table(rows, spec, floor, scene, run, solves, scale):
    """What a scene's `fidelity:` chooses from (orchestrator/fidelity/): every case as a whole
    mechanics setting with its cost and its errors bounded against the finer setting. The mesh is
    not a fidelity knob: a study of meshes makes no table."""
    if any(r.get("mesh") for r in rows):
        raise SystemExit("speed_accuracy: --fidelity-table: the cases change the mesh, which a fidelity table cannot hold")
    extra_u = floor["error"] if floor else 0.0
    extra_e = floor["contraction_error"] if floor else 0.0
    return {
        "format": "angiocosim fidelity table 1",
        "measured_on": {"scene": scene, "run": os.path.basename(os.path.normpath(run)), "solves": solves,
                        "max_u_ref": scale, "date": time.strftime("%Y-%m-%d", time.gmtime()),
                        "how": "tools/speed_accuracy.py (path by path, one thread)"},
        "floor": {"displacement_error": extra_u, "contraction_error": extra_e,
                  "against": whole_setting(spec["reference"], spec.get("finer", []))},
        "rows": [{"name": r["name"], "settings": whole_setting(spec["reference"], r["set"]),
                  "seconds_per_solve": round(r["seconds_per_solve"], 4),
                  "displacement_error": float(f"{round_up(r['error'] + extra_u):.3g}"),
                  "contraction_error": float(f"{round_up(r['contraction_error'] + extra_e):.3g}")} for r in rows],
    }


def measure(args, spec, work):
    """The reference's recording, then every case (and the finer setting) against it. With
    `reference_mesh` (the mesh is the knob) the reference and every case replay the run's own
    requests, each on its `mesh` (default: the run's), with the reference's settings under the
    case's; otherwise each case replays the reference's recording with its settings on top."""
    run_trace = os.path.join(args.run, "trace.pb")
    ref_trace = os.path.join(work, "reference.pb")
    ref_mesh = spec.get("reference_mesh")
    ref = replay(args.bin, run_trace, spec["reference"], work, "reference", record=ref_trace, mesh=ref_mesh)
    solves = ref["requests"] - 1
    reference = Recording(args.bin, ref_trace)
    scale = max(max(abs(v) for v in u) for u in reference.u)
    rows = [{"name": "reference", "set": [], "seconds_per_solve": ref["compute_seconds"] / solves, "error": 0.0,
             "max_abs": 0.0, "contraction_error": 0.0, "mesh": ref_mesh}]
    print(f"reference: {rows[0]['seconds_per_solve']:.3f} s/solve, max |u| {scale:.4g} µm", flush=True)

    def against_reference(name, settings, mesh=None):
        case_trace = os.path.join(work, f"case{len(rows)}.pb")
        if ref_mesh or mesh:
            r = replay(args.bin, run_trace, list(spec["reference"]) + list(settings), work, name, record=case_trace, mesh=mesh)
        else:
            r = replay(args.bin, ref_trace, settings, work, name, record=case_trace)
        du, de, shared = compare(Recording(args.bin, case_trace), reference)
        row = {"name": name, "set": settings, "seconds_per_solve": r["compute_seconds"] / solves,
               "error": du / scale, "max_abs": du, "contraction_error": de, "mesh": mesh, "shared_nodes": shared}
        print(f"{name}: {row['seconds_per_solve']:.3f} s/solve, error {row['error']:.2e} over {shared} nodes, Δε {de:.2e}",
              flush=True)
        return row

    for case in spec["cases"]:
        rows.append(against_reference(case["name"], case.get("set", []), case.get("mesh")))
    floor = against_reference("finer", spec["finer"], ref_mesh) if spec.get("finer") else None
    return rows, floor, solves, scale


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--cases", default=os.path.join(HERE, "..", "configs", "speed_accuracy", "lac_mechanics.yaml"))
    ap.add_argument("--markdown")
    ap.add_argument("--png")
    ap.add_argument("--json")
    ap.add_argument("--fidelity-table", help="write the table a scene's `fidelity:` chooses from (JSON)")
    ap.add_argument("--scene", help="the scene's name in the fidelity table (e.g. LAC)")
    ap.add_argument("--bin", default=DEFAULT_BIN, help="the build's bin folder (angio-mechanics, angio-trace)")
    ap.add_argument("--replot", metavar="JSON", help="make the table and chart from a saved --json instead of replaying")
    args = ap.parse_args()
    if args.fidelity_table and not args.scene:
        ap.error("--fidelity-table needs --scene")
    with open(args.cases) as f:
        spec = yaml.safe_load(f)
    if args.replot:
        rows, floor, solves, scale, spec["reference"] = replot(args)
    else:
        with tempfile.TemporaryDirectory(prefix="angio-speed-accuracy-") as work:
            rows, floor, solves, scale = measure(args, spec, work)
    text = markdown(rows, spec["reference"], args.run, solves, floor)
    print(text)
    if args.markdown:
        open(args.markdown, "w").write(text)
    if args.json:
        json.dump({"reference": spec["reference"], "max_u_ref": scale, "solves": solves, "rows": rows, "finer": floor},
                  open(args.json, "w"), indent=1)
    if args.fidelity_table:
        with open(args.fidelity_table, "w") as f:
            json.dump(fidelity_table(rows, spec, floor, args.scene, args.run, solves, scale), f, indent=1, ensure_ascii=False)
            f.write("\n")
    if args.png:
        plot(rows, args.png, f"mechanics cost against error, path by path ({os.path.basename(os.path.normpath(args.run))}, {solves} solves)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
