#!/usr/bin/python3
"""x <-> y symmetry of a square gel's network, from the runs of configs/studies/square_gel_symmetry.yaml.

For every run the last vessel frame gives the length-weighted share of vessel length per 10° bin
of the angle to x and to y (whole gel, each segment's angle to the axis folded into 0-90°). The
difference d = x - y is compared two ways, per bin, over the seeds:

  independent  the plain seeds' d: mean, 95 % interval, t = mean / SE. A single realisation's
               fibril field is never exactly isotropic, so a few seeds can lean one way.
  mirror pair  (d of seed s + d of its x <-> y mirror image) / 2, with the mirrored run from
               growth.mirror_realisation_xy: true. A rule or a solve that treats x and y alike
               makes the pair's d vanish up to the divergence rounding starts; the realisation's
               own lean cancels. Passing, in every bin: no detectable bias (|t| below the
               two-sided Student-t quantile of a 1 % family-wise level over the 9 bins,
               Bonferroni: 8.4 for 5 pairs, 4.7 for 10) and a bounded one (|mean| + the 95 %
               half-width < 0.004, half of one realisation's seed-to-seed SD of d per bin).

  tools/symmetry_report.py runs/studies/square_gel_symmetry [--markdown FILE] [--png FILE]
Exit status: 0 every mirror-pair bin passes; 1 a bin does not; 2 missing or unreadable runs.
Needs VTK's Python module (Debian python3-vtk9) to read the frames."""
import argparse
import glob
import math
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from angio_study.analysis import student_t_quantile  # noqa: E402  (the studies' one t table)

BINS = 9
FAMILY_ALPHA = 0.01  # false-alarm probability of the whole histogram under no bias
BIAS_BOUND = 0.004   # share of vessel length per bin; one realisation's SD of d is ≈0.008


def t_limit(pairs):
    return student_t_quantile(1 - FAMILY_ALPHA / BINS / 2, pairs - 1)


def pairs_pass(mean, half, t, pairs):
    """No detectable bias and a bounded one, in every bin (see the module docstring)."""
    return bool(np.all(np.abs(t) < t_limit(pairs)) and np.all(np.abs(mean) + half < BIAS_BOUND))


