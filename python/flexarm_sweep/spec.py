"""A sweep spec (TOML) and the cases it stands for.

    system = "../target/ssp/khorrami-fig4-outer.ssp"   # relative to the spec file
    stop = 4.0                 # optional run options: start, stop, step, output_interval,
                               # coupling, tolerance, algorithm, isolate, call_timeout
                               # (as `flexarm run` takes them)
    batch_size = 8
    batch_timeout = 3600       # seconds a batch may take on a worker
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

Random samples are drawn per case index (one generator per sample, seeded from `seed` and the
index): a study with fewer samples is a prefix of one with more. docs/sweeps.md has every key.
"""

import ast
import itertools
import math
import pathlib
import posixpath
import tomllib
import zipfile
import xml.etree.ElementTree as ET

import numpy as np

from .runner import FLAG_OPTIONS

NUMBER_OPTIONS = ("start", "stop", "step", "output_interval", "tolerance", "call_timeout")
TEXT_OPTIONS = {"coupling": ("co-simulation", "continuous"), "algorithm": ("jacobi", "gauss-seidel")}
# The most cases a spec may stand for (a grid's `num`, random samples, their product): beyond,
# the study is refused before anything is expanded (found by fuzzing: `num = 1e11` asked numpy
# for 745 GiB). At ~0.05 s a case, a million is some 14 hours on one core.
MAX_CASES = 1_000_000
RUN_OPTIONS = NUMBER_OPTIONS + tuple(TEXT_OPTIONS) + FLAG_OPTIONS



class SpecError(ValueError):
    pass


def _number(where, v, integer=False, positive=False):
    """A TOML number (not a string, not a boolean), finite."""
    ok = isinstance(v, int) if integer else isinstance(v, (int, float))
    if isinstance(v, bool) or not ok or not math.isfinite(v) or (positive and v <= 0):
        kind = "a whole number" if integer else "a number"
        raise SpecError(f"{where} must be {kind}{' > 0' if positive else ''}, got {v!r}")
    return v


def _values(name, v):
    if isinstance(v, list):
        if not v or not all(isinstance(x, (int, float)) for x in v):
            raise SpecError(f"[grid] {name}: a list of numbers, or {{start, stop, num}}")
        return [float(x) for x in v]
    if isinstance(v, dict) and set(v) == {"start", "stop", "num"}:
        num = _number(f"[grid] {name}: num", v["num"], integer=True, positive=True)
        if num > MAX_CASES:
            raise SpecError(f"[grid] {name}: num = {num} is more than {MAX_CASES} cases")
        lo, hi = (_number(f"[grid] {name}: {k}", v[k]) for k in ("start", "stop"))
        return [float(x) for x in np.linspace(lo, hi, num)]
    raise SpecError(f"[grid] {name}: a list of numbers, or {{start, stop, num}}")


def _distribution(name, v):
    """A [random] variable's distribution, checked: ("uniform", low, high) or ("normal", mean, std)."""
    bad = SpecError(f"[random] {name}: {{uniform = [low, high]}} or {{normal = [mean, std]}}")
    if not (isinstance(v, dict) and len(v) == 1):
        raise bad
    (kind, args), = v.items()
    if not (isinstance(args, list) and len(args) == 2):
        raise bad
    a, b = (_number(f"[random] {name}", x) for x in args)
    if (kind == "uniform" and a <= b) or (kind == "normal" and b >= 0):
        return kind, a, b
    raise bad


def _draw(distribution, rng):
    kind, a, b = distribution
    return float(rng.uniform(a, b) if kind == "uniform" else rng.normal(a, b))


class SystemBase:
    """The values an .ssp gives its variables: SSD parameter bindings (inline or an .ssv of the
    archive), else FMU start values."""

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
                # Inline parameter sets, and those bound from an .ssv in the archive by source.
                sets = [comp]
                for b in comp.iter(f"{{{ns['ssd']}}}ParameterBinding"):
                    src = b.get("source")
                    if src:
                        try:
                            sets.append(ET.fromstring(z.read(posixpath.normpath(src))))
                        except KeyError:
                            raise SpecError(f"{ssp}: component {name}'s parameter set {src} is not in the archive")
                for pset in sets:
                    for p in pset.iter(f"{{{ns['ssv']}}}Parameter"):
                        for v in p:
                            if v.get("value") is not None and v.tag.endswith(("Real", "Integer")):
                                self.values[f"{name}.{p.get('name')}"] = float(v.get("value"))

    def __call__(self, name):
        if name not in self.values:
            raise SpecError(f"base('{name}'): the system gives no such variable a value")
        return self.values[name]


_OPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
        ast.Div: lambda a, b: a / b, ast.Pow: lambda a, b: a ** b}


MAX_EXPRESSION = 400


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
    # A long chain of operators nests as deep as it is long (found by fuzzing: 1,500 terms
    # exceeded Python's recursion limit); no physical expression comes near.
    if len(expr) > MAX_EXPRESSION:
        raise SpecError(f"'{expr[:40]}...': an expression of more than {MAX_EXPRESSION} characters")
    try:
        tree = ast.parse(expr, mode="eval")
    except SyntaxError as e:
        raise SpecError(f"'{expr}': {e.msg}") from None
    except (RecursionError, MemoryError):
        raise SpecError(f"'{expr[:40]}...': nested too deeply") from None
    try:
        return ev(tree)
    except RecursionError:
        raise SpecError(f"'{expr[:40]}...': nested too deeply") from None


