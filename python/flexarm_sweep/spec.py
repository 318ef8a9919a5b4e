"""A sweep spec (TOML) and the cases it stands for.

    system = "../target/ssp/khorrami-fig4-outer.ssp"   # relative to the spec file
    stop = 4.0                 # optional run options: start, stop, step, output_interval
    batch_size = 8
    metrics = ["rms(arm.link[2].tip.deflection, after=1.5)"]

    [grid]                     # the cartesian product of these values ...
    payload_fraction = { start = 0.0, stop = 0.3, num = 7 }
    gain_scale = [0.0, 0.5, 1.0, 1.5, 2.0]

    [random]                   # ... and/or seeded random samples
    seed = 1
    samples = 100
    f_ei = { uniform = [0.9, 1.1] }
    f_m = { normal = [1.0, 0.05] }

    [set]                      # the system's values per case, from the variables above
    "arm.payload.mass" = "payload_fraction * base('arm.link[2].massPerLength') * base('arm.link[2].length')"
    "outer.joint[1].gain" = "gain_scale * base('outer.joint[1].gain')"

A variable of [grid] or [random] whose name is `component.variable` is set as it is. In [set]
expressions: numbers, the variables, + - * / **, parentheses, and `base('c.v')`, the value
the system itself gives `c.v` (its SSD parameter binding, else the FMU's start value).
"""

import ast
import itertools
import math
import pathlib
import tomllib
import zipfile
import xml.etree.ElementTree as ET

import numpy as np

RUN_OPTIONS = ("start", "stop", "step", "output_interval")


class SpecError(ValueError):
    pass


def _values(name, v):
    if isinstance(v, list):
        if not v or not all(isinstance(x, (int, float)) for x in v):
            raise SpecError(f"[grid] {name}: a list of numbers, or {{start, stop, num}}")
        return [float(x) for x in v]
    if isinstance(v, dict) and set(v) == {"start", "stop", "num"}:
        if int(v["num"]) < 1:
            raise SpecError(f"[grid] {name}: num must be >= 1")
        return [float(x) for x in np.linspace(v["start"], v["stop"], int(v["num"]))]
    raise SpecError(f"[grid] {name}: a list of numbers, or {{start, stop, num}}")


def _draw(name, v, rng, n):
    if isinstance(v, dict) and len(v) == 1:
        (kind, args), = v.items()
        if kind == "uniform" and len(args) == 2 and args[0] <= args[1]:
            return rng.uniform(args[0], args[1], n)
        if kind == "normal" and len(args) == 2 and args[1] >= 0:
            return rng.normal(args[0], args[1], n)
    raise SpecError(f"[random] {name}: {{uniform = [low, high]}} or {{normal = [mean, std]}}")


class SystemBase:
    """The values an .ssp gives its variables: SSD parameter bindings, else FMU start values."""

    def __init__(self, ssp):
        self.values = {}
        with zipfile.ZipFile(ssp) as z:
            root = ET.fromstring(z.read("SystemStructure.ssd"))
            ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
                  "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
            for comp in root.iter(f"{{{ns['ssd']}}}Component"):
                name, source = comp.get("name"), comp.get("source")
                try:
                    with zipfile.ZipFile(z.open(source)) as fmu:
                        md = ET.fromstring(fmu.read("modelDescription.xml"))
                    for sv in md.iter("ScalarVariable"):
                        start = sv[0].get("start")
                        if start is not None and sv[0].tag in ("Real", "Integer"):
                            self.values[f"{name}.{sv.get('name')}"] = float(start)
                except (KeyError, zipfile.BadZipFile):
                    pass  # an FMU outside the archive: its start values are unknown here
                for p in comp.iter(f"{{{ns['ssv']}}}Parameter"):
                    for v in p:
                        if v.get("value") is not None and v.tag.endswith(("Real", "Integer")):
                            self.values[f"{name}.{p.get('name')}"] = float(v.get("value"))

    def __call__(self, name):
        if name not in self.values:
            raise SpecError(f"base('{name}'): the system gives no such variable a value")
        return self.values[name]


_OPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
        ast.Div: lambda a, b: a / b, ast.Pow: lambda a, b: a ** b}


