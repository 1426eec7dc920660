"""The study file: reading it with file:line:column errors, and expanding its design into cases.

A study is one base config, overrides for every case (`set`), cases, and seeds crossed with every
case. Cases come from a design, from an explicit list, or both:

  base: ../lac.yaml
  seeds: [1, 2, 3]                  # or {first: 1, count: 3}
  metrics: [probes.eyy, probes.ezz]
  set: {mechanics.backend_properties.threads: 1}
  parameters: {b: mechanics.active_stress.decay, mesh: domain.divisions}   # short names
  design:
    one_at_a_time: {vary: [b], fractions: [-0.5, -0.25, 0.25, 0.5]}       # the paper's design
    # or: factorial: {b: [0.003, 0.004], mesh: [[14, 4, 2], [28, 7, 4]]}
  cases:
    - {name: coarse, set: {domain.divisions: [14, 4, 2]}}
  reference: baseline               # the case Δ and sensitivities are against
  keep: all | compress | summary    # bulk outputs of a finished run (trace.pb, frames)
  resources: {runtime: 60, mem_mb: 2000, threads: 1}   # per run job: minutes, MB, cores

one_at_a_time needs each parameter's base value, which only the resolved base config knows, so
it is expanded in two steps: `load_study` checks the syntax, `expand_cases` (given the resolved
base config) makes the cases.
"""
import itertools
import os

import yaml

STUDY_KEYS = {"base", "seeds", "metrics", "reference", "set", "cases", "parameters", "design", "keep",
              "resources"}
CASE_KEYS = {"name", "set"}
DESIGN_KEYS = {"one_at_a_time", "factorial"}
OAT_KEYS = {"vary", "fractions", "metrics"}
KEEP_CHOICES = ("all", "compress", "summary")
RESOURCE_KEYS = {"runtime", "mem_mb", "threads"}   # what each run job asks of the scheduler
BASELINE = "baseline"


class StudyError(Exception):
    pass


def located(node, path, message):
    mark = node.start_mark
    return StudyError(f"{path}:{mark.line + 1}:{mark.column + 1}: {message}")


def plain(node):
    """A composed YAML node as Python data (SafeLoader's types)."""
    if isinstance(node, yaml.MappingNode):
        return {k.value: plain(v) for k, v in node.value}
    if isinstance(node, yaml.SequenceNode):
        return [plain(v) for v in node.value]
    return yaml.SafeLoader("").construct_object(node, deep=True)


def mapping(node, path, what, allowed=None):
    if not isinstance(node, yaml.MappingNode):
        raise located(node, path, f"{what} must be a map")
    items = {}
    for k, v in node.value:
        if allowed is not None and k.value not in allowed:
            raise located(k, path, f"{what}: unknown key '{k.value}' (allowed: {', '.join(sorted(allowed))})")
        if k.value in items:
            raise located(k, path, f"{what}: '{k.value}' appears twice")
        items[k.value] = v
    return items


def overrides(node, path, what):
    if node is None:
        return {}
    return {k: plain(v) for k, v in mapping(node, path, f"{what} (a map of key.path: value)").items()}


def folder_name(name, node, path):
    if not name or "/" in name or name.startswith(".") or any(c in name for c in "\0\n\t"):
        raise located(node, path, f"case name '{name}' must be a plain folder name")
    return name


def read_seeds(node, path):
    value = plain(node)
    if isinstance(value, dict):
        mapping(node, path, "seeds", {"first", "count"})
        first, count = value.get("first", 1), value.get("count")
        if not (isinstance(first, int) and first >= 0 and isinstance(count, int) and count > 0):
            raise located(node, path, "seeds: {first: integer >= 0, count: integer > 0}")
        return list(range(first, first + count))
    if not (isinstance(value, list) and value and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0
                                                      for s in value)):
        raise located(node, path, "seeds must be a non-empty list of integers >= 0, or {first: F, count: N}")
    if len(set(value)) != len(value):
        raise located(node, path, "seeds must not repeat")
    return value