class Spec:
    def __init__(self, path):
        self.path = pathlib.Path(path)
        try:
            doc = tomllib.loads(self.path.read_text())
        except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
            raise SpecError(f"{self.path}: {e}") from None
        known = {"system", "batch_size", "batch_timeout", "metrics", "grid", "random", "set", "title",
                 *RUN_OPTIONS}
        unknown = set(doc) - known
        if unknown:
            raise SpecError(f"{self.path}: unknown keys {sorted(unknown)}")
        if not isinstance(doc.get("system"), str):
            raise SpecError(f"{self.path}: no 'system' (the path of an .ssp archive)")
        self.system = (self.path.parent / doc["system"]).resolve()
        if self.system.suffix != ".ssp" or not self.system.is_file():
            raise SpecError(f"{self.path}: system {self.system} is not an existing .ssp archive "
                            "(workers receive the archive itself; `flexarm package` writes the scenarios')")
        self.title = str(doc.get("title", self.path.stem))
        self.batch_size = _number("batch_size", doc.get("batch_size", 8), integer=True, positive=True)
        self.batch_timeout = float(_number("batch_timeout", doc.get("batch_timeout", 3600), positive=True))
        metrics = doc.get("metrics")
        if not (isinstance(metrics, list) and metrics and all(isinstance(m, str) for m in metrics)):
            raise SpecError(f"{self.path}: metrics must be a list of strings, e.g. "
                            "[\"rms(arm.link[2].tip.deflection, after=1.5)\"]")
        self.metrics = [m.strip() for m in metrics]
        self.options = {}
        for k in NUMBER_OPTIONS:
            if k in doc:
                self.options[k] = float(_number(k, doc[k]))
        for k, allowed in TEXT_OPTIONS.items():
            if k in doc:
                if doc[k] not in allowed:
                    raise SpecError(f"{k} must be one of {', '.join(allowed)}, got {doc[k]!r}")
                self.options[k] = doc[k]
        for k in FLAG_OPTIONS:
            if k in doc:
                if not isinstance(doc[k], bool):
                    raise SpecError(f"{k} must be true or false, got {doc[k]!r}")
                self.options[k] = doc[k]
        if "call_timeout" in self.options and not self.options.get("isolate"):
            raise SpecError(f"{self.path}: call_timeout applies with isolate = true only")
        grid = doc.get("grid", {})
        rnd = doc.get("random", {})
        sets = doc.get("set", {})
        for name, table in (("grid", grid), ("random", rnd), ("set", sets)):
            if not isinstance(table, dict):
                raise SpecError(f"[{name}] must be a table")
        self.grid = {k: _values(k, v) for k, v in grid.items()}
        rnd = dict(rnd)
        self.seed = _number("[random] seed", rnd.pop("seed", 0), integer=True)
        self.samples = _number("[random] samples", rnd.pop("samples", 0), integer=True)
        self.random = {k: _distribution(k, v) for k, v in rnd.items()}
        if self.random and self.samples < 1:
            raise SpecError(f"{self.path}: [random] needs samples >= 1")
        count = math.prod(len(v) for v in self.grid.values()) * (max(self.samples, 1) if self.random else 1)
        if count > MAX_CASES:
            raise SpecError(f"{self.path}: {count} cases is more than {MAX_CASES}; split the study")
        for k, expr in sets.items():
            if not isinstance(expr, (str, int, float)) or isinstance(expr, bool):
                raise SpecError(f"[set] {k}: an expression (a string) or a number, got {expr!r}")
        self.set = {k.strip(): str(v) for k, v in sets.items()}
        if not self.grid and not self.random:
            raise SpecError(f"{self.path}: neither [grid] nor [random]: no cases")

    def cases(self):
        """Every case as (id, sweep variables, system values), in a fixed order: the grid's
        product (last variable fastest) for each random sample; sample s draws from its own
        generator (seed, s), so that fewer samples are a prefix of more."""
        base = SystemBase(self.system)
        grid_names = list(self.grid)
        grid_points = list(itertools.product(*self.grid.values())) if self.grid else [()]
        samples = range(self.samples) if self.random else [None]
        out = []
        for s in samples:
            if s is not None:
                rng = np.random.default_rng([self.seed, s])
                draws = {k: _draw(d, rng) for k, d in self.random.items()}
            for point in grid_points:
                variables = {k.strip(): v for k, v in zip(grid_names, point)}
                if s is not None:
                    variables.update(draws)
                values = {k: v for k, v in variables.items() if "." in k}
                for name, expr in self.set.items():
                    try:
                        values[name] = evaluate(expr, variables, base)
                    except ZeroDivisionError:
                        raise SpecError(f"[set] {name} = '{expr}': division by zero "
                                        f"(case {len(out)}, {variables})") from None
                    except OverflowError:
                        raise SpecError(f"[set] {name} = '{expr}': overflow (case {len(out)})") from None
                for k, v in values.items():
                    if not math.isfinite(v):
                        raise SpecError(f"[set] {k} is {v} in case {len(out)} ({variables})")
                out.append((f"c{len(out):06d}", variables, values))
        return out

    def batches(self):
        cases = self.cases()
        return [cases[i:i + self.batch_size] for i in range(0, len(cases), self.batch_size)]