def evaluate(expr, variables, base):
    """Evaluates a [set] expression: arithmetic on numbers, variables and base('...')."""
    def ev(n):
        if isinstance(n, ast.Expression):
            return ev(n.body)
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)):
            return float(n.value)
        if isinstance(n, ast.Name):
            if n.id not in variables:
                raise SpecError(f"'{expr}': unknown variable '{n.id}'")
            return variables[n.id]
        if isinstance(n, ast.BinOp) and type(n.op) in _OPS:
            return _OPS[type(n.op)](ev(n.left), ev(n.right))
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, (ast.USub, ast.UAdd)):
            return -ev(n.operand) if isinstance(n.op, ast.USub) else ev(n.operand)
        if (isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "base"
                and len(n.args) == 1 and isinstance(n.args[0], ast.Constant) and not n.keywords):
            return base(n.args[0].value)
        raise SpecError(f"'{expr}': only numbers, variables, + - * / ** and base('c.v') are allowed")
    try:
        tree = ast.parse(expr, mode="eval")
    except SyntaxError as e:
        raise SpecError(f"'{expr}': {e.msg}") from None
    return ev(tree)


class Spec:
    def __init__(self, path):
        self.path = pathlib.Path(path)
        try:
            doc = tomllib.loads(self.path.read_text())
        except (OSError, tomllib.TOMLDecodeError) as e:
            raise SpecError(f"{self.path}: {e}") from None
        known = {"system", "batch_size", "metrics", "grid", "random", "set", "title", *RUN_OPTIONS}
        unknown = set(doc) - known
        if unknown:
            raise SpecError(f"{self.path}: unknown keys {sorted(unknown)}")
        if "system" not in doc:
            raise SpecError(f"{self.path}: no 'system'")
        self.system = (self.path.parent / doc["system"]).resolve()
        if self.system.suffix != ".ssp" or not self.system.exists():
            raise SpecError(f"{self.path}: system {self.system} is not an existing .ssp archive "
                            "(workers receive the archive itself; run `flexarm package` for the scenarios')")
        self.title = doc.get("title", self.path.stem)
        self.batch_size = int(doc.get("batch_size", 8))
        if self.batch_size < 1:
            raise SpecError(f"{self.path}: batch_size must be >= 1")
        self.metrics = list(doc.get("metrics", []))
        if not self.metrics:
            raise SpecError(f"{self.path}: no metrics")
        self.options = {k: float(doc[k]) for k in RUN_OPTIONS if k in doc}
        self.grid = {k: _values(k, v) for k, v in doc.get("grid", {}).items()}
        rnd = dict(doc.get("random", {}))
        self.seed = int(rnd.pop("seed", 0))
        self.samples = int(rnd.pop("samples", 0))
        self.random = rnd
        if self.random and self.samples < 1:
            raise SpecError(f"{self.path}: [random] needs samples >= 1")
        self.set = dict(doc.get("set", {}))
        if not self.grid and not self.random:
            raise SpecError(f"{self.path}: neither [grid] nor [random]: no cases")

    def cases(self):
        """Every case as (id, sweep variables, system values), in a fixed order: the grid's
        product (last variable fastest) for each random sample."""
        base = SystemBase(self.system)
        rng = np.random.default_rng(self.seed)
        draws = {k: _draw(k, v, rng, self.samples) for k, v in self.random.items()}
        grid_names = list(self.grid)
        grid_points = list(itertools.product(*self.grid.values())) if self.grid else [()]
        samples = range(self.samples) if self.random else [None]
        out = []
        for s in samples:
            for point in grid_points:
                variables = dict(zip(grid_names, point))
                if s is not None:
                    variables.update({k: float(v[s]) for k, v in draws.items()})
                values = {k: v for k, v in variables.items() if "." in k}
                for name, expr in self.set.items():
                    values[name] = evaluate(str(expr), variables, base)
                for k, v in values.items():
                    if not math.isfinite(v):
                        raise SpecError(f"case {len(out)}: {k} = {v}")
                out.append((f"c{len(out):06d}", variables, values))
        return out

    def batches(self):
        cases = self.cases()
        return [cases[i:i + self.batch_size] for i in range(0, len(cases), self.batch_size)]