def read_design(node, path, names):
    """The design section, checked; values stay as written (expanded later)."""
    design = mapping(node, path, "design", DESIGN_KEYS)
    if len(design) != 1:
        raise located(node, path, "design holds one of one_at_a_time, factorial")
    kind, body = next(iter(design.items()))
    if kind == "one_at_a_time":
        fields = mapping(body, path, "one_at_a_time", OAT_KEYS)
        for key in ("vary", "fractions"):
            if key not in fields:
                raise located(body, path, f"one_at_a_time: missing '{key}'")
        vary = plain(fields["vary"])
        if not (isinstance(vary, list) and vary and all(isinstance(v, str) for v in vary)):
            raise located(fields["vary"], path, "vary must be a list of parameter names or key paths")
        fractions = plain(fields["fractions"])
        if not (isinstance(fractions, list) and fractions and
                all(isinstance(f, (int, float)) and not isinstance(f, bool) and f != 0 and f > -1 for f in fractions)):
            raise located(fields["fractions"], path, "fractions must be a list of numbers in (-1, 0) or > 0, "
                                                      "e.g. [-0.5, -0.25, 0.25, 0.5]")
        metrics = plain(fields["metrics"]) if "metrics" in fields else None
        if metrics is not None and not (isinstance(metrics, list) and all(isinstance(m, str) for m in metrics)):
            raise located(fields["metrics"], path, "metrics must be a list of summary.json paths")
        return {"kind": kind, "vary": [(v, names.get(v, v)) for v in vary], "fractions": fractions,
                "metrics": metrics, "node": body}
    dims = []
    for label, values in mapping(body, path, "factorial").items():
        v = plain(values)
        if not (isinstance(v, list) and v):
            raise located(values, path, f"factorial: {label} needs a non-empty list of values")
        dims.append((label, names.get(label, label), v))
    if not dims:
        raise located(body, path, "factorial needs at least one dimension")
    return {"kind": kind, "dims": dims, "node": body}


def load_study(path):
    """The study file, checked, with every error naming its file, line and column."""
    try:
        with open(path) as f:
            root = yaml.compose(f, Loader=yaml.SafeLoader)
    except OSError as e:
        raise StudyError(f"{path}: {e.strerror}")
    except yaml.YAMLError as e:
        raise StudyError(f"{path}: {e}")
    if root is None:
        raise StudyError(f"{path}: empty study file")
    top = mapping(root, path, "the study", STUDY_KEYS)
    for key in ("base", "seeds", "metrics"):
        if key not in top:
            raise located(root, path, f"missing '{key}'")
    if "cases" not in top and "design" not in top:
        raise located(root, path, "a study needs 'cases', 'design' or both")
    here = os.path.dirname(os.path.abspath(path))
    base = plain(top["base"])
    if not isinstance(base, str):
        raise located(top["base"], path, "base must be the path of a run config")
    base = os.path.normpath(os.path.join(here, base))
    if not os.path.isfile(base):
        raise located(top["base"], path, f"base config {base} does not exist")
    metrics = plain(top["metrics"])
    if not (isinstance(metrics, list) and metrics and all(isinstance(m, str) for m in metrics)):
        raise located(top["metrics"], path, "metrics must be a non-empty list of summary.json paths")
    names = {}
    if "parameters" in top:
        for label, key in overrides(top["parameters"], path, "parameters").items():
            if not isinstance(key, str) or "." not in key:
                raise located(top["parameters"], path, f"parameters: {label} must name a config key path")
            names[label] = key
    study = {"name": os.path.splitext(os.path.basename(path))[0], "path": os.path.abspath(path), "base": base,
             "seeds": read_seeds(top["seeds"], path), "metrics": metrics, "names": names,
             "common": overrides(top.get("set"), path, "set"), "design": None, "cases": [],
             "keep": "all", "resources": {}}
    if "design" in top:
        study["design"] = read_design(top["design"], path, names)
    for node in (top["cases"].value if "cases" in top and isinstance(top["cases"], yaml.SequenceNode) else []):
        case = mapping(node, path, "a case", CASE_KEYS)
        if "name" not in case:
            raise located(node, path, "a case needs a name")
        name = folder_name(str(plain(case["name"])), case["name"], path)
        study["cases"].append({"name": name, "set": overrides(case.get("set"), path, f"case {name}: set"),
                               "node": case["name"]})
    if "cases" in top and not isinstance(top["cases"], yaml.SequenceNode):
        raise located(top["cases"], path, "cases must be a list")
    if "keep" in top:
        keep = plain(top["keep"])
        if keep not in KEEP_CHOICES:
            raise located(top["keep"], path, f"keep must be one of {', '.join(KEEP_CHOICES)}")
        study["keep"] = keep
    if "resources" in top:
        for key, node in mapping(top["resources"], path, "resources", RESOURCE_KEYS).items():
            value = plain(node)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
                raise located(node, path, f"resources: {key} must be an integer >= 0")
            study["resources"][key] = value
    study["reference_node"] = top.get("reference")
    study["reference"] = str(plain(top["reference"])) if "reference" in top else None
    return study


