"""The arm's joint end stops, as users meet them: the packaged DeLucaSicilianoArm.fmu with a
stop on joint 2 and a constant torque driving the joint into it, in FMPy (Co-Simulation, the
plant locating the impacts inside its steps, and Model Exchange, CVode locating them through
the event indicators) and in our master under both couplings. Every run must bounce, never
pass the stop, come to rest on it, and agree with the others."""

import csv
import re
import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv

from conftest import ROOT, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
ARM = ROOT / "target" / "fmus" / "DeLucaSicilianoArm.fmu"
UPPER, TORQUE, STOP = 0.3, 0.02, 3.0
STARTS = {"joint[2].limit.enabled": True, "joint[2].limit.upper": UPPER,
          "joint[2].limit.restitution": 0.6, "joint[2].torque": TORQUE}
OUT = ["joint[2].angle", "joint[2].rate"]


def on_grid(res, t):
    """A result on the time grid `t` (rows at events, two at one time, are dropped)."""
    keep = np.concatenate([np.diff(res["time"]) > 0, [True]])
    return np.interp(t, res["time"][keep], res["joint[2].angle"][keep])


@pytest.fixture(scope="module")
def model_exchange():
    return simulate_fmu(ARM, fmi_type="ModelExchange", stop_time=STOP, start_values=STARTS,
                        output=OUT, output_interval=1e-3, solver="CVode", relative_tolerance=1e-10)


def check_run(res, past=1e-12):
    q, v = res["joint[2].angle"], res["joint[2].rate"]
    assert q.max() <= UPPER + past, f"{q.max() - UPPER} rad past the stop"
    first = np.argmax(q >= UPPER - 1e-9)
    assert first > 0 and v[first + 1:].min() < -0.01, "the joint bounces back from the stop"
    assert q[-1] == UPPER and v[-1] == 0.0, "it comes to rest on the stop"


def test_model_exchange_in_fmpy_bounces_and_rests(model_exchange):
    check_run(model_exchange, past=1e-13)


def test_co_simulation_in_fmpy_locates_the_impacts_inside_its_steps(model_exchange):
    t = np.arange(0, STOP + 5e-4, 1e-3)
    errors = {}
    for max_step in (1e-3, 1e-4):
        cs = simulate_fmu(ARM, fmi_type="CoSimulation", stop_time=STOP, output=OUT,
                          start_values=dict(STARTS, **{"solver.maxStep": max_step}),
                          output_interval=1e-3)
        check_run(cs)
        errors[max_step] = np.max(np.abs(cs["joint[2].angle"] - on_grid(model_exchange, t)))
    # RK4 converges to CVode's solution: 9e-7 rad at 1 ms, 2e-9 at 0.1 ms measured here.
    assert errors[1e-4] < 1e-8 and errors[1e-4] < errors[1e-3] / 50, errors


def test_off_by_default_and_the_indicators_are_constant_then():
    res = simulate_fmu(ARM, fmi_type="ModelExchange", stop_time=2.5, output_interval=1e-2,
                       start_values={"joint[2].torque": TORQUE},
                       output=OUT + ["joint[2].limit.upperEvent", "joint[1].limit.lowerEvent"])
    assert res["joint[2].angle"][-1] > UPPER, "no stop unless enabled"
    assert set(res["joint[2].limit.upperEvent"]) == {1.0}
    assert set(res["joint[1].limit.lowerEvent"]) == {1.0}


@pytest.mark.parametrize("coupling", ["co-simulation", "continuous"])
def test_our_master_agrees_under_both_couplings(tmp_path, model_exchange, coupling):
    ssd = tmp_path / "arm.ssd"
    ssd.write_text(f"""<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="t">
  <ssd:System name="t"><ssd:Elements>
    <ssd:Component name="arm" type="application/x-fmu-sharedlibrary" source="{ARM}"/>
  </ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>""")
    out = tmp_path / "out.csv"
    args = [FLEXARM, "run", ssd, "-q", "-o", out, "--stop", STOP, "--step", 1e-3,
            "--coupling", coupling, "--output", "arm.joint[2].angle", "--output", "arm.joint[2].rate"]
    for k, v in dict(STARTS, **{"solver.maxStep": 1e-4}).items():
        args += ["--set", f"arm.{k}={str(v).lower() if isinstance(v, bool) else v}"]
    if coupling == "continuous":
        args += ["--tolerance", 1e-10]
    r = run(args)
    assert r.returncode == 0, r.stderr
    res = read_csv(out)
    res = {"time": res["time"], "joint[2].angle": res["arm.joint[2].angle"],
           "joint[2].rate": res["arm.joint[2].rate"]}
    check_run(res)
    t = np.arange(0, STOP + 5e-4, 1e-3)
    err = np.max(np.abs(on_grid(res, t) - on_grid(model_exchange, t)))
    assert err < 1e-6, f"{coupling}: {err} rad from FMPy's Model Exchange"


def test_the_validity_guard_warns_beyond_a_tenth_of_the_length_and_not_in_de_lucas_scenarios(tmp_path):
    """The plant warns (fmi2Warning, logged) when a tip deflection passes 10 % of its link's
    length: De Luca's joint 1 through 90 deg in 2 s (PD) reaches 21 % on link 1, the paper's
    8 s manoeuvres stay below 3 %."""
    fig5 = ROOT / "scenarios" / "deluca-fig5.ssd"
    fast = run([FLEXARM, "run", fig5, "-q", "-o", tmp_path / "fast.csv", "--set", "reference.joint[1].end=1.5707963",
                "--set", "reference.travelTime=2"])
    assert fast.returncode == 0, fast.stderr
    warnings = [l for l in fast.stderr.splitlines() if l.startswith("flexarm: warning from arm")]
    assert warnings and "the tip of link 1 deflects" in warnings[0] and "of its length" in warnings[0], fast.stderr
    crossings = [w for w in warnings if "deflects" in w]
    ends = [w for w in warnings if "its peak:" in w]
    assert len(crossings) + len(ends) == len(warnings)
    assert len(crossings) <= 3, "at most once per simulated second"
    # Each excursion ends with its peak: the largest is the run's largest deflection of the tip.
    peaks = [abs(float(re.search(r"its peak: (-?[0-9.]+) m", w).group(1))) for w in ends]
    assert ends and all(re.search(r"from t = [0-9.]+ to t = [0-9.]+", w) for w in ends), ends
    with open(tmp_path / "fast.csv") as f:
        rows = list(csv.DictReader(f))
    largest = max(abs(float(r["arm.link[1].tip.deflection"])) for r in rows)
    assert largest - 1e-4 <= max(peaks) <= 1.02 * largest, (peaks, largest)
    for name in ("deluca-fig3", "deluca-fig4", "deluca-fig5", "deluca-fig6", "deluca-fig7"):
        r = run([FLEXARM, "run", ROOT / "scenarios" / f"{name}.ssd", "-q", "-o", tmp_path / "x.csv"])
        assert r.returncode == 0 and "warning" not in r.stderr, (name, r.stderr)
