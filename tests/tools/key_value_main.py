"""The shared entry point of the tool tests: KEY=VALUE arguments into a dict, the rest to unittest."""
import sys
import unittest


def run(args):
    for a in sys.argv[1:]:
        if "=" in a:
            k, v = a.split("=", 1)
            args[k] = v
    unittest.main(module="__main__", argv=[sys.argv[0]] + [a for a in sys.argv[1:] if "=" not in a])
