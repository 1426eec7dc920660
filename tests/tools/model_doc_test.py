#!/usr/bin/python3
"""docs/model.md covers every parameter the config accepts: each key angio-run --list-parameters
prints is named in model.md, in full (`growth.fragment_length`) or under a `prefix.*` mention
whose last component is named as well (`mechanics.fibres.*` … `quadrature_points`).

  model_doc_test.py angio_run=BUILD/bin/angio-run model=docs/model.md"""
import re
import subprocess
import sys
import unittest

ARGS = {}


class ModelDocCoversEveryParameter(unittest.TestCase):
    def test_every_key_is_named(self):
        listing = subprocess.run([ARGS["angio_run"], "--list-parameters"], capture_output=True, text=True,
                                 check=True).stdout
        keys = re.findall(r"^\| `([a-z_][a-z0-9_.]*)` \|", listing, re.M)
        self.assertGreater(len(keys), 40, "the parameter listing changed its format?")
        with open(ARGS["model"], encoding="utf-8") as f:
            text = f.read()
        named = set(re.findall(r"`([a-z_][a-z0-9_.]*)(?:[:=][^`]*)?`", text))
        wildcards = set(re.findall(r"`([a-z_][a-z0-9_.]*)\.\*`", text))
        missing = [k for k in keys if k not in named and not (
            any(k.startswith(w + ".") for w in wildcards) and k.rsplit(".", 1)[-1] in named)]
        self.assertEqual(missing, [], "docs/model.md does not name these parameters")


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
