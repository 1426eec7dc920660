#!/usr/bin/python3
"""The built-in box and the same box read from a mesh file are the same run: configs/small.yaml
with its box written by tools/box_mesh.py as FEBio 4.0, FEBio 2.5 and gmsh 4.1 files and read
back with `domain: {mesh: FILE}` gives trace payloads identical to the built-in box's (angio-trace
diff), the same run id and the same stats. Where Debian's gmsh is installed, the .msh file gmsh
itself re-saves is read too.

  mesh_import_test.py angio_run=BUILD/bin/angio-run angio_trace=BUILD/bin/angio-trace configs=configs box_mesh=tools/box_mesh.py"""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

import yaml

ARGS = {}


class SameRunFromAMeshFile(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="angio-mesh-import-")
        with open(os.path.join(ARGS["configs"], "small.yaml")) as f:
            cls.small = yaml.safe_load(f)
        cls.reference = cls.run_config("builtin", cls.small)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    @classmethod
    def run_config(cls, name, config):
        config = json.loads(json.dumps(config))
        config["run"]["output_dir"] = os.path.join(cls.dir, "run_" + name)
        path = os.path.join(cls.dir, name + ".yaml")
        with open(path, "w") as f:
            yaml.safe_dump(config, f)
        subprocess.run([ARGS["angio_run"], path, "-q"], check=True)
        return config["run"]["output_dir"]

    def write_box(self, name, *extra):
        domain = self.small["domain"]
        path = os.path.join(self.dir, name)
        subprocess.run(["/usr/bin/python3", ARGS["box_mesh"], "--size", *map(str, domain["size"]),
                        "--divisions", *map(str, domain["divisions"]), "--out", path, *extra], check=True)
        return path

    def check_same_run(self, name, mesh):
        config = json.loads(json.dumps(self.small))
        config["domain"] = {"mesh": mesh, "boundary": self.small["domain"]["boundary"]}
        run = self.run_config(name, config)
        diff = subprocess.run([ARGS["angio_trace"], "diff", os.path.join(self.reference, "trace.pb"),
                               os.path.join(run, "trace.pb")], capture_output=True, text=True)
        self.assertEqual(diff.returncode, 0, diff.stdout + diff.stderr)
        self.assertIn("identical payloads", diff.stdout)
        summaries = []
        for d in (self.reference, run):
            with open(os.path.join(d, "summary.json")) as f:
                summaries.append(json.load(f))
        self.assertEqual(summaries[0]["run_id"], summaries[1]["run_id"])
        self.assertEqual(summaries[0]["probes"], summaries[1]["probes"])

    def test_febio_4(self):
        self.check_same_run("feb4", self.write_box("box4.feb"))

    def test_febio_2_5(self):
        self.check_same_run("feb25", self.write_box("box25.feb", "--feb-version", "2.5"))

    def test_gmsh(self):
        self.check_same_run("msh", self.write_box("box.msh"))

    @unittest.skipIf(shutil.which("gmsh") is None, "gmsh not installed (apt-get install gmsh)")
    def test_gmsh_resaved_by_gmsh(self):
        ours = self.write_box("ours.msh")
        resaved = os.path.join(self.dir, "resaved.msh")
        subprocess.run(["gmsh", ours, "-0", "-format", "msh41", "-o", resaved], check=True, capture_output=True)
        self.check_same_run("resaved", resaved)


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