def axis_shares(vtp):
    """Share of vessel length per 10° bin of the angle to x, to y and to z (3 × 9 array)."""
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(vtp)
    reader.Update()
    poly = reader.GetOutput()
    if poly.GetNumberOfPoints() == 0:
        raise ValueError(f"{vtp}: no points")
    points = vtk_to_numpy(poly.GetPoints().GetData()).astype(float)
    lines = poly.GetLines()
    conn = vtk_to_numpy(lines.GetConnectivityArray()).astype(np.int64)
    offsets = vtk_to_numpy(lines.GetOffsetsArray()).astype(np.int64)
    if np.any(np.diff(offsets) != 2):
        raise ValueError(f"{vtp}: expected two-point lines (one per segment)")
    d = points[conn[1::2]] - points[conn[0::2]]
    length = np.linalg.norm(d, axis=1)
    keep = length > 0
    d, length = d[keep], length[keep]
    shares = np.zeros((3, BINS))
    for axis in range(3):
        angle = np.degrees(np.arccos(np.clip(np.abs(d[:, axis]) / length, 0, 1)))
        b = np.minimum(BINS - 1, (angle // 10).astype(int))
        shares[axis] = np.bincount(b, weights=length, minlength=BINS) / length.sum()
    return shares


def displacement(vtu):
    """The nodal displacement of a mesh frame (n × 3)."""
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(vtu)
    reader.Update()
    data = reader.GetOutput().GetPointData().GetArray("displacement")
    if data is None:
        raise ValueError(f"{vtu}: no displacement array (missing frame?)")
    return vtk_to_numpy(data).reshape(-1, 3)


def mirror_nodes(divisions=(14, 14, 4)):
    """Node (i, j, k) of a structured box with NX = NY <-> node (j, i, k)."""
    nx, ny, nz = (d + 1 for d in divisions)
    n = np.arange(nx * ny * nz)
    i, j, k = n % nx, n // nx % ny, n // (nx * ny)
    return j + nx * (i + ny * k)


def mirror_difference(run_a, run_b, step):
    """max |u_A − mirror(u_B)| / max |u_A| at a step's mesh frame of two runs of the square gel."""
    name = os.path.join("frames", f"mesh_{step:04d}.vtu")
    ua, ub = displacement(os.path.join(run_a, name)), displacement(os.path.join(run_b, name))
    scale = np.abs(ua).max()
    if not scale > 0:
        raise ValueError(f"{run_a}: no displacement at step {step}")
    return np.abs(ua - ub[mirror_nodes()][:, [1, 0, 2]]).max() / scale


def last_vessel_frame(run):
    pvd = os.path.join(run, "vessels.pvd")
    if not os.path.exists(pvd):
        raise ValueError(f"{run}: no vessels.pvd (the study must keep frames: keep: all)")
    with open(pvd) as f:
        files = re.findall(r'file="([^"]+)"', f.read())
    if not files:
        raise ValueError(f"{pvd}: no frames")
    return os.path.join(run, files[-1])


def case_runs(study, mechanics, mirror):
    pattern = os.path.join(study, "runs", f"mechanics={mechanics},mirror={mirror}", "seed*")
    runs = {}
    for run in glob.glob(pattern):
        m = re.search(r"seed(\d+)$", run)
        if m and os.path.exists(os.path.join(run, "summary.json")):
            runs[int(m.group(1))] = run
    return runs


def stats(samples):
    """Mean, 95 % half-width and t per bin of an (n × 9) array."""
    n = len(samples)
    mean = samples.mean(axis=0)
    se = samples.std(axis=0, ddof=1) / math.sqrt(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(se > 0, mean / se, 0.0)
    return mean, student_t_quantile(0.975, n - 1) * se, se, t


def table(title, mean, half, t):
    rows = [f"{title}", "", "| bin | x − y | 95 % | t |", "|---|---|---|---|"]
    for b in range(BINS):
        rows.append(f"| {10 * b}–{10 * b + 10}° | {mean[b]:+.4f} | ±{half[b]:.4f} | {t[b]:+.1f} |")
    return rows


def analyse(study, mechanics):
    plain, mirrored = case_runs(study, mechanics, "false"), case_runs(study, mechanics, "true")
    seeds = sorted(set(plain) & set(mirrored))
    if len(seeds) < 2:
        raise ValueError(f"{study}: mechanics={mechanics} has {len(seeds)} seeds with both runs completed")
    da, dpair, x, y = [], [], [], []
    for s in seeds:
        a = axis_shares(last_vessel_frame(plain[s]))
        b = axis_shares(last_vessel_frame(mirrored[s]))
        da.append(a[0] - a[1])
        dpair.append(0.5 * ((a[0] - a[1]) + (b[0] - b[1])))
        x.append(a[0]), y.append(a[1])
    return seeds, np.array(da), np.array(dpair), np.array(x), np.array(y)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study")
    ap.add_argument("--mechanics", nargs="+", default=["none", "finite_strain"])
    ap.add_argument("--markdown")
    ap.add_argument("--png")
    args = ap.parse_args()
    lines, ok, results = [], True, {}
    for mech in args.mechanics:
        try:
            seeds, da, dpair, x, y = analyse(args.study, mech)
        except (ValueError, OSError) as e:
            print(f"symmetry_report: {e}", file=sys.stderr)
            return 2
        m1, h1, se1, t1 = stats(da)
        m2, h2, se2, t2 = stats(dpair)
        removed = 1 - (se2 ** 2).sum() / (se1 ** 2).sum()
        passed = pairs_pass(m2, h2, t2, len(seeds))
        ok &= passed
        results[mech] = (x.mean(axis=0), y.mean(axis=0), m1, h1, m2, h2)
        lines += [f"## mechanics.backend = {mech}: seeds {seeds[0]}–{seeds[-1]} ({len(seeds)} pairs)", ""]
        lines += table("Independent seeds (the realisations as they fall):", m1, h1, t1) + [""]
        lines += table("Mirror pairs (each seed with its x ↔ y mirror image):", m2, h2, t2) + [""]
        lines += [f"Pairing removes {100 * removed:.1f} % of the single-realisation variance. "
                  f"Mirror pairs: max |t| {np.abs(t2).max():.1f} (limit {t_limit(len(seeds)):.1f}), "
                  f"max |mean| + 95 % half-width {(np.abs(m2) + h2).max():.4f} (bound {BIAS_BOUND}): "
                  f"{'x and y equal within seed noise' if passed else 'NOT equal'}.", ""]
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)
    if args.png:
        plot(results, args.png)
    return 0 if ok else 1


def plot(results, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(results), figsize=(6 * len(results), 4), squeeze=False)
    centres = 10 * np.arange(BINS) + 5
    for ax, (mech, (x, y, m1, h1, m2, h2)) in zip(axes[0], results.items()):
        ax.errorbar(centres - 1, m1, yerr=h1, fmt="o", label="x − y, independent seeds")
        ax.errorbar(centres + 1, m2, yerr=h2, fmt="s", label="x − y, mirror pairs")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("angle to the axis (deg)")
        ax.set_ylabel("share of vessel length, x − y")
        ax.set_title(f"square gel, mechanics {mech} (95 % intervals)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    sys.exit(main())