def lookup(tree, dotted):
    value = tree
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def value_label(value):
    """A case-name fragment: 0.003, 14x4x2, true."""
    if isinstance(value, list):
        return "x".join(value_label(v) for v in value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def percent_label(fraction):
    return f"{fraction * 100:+g}%"


def expand_cases(study, resolved_base):
    """Every case of the study as {name, set, meta}: the design's cases first, then the listed ones.
    resolved_base is the resolved base config (with the common overrides) as data."""
    cases = []
    design = study["design"]
    path = study["path"]
    if design and design["kind"] == "one_at_a_time":
        cases.append({"name": BASELINE, "set": dict(study["common"]), "meta": {"design": "baseline"}})
        for label, key in design["vary"]:
            base_value = lookup(resolved_base, key)
            if base_value is None:
                raise located(design["node"], path, f"one_at_a_time: '{label}' is not a config key "
                              f"(name it under 'parameters:' or give the key path, e.g. mechanics.active_stress.decay)")
            if not isinstance(base_value, (int, float)) or isinstance(base_value, bool):
                raise located(design["node"], path, f"one_at_a_time: {key} = {base_value!r} is not a number")
            for f in design["fractions"]:
                # 12 significant digits: 4.65e-12 in the config, not 4.6500000000000006e-12.
                value = float(f"{base_value * (1 + f):.12g}")
                if isinstance(base_value, int) and value.is_integer():
                    value = int(value)
                cases.append({"name": f"{label}{percent_label(f)}", "set": {**study["common"], key: value},
                              "meta": {"design": "one_at_a_time", "parameter": label, "key": key,
                                       "fraction": f, "value": value, "base_value": base_value}})
    elif design:
        dims = design["dims"]
        for combo in itertools.product(*[values for _, _, values in dims]):
            name = ",".join(f"{label}={value_label(v)}" for (label, _, _), v in zip(dims, combo))
            cases.append({"name": name, "set": {**study["common"], **{key: v for (_, key, _), v in zip(dims, combo)}},
                          "meta": {"design": "factorial",
                                   "values": {label: v for (label, _, _), v in zip(dims, combo)},
                                   "keys": {label: key for label, key, _ in dims}}})
    for case in study["cases"]:
        if any(c["name"] == case["name"] for c in cases):
            raise located(case["node"], path, f"case '{case['name']}' appears twice")
        cases.append({"name": case["name"], "set": {**study["common"], **case["set"]}, "meta": {"design": "listed"}})
    reference = study["reference"]
    if reference is None and design and design["kind"] == "one_at_a_time":
        reference = BASELINE
    if reference is not None and reference not in [c["name"] for c in cases]:
        raise located(study["reference_node"], path, f"reference '{reference}' is not one of the cases")
    return cases, reference
