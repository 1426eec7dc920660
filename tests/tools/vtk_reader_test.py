#!/usr/bin/python3
"""A run's ParaView output read by VTK's own XML readers (Debian's python3-vtk9), not by our
code: every frame of mesh.pvd and vessels.pvd opens, at the times the series lists (ending at
the run's end time), with the arrays docs/orchestrator.md promises (Cauchy stress symmetric); the strain equals
½(FᵀF − I) of the F beside it, the vessel radius is growth.vessel_radius, J > 0. Skipped with
the reason where python3-vtk9 is not installed.

  vtk_reader_test.py angio_run=BUILD/bin/angio-run configs=configs"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import numpy as np

try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError:  # the test says so instead of failing
    vtk = None

ARGS = {}
MESH_POINT = {"displacement": 3, "J": 1, "deformation_gradient": 9, "green_lagrange_strain": 9, "rho": 1,
              "fibril_direction": 3}
MESH_CELL = {"phi": 1, "J": 1, "active_stress_magnitude": 1, "cauchy_stress": 9}
VESSEL_CELL = {"vessel_id": 1, "age": 1, "angle_to_x_deg": 1, "radius": 1}


def series(path):
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), os.path.join(os.path.dirname(path), d.get("file"))) for d in root.iter("DataSet")]


def read(path, reader_class):
    reader = reader_class()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def run_small(angio_run, configs, run_dir, *sets):
    """configs/small.yaml run into run_dir with extra --set KEY=VALUE; its summary.json."""
    command = [angio_run, os.path.join(configs, "small.yaml"), "-q", "--set", f"run.output_dir={run_dir}"]
    for s in sets:
        command += ["--set", s]
    subprocess.run(command, check=True)
    with open(os.path.join(run_dir, "summary.json")) as f:
        return json.load(f)


def arrays(data):
    return {data.GetArray(i).GetName(): vtk_to_numpy(data.GetArray(i)) for i in range(data.GetNumberOfArrays())}


@unittest.skipIf(vtk is None, "python3-vtk9 is not installed (apt-get install python3-vtk9)")
class VtkReadsTheRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="angio-vtk-")
        cls.run_dir = os.path.join(cls.dir, "run")
        cls.summary = run_small(ARGS["angio_run"], ARGS["configs"], cls.run_dir, "growth.vessel_radius=4.5")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def test_mesh_series(self):
        frames = series(os.path.join(self.run_dir, "mesh.pvd"))
        self.assertEqual(len(frames), self.summary["frames"])
        times = [t for t, _ in frames]
        self.assertEqual(times, sorted(times))
        self.assertAlmostEqual(times[-1], self.summary["end_time"], places=12)
        for _, path in frames:
            grid = read(path, vtk.vtkXMLUnstructuredGridReader)
            self.assertGreater(grid.GetNumberOfCells(), 0, path)
            self.assertTrue(all(grid.GetCellType(i) == vtk.VTK_HEXAHEDRON for i in range(grid.GetNumberOfCells())))
            point, cell = arrays(grid.GetPointData()), arrays(grid.GetCellData())
            for name, components in MESH_POINT.items():
                self.assertIn(name, point, path)
                self.assertEqual(point[name].reshape(grid.GetNumberOfPoints(), -1).shape[1], components, name)
            for name, components in MESH_CELL.items():
                self.assertIn(name, cell, path)
            f = point["deformation_gradient"].reshape(-1, 3, 3)
            e = point["green_lagrange_strain"].reshape(-1, 3, 3)
            expected = 0.5 * (np.einsum("nki,nkj->nij", f, f) - np.eye(3))
            np.testing.assert_allclose(e, expected, atol=1e-12)
            self.assertTrue(np.all(point["J"] > 0) and np.all(cell["J"] > 0))
            sigma = cell["cauchy_stress"].reshape(-1, 3, 3)
            self.assertTrue(np.all(np.isfinite(sigma)), path)
            np.testing.assert_allclose(sigma, sigma.transpose(0, 2, 1), atol=1e-12 * np.abs(sigma).max() + 1e-300)
        # The gel is loaded from step 1 on: the last frame has stress (frame 0 is the no-load state).
        last = arrays(read(frames[-1][1], vtk.vtkXMLUnstructuredGridReader).GetCellData())
        self.assertGreater(np.abs(last["cauchy_stress"]).max(), 0)

    def test_vessel_series(self):
        frames = series(os.path.join(self.run_dir, "vessels.pvd"))
        self.assertEqual(len(frames), self.summary["frames"])
        last = read(frames[-1][1], vtk.vtkXMLPolyDataReader)
        self.assertEqual(last.GetNumberOfLines(), self.summary["counts"]["segments"])
        cell = arrays(last.GetCellData())
        for name in VESSEL_CELL:
            self.assertIn(name, cell)
        np.testing.assert_array_equal(cell["radius"], 4.5)
        self.assertTrue(np.all((cell["angle_to_x_deg"] >= 0) & (cell["angle_to_x_deg"] <= 90)))


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
