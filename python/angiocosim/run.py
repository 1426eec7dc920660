"""A run directory as Python data: stats.csv as numpy columns (or a pandas DataFrame), summary.json,
the resolved config and the frame series, for a finished, failed, interrupted or running run.

    from angiocosim import run
    r = run.load("runs/lac")               # or runs/lac.partial while it runs
    r.status                               # completed | failed | interrupted | running
    r.stats["time"], r.stats["eyy"]        # numpy arrays, one value per step
    r.units["time"], r.descriptions["eyy"] # from stats.csv-metadata.json (CSV on the Web)
    r.summary["probes"]["eyy"]        # summary.json (None while running)
    r.frames["mesh"]                       # [(time, absolute path of the .vtu), ...]
    r.dataframe()                          # stats as a pandas DataFrame (needs python3-pandas)
"""
import csv
import json
import os
import xml.etree.ElementTree as ET

import numpy as np


class Run:
    def __init__(self, path):
        self.path = path
        self.status, self.summary = "running", None
        summary = os.path.join(path, "summary.json")
        if os.path.exists(summary) and os.path.getsize(summary) > 0:
            with open(summary) as f:
                self.summary = json.load(f)
            self.status = self.summary.get("status", "unknown")
        self.stats = self._stats()
        self.frames = {kind: self._series(kind) for kind in ("mesh", "vessels")}
        config = os.path.join(path, "config.yaml")
        self.config_yaml = open(config).read() if os.path.exists(config) else ""
        # Units and meanings of stats.csv's columns, from its CSVW sidecar (written by angio-run).
        self.units, self.descriptions = {}, {}
        meta = os.path.join(path, "stats.csv-metadata.json")
        if os.path.exists(meta):
            with open(meta) as f:
                for column in json.load(f)["tableSchema"]["columns"]:
                    self.units[column["name"]] = column["unit"]
                    self.descriptions[column["name"]] = column["dc:description"]

    def _stats(self):
        path = os.path.join(self.path, "stats.csv")
        if not os.path.exists(path):
            return {}
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        if not rows:
            return {}
        header, body = rows[0], [r for r in rows[1:] if len(r) == len(rows[0])]  # a running run's last line may be partial
        return {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}

    def _series(self, kind):
        path = os.path.join(self.path, f"{kind}.pvd")
        if not os.path.exists(path):
            return []
        root = ET.parse(path).getroot()
        return [(float(d.get("timestep")), os.path.join(self.path, d.get("file"))) for d in root.iter("DataSet")]

    def dataframe(self):
        import pandas  # optional: only this method needs it
        return pandas.DataFrame(self.stats)


def load(path):
    """The run at path; a path without its .partial suffix finds the running (or killed) run too."""
    if not os.path.isdir(path) and os.path.isdir(path + ".partial"):
        path += ".partial"
    if not os.path.isdir(path):
        raise FileNotFoundError(f"{path}: no run directory")
    return Run(path)
