"""Every paper scenario's FMUs, FMI 2.0 and 3.0, in a strict importer: the C importer of
tests/c, which ends a run at the first status that is not OK, as OMSimulator's Co-Simulation
stepping does (issue 40). Each scenario must run to its stop time there, equal to our master's
Jacobi run of the same .ssd, and the plant's validity warnings must still reach the user: the
importer prints what the FMU logs with status Warning, and it must be what our master prints.
The opt-in `validity.warningStatus` must make the step return fmi2Warning / fmi3Warning where
the log says the tip passed its range (docs/fmus.md, "Range of validity")."""

import pathlib
import re
import subprocess
import xml.etree.ElementTree as ET

import pytest

from conftest import FMU_DIR, IMPORTER, PLANTS, ROOT, Unpacked, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
SCENARIOS = sorted((ROOT / "scenarios").glob("*.ssd"))
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
# The importer's commands for the SSP parameter types.
SETTERS = {"Real": "set", "Integer": "seti", "Boolean": "setb"}


@pytest.fixture(scope="module")
def importer(tmp_path_factory):
    exe = tmp_path_factory.mktemp("importer") / "importer"
    subprocess.run(["gcc", "-O2", "-Wall", "-Werror", "-o", exe, IMPORTER, "-ldl", "-lm"], check=True)
    return exe


class Scenario:
    """What the importer needs from a scenario's .ssd: components (FMU stem, parameters),
    connections, and the experiment (with the communication step of our master's annotation)."""

    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.name = root.get("name")
        self.components = {}
        for c in root.iter(f"{SSD}Component"):
            params = [(p.get("name"), t.tag.removeprefix(SSV), t.get("value"))
                      for p in c.iter(f"{SSV}Parameter") for t in p]
            self.components[c.get("name")] = (pathlib.Path(c.get("source")).stem, params)
        self.connections = [(c.get("startElement"), c.get("startConnector"), c.get("endElement"),
                             c.get("endConnector")) for c in root.iter(f"{SSD}Connection")]
        x = root.find(f"{SSD}DefaultExperiment")
        self.start, self.stop = float(x.get("startTime")), float(x.get("stopTime"))
        master = next(e for e in x.iter() if e.tag.endswith("Master"))
        self.step, self.interval = float(master.get("stepSize")), float(master.get("outputInterval"))
        self.plant = next(n for n, (stem, _) in self.components.items() if stem in PLANTS)

    def plan(self, tmp_path, fmi, extra=lambda fmus: []):
        """The importer's plan: every FMU, its parameters, the links, the plant's joint angles
        recorded at the output interval. `extra(fmus)`: more lines before `init`."""
        fmus = {n: Unpacked(stem, tmp_path / f"fmi{fmi}", fmi) for n, (stem, _) in self.components.items()}
        lines = [f.fmu_line(n, "linux64") for n, f in fmus.items()]
        for n, (_, params) in self.components.items():
            for name, ty, value in params:
                value = {"true": "1", "false": "0"}.get(value, value)
                lines.append(f"{SETTERS[ty]} {n} {fmus[n].vr[name]} {value}")
        lines += extra(fmus)
        lines += [f"link {a} {fmus[a].vr[x]} {b} {fmus[b].vr[y]}" for a, x, b, y in self.connections]
        lines.append("init")
        lines += [f"record {self.plant} {fmus[self.plant].vr[f'joint[{i}].angle']}" for i in (1, 2)]
        assert self.start == 0.0, "the importer starts at 0"
        steps, every = round((self.stop - self.start) / self.step), round(self.interval / self.step)
        lines.append(f"run {self.step!r} {steps} {every}")
        plan = tmp_path / f"plan-{fmi}.txt"
        plan.write_text("\n".join(lines) + "\n")
        return plan


def warnings(stderr, prefix):
    """The messages of `prefix` NAME: ... lines, by instance."""
    found = {}
    for name, text in re.findall(rf"^{prefix} (\S+): (.*)$", stderr, re.M):
        found.setdefault(name, []).append(text)
    return found


def our_master(scenario_path, tmp_path, fmi, plant):
    """Our master's Jacobi run of the scenario (its FMI 3.0 FMUs for `fmi=3`): rows by time and
    the warnings it printed."""
    ssd = scenario_path
    if fmi == 3:
        text = scenario_path.read_text().replace('source="../target/fmus/', f'source="{FMU_DIR}/fmi3/')
        ssd = tmp_path / scenario_path.name
        ssd.write_text(text)
    out = tmp_path / f"master-{fmi}.csv"
    r = run([FLEXARM, "run", ssd, "--algorithm", "jacobi", "-q", "-o", out,
             "--output", f"{plant}.joint[1].angle", "--output", f"{plant}.joint[2].angle"])
    assert r.returncode == 0, r.stderr
    rows = {}
    for line in out.read_text().splitlines()[1:]:
        t, *v = (float(x) for x in line.split(","))
        rows[round(t, 9)] = v
    return rows, warnings(r.stderr, "flexarm: warning from")


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_every_scenario_runs_to_its_end_in_a_strict_importer(importer, tmp_path, path, fmi):
    s = Scenario(path)
    plan = s.plan(tmp_path, fmi)
    r = subprocess.run([importer, plan], capture_output=True, text=True, timeout=1200)
    assert r.returncode == 0, f"the strict importer stopped: {r.stderr[-3000:]}"
    rows = [[float(x) for x in line.split(",")] for line in r.stdout.splitlines()]
    assert rows and abs(rows[-1][0] - s.stop) < 1e-9, f"ended at {rows[-1][0] if rows else None}, not {s.stop}"
    ours, ours_warned = our_master(path, tmp_path, fmi, s.plant)
    worst = max(max(abs(a - b) for a, b in zip(v, ours[round(t, 9)])) for t, *v in rows)
    print(f"{path.stem} FMI {fmi}: {len(rows)} rows to t = {rows[-1][0]}, max |joint angle - ours| = {worst:.3g} rad")
    # The same FMUs and the same calls: equal up to the rounding of the step times.
    assert worst < 1e-9
    # The warnings the plant logged reach the user in both, the same ones.
    theirs = warnings(r.stderr, "importer: warning from")
    assert theirs == ours_warned
    if s.name.startswith("khorrami"):
        # The 1 m forearm deflects 14-32 % of its length in these (docs/fmus.md): past the 10 %.
        assert theirs.get(s.plant), "no validity warning shown"


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_warning_status_is_returned_when_asked_for(importer, tmp_path, fmi):
    path = ROOT / "scenarios" / "khorrami-fig3-pd.ssd"
    s = Scenario(path)
    plan = s.plan(tmp_path, fmi, extra=lambda f: [f"setb {s.plant} {f[s.plant].vr['validity.warningStatus']} 1"])
    r = subprocess.run([importer, plan], capture_output=True, text=True, timeout=1200)
    assert r.returncode == 3, r.stderr[-2000:]
    stopped = re.search(r"doStep of (\S+) at t = (\S+) returned 1$", r.stderr, re.M)
    assert stopped and stopped.group(1) == s.plant, r.stderr[-2000:]
    logged = re.findall(r"^importer: warning from \S+: \S+: at t = (\S+):", r.stderr, re.M)
    assert len(logged) == 1, r.stderr[-2000:]
    # The step that returned fmi2Warning is the one the warning was logged in.
    t_step, t_warn = float(stopped.group(2)), float(logged[0])
    assert t_step <= t_warn <= t_step + s.step + 1e-12
