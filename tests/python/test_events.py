"""Events and termination in the flexarm master, with FMUs written by hand in C (tests/c): a
bouncing ball (state events) and a stair (time events, and an FMU that ends the simulation),
each FMI 2.0 and FMI 3.0, run under both couplings and checked against their analytic
solutions."""

import math

import numpy as np
import pytest
from fmpy.util import read_csv

from conftest import ROOT, c_fmu, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
G, E, V_MIN, H0 = -9.81, 0.7, 0.1, 1.0


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """BouncingBall and Stair compiled once, laid out as unpacked FMI 2.0 and 3.0 FMUs."""
    base = tmp_path_factory.mktemp("event-fmus")
    return {(model, version): c_fmu(base, model, int(version))
            for model in ("BouncingBall", "Stair") for version in ("2", "3")}


def system(tmp_path, fmu):
    text = f"""<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="t">
  <ssd:System name="t"><ssd:Elements>
    <ssd:Component name="m" type="application/x-fmu-sharedlibrary" source="{fmu}"/>
  </ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>"""
    path = tmp_path / "system.ssd"
    path.write_text(text)
    return path


def bounces():
    """Impact times and the rebound speeds after them, until the ball rests."""
    t, v = math.sqrt(2 * H0 / -G), math.sqrt(2 * -G * H0)
    out = []
    while True:
        v = E * v
        out.append((t, v if v >= V_MIN else 0.0))
        if v < V_MIN:
            return out
        t += 2 * v / -G


def height(t):
    if t < bounces()[0][0]:
        return H0 + 0.5 * G * t * t
    for (tb, vb), nxt in zip(bounces(), bounces()[1:] + [(math.inf, 0.0)]):
        if tb <= t < nxt[0]:
            s = t - tb
            return vb * s + 0.5 * G * s * s if vb > 0 else 0.0
    return 0.0


def flexarm(tmp_path, fmu, *args):
    out = tmp_path / "out.csv"
    r = run([FLEXARM, "run", system(tmp_path, fmu), "-q", "-o", out, *map(str, args)])
    return r, out


@pytest.mark.parametrize("version", ["2", "3"])
def test_the_bouncing_ball_under_continuous_coupling(tmp_path, fmus, version):
    r, out = flexarm(tmp_path, fmus["BouncingBall", version], "--coupling", "continuous",
                     "--tolerance", "1e-8", "--stop", 3, "--step", 0.01)
    assert r.returncode == 0, r.stderr
    res = read_csv(out)
    t, h, v = res["time"], res["m.h"], res["m.v"]
    impacts = bounces()
    # Every rebound: a row before (falling) and a row after (rising) at the same time.
    events = [k for k in range(1, len(t)) if t[k] == t[k - 1] and v[k - 1] < 0 <= v[k]]
    assert len(events) == len(impacts) == 11, (len(events), len(impacts))
    rebounds = [k for k in events if v[k] > 0]
    assert len(rebounds) == 10
    # Impact times and rebound speeds: the flights are parabolas, which Dormand-Prince
    # integrates exactly, so what is left is the location of the events (to 1e-12 s).
    dt = max(abs(t[k] - tb) for k, (tb, _) in zip(events, impacts))
    dv = max(abs(v[k] - vb) for k, (_, vb) in zip(events, impacts))
    print(f"FMI {version}: impacts within {dt:.1e} s, rebound speeds within {dv:.1e} m/s")
    assert dt < 1e-9 and dv < 1e-9
    # The heights, away from the impacts, within 1e-5 m of the parabolas.
    away = np.array([min(abs(x - tb) for tb, _ in impacts) > 1e-6 for x in t])
    err = max(abs(h[k] - height(t[k])) for k in np.flatnonzero(away))
    print(f"FMI {version}: max |h - exact| away from the bounces = {err:.2e} m")
    assert err < 1e-5
    assert h[-1] == 0.0 and v[-1] == 0.0, "at rest in the end"


@pytest.mark.parametrize("version", ["2", "3"])
def test_the_bouncing_ball_in_co_simulation(tmp_path, fmus, version):
    r, out = flexarm(tmp_path, fmus["BouncingBall", version], "--stop", 3, "--step", 0.01)
    assert r.returncode == 0, r.stderr
    res = read_csv(out)
    err = max(abs(h - height(t)) for t, h in zip(res["time"], res["m.h"]))
    assert err < 1e-9, err


@pytest.mark.parametrize("coupling", ["co-simulation", "continuous"])
@pytest.mark.parametrize("version", ["2", "3"])
def test_the_stair_counts_and_ends_the_run(tmp_path, fmus, version, coupling):
    args = ["--stop", 10, "--step", 0.2, "--coupling", coupling]
    if coupling == "continuous":
        args += ["--tolerance", "1e-8"]
    r, out = flexarm(tmp_path, fmus["Stair", version], *args)
    assert r.returncode == 0, r.stderr
    assert "ended the simulation at t = 9 s" in r.stderr, r.stderr
    res = read_csv(out)
    t, counter = res["time"], res["m.counter"]
    assert t[-1] == pytest.approx(9.0), "the last interval is recorded"
    for k in range(len(t)):
        before_event = k + 1 < len(t) and t[k + 1] == t[k]
        expected = 1 + math.floor(t[k] + 1e-9) - (1 if before_event else 0)
        assert counter[k] == expected, (t[k], counter[k], expected)
    if coupling == "continuous":
        steps = [t[k] for k in range(1, len(t)) if t[k] == t[k - 1]]
        assert steps == pytest.approx(list(range(1, 10))), steps


def test_systems_without_states_integrate_adaptively(tmp_path):
    fmu = ROOT / "target" / "fmus" / "JointTrajectory.fmu"
    r, out = flexarm(tmp_path, fmu, "--coupling", "continuous", "--tolerance", "1e-8",
                     "--stop", 1, "--step", 0.01)
    assert r.returncode == 0, r.stderr
    assert len(read_csv(out)) == 101


def last_per_time(res):
    """The last row at each time (an event's second row), by time rounded to the ns."""
    return {round(float(r[0]), 9): r for r in res}


@pytest.mark.parametrize("figure", ["deluca-fig4", "deluca-fig5"])
def test_a_sampled_controller_under_continuous_coupling_is_the_digital_loop(tmp_path, figure):
    """The controller sampled at 1 ms in Model Exchange (time events; the master integrates
    arm, reference and controller at tolerance 1e-10) against the 1 ms Jacobi co-simulation
    with the arm's own integrator at 10 us: the same digital control law, two routes."""
    ssp = ROOT / "target" / "ssp" / f"{figure}.ssp"
    outputs = ["--output", "arm.joint[1].angle", "--output", "arm.joint[2].angle",
               "--stop", "8", "--output-interval", "0.01"]
    me, cs = tmp_path / "me.csv", tmp_path / "cs.csv"
    r = run([FLEXARM, "run", ssp, "-q", "-o", me, "--coupling", "continuous", "--tolerance", "1e-10",
             "--set", "controller.samplePeriod=0.001", *outputs])
    assert r.returncode == 0, r.stderr
    r = run([FLEXARM, "run", ssp, "-q", "-o", cs, "--algorithm", "jacobi",
             "--set", "arm.solver.maxStep=1e-5", *outputs])
    assert r.returncode == 0, r.stderr
    a, b = last_per_time(read_csv(me)), read_csv(cs)
    diff = max(abs(a[round(float(row[0]), 9)][j] - row[j]) for row in b for j in (1, 2))
    print(f"{figure}: sampled ME vs 1 ms CS, max joint difference {diff:.1e} rad")
    assert diff < 1e-6


def test_a_sampled_controller_holds_its_output_between_samples_in_co_simulation(tmp_path):
    """JointPD sampled at 4 ms in a 1 ms co-simulation against a moving reference: its torque
    changes at the multiples of 4 ms only, to the value the continuous law has there."""
    fmus = ROOT / "target" / "fmus"
    text = f"""<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="t">
  <ssd:System name="t"><ssd:Elements>
    <ssd:Component name="ref" type="application/x-fmu-sharedlibrary" source="{fmus / 'JointTrajectory.fmu'}"/>
    <ssd:Component name="pd" type="application/x-fmu-sharedlibrary" source="{fmus / 'JointPD.fmu'}"/>
  </ssd:Elements><ssd:Connections>
    <ssd:Connection startElement="ref" startConnector="joint[1].angle" endElement="pd" endConnector="joint[1].angleRef"/>
  </ssd:Connections></ssd:System>
</ssd:SystemStructureDescription>"""
    path = tmp_path / "pd.ssd"
    path.write_text(text)
    runs = {}
    for period in ("0", "0.004"):
        out = tmp_path / f"pd{period}.csv"
        r = run([FLEXARM, "run", path, "-q", "-o", out, "--stop", "1", "--step", "0.001",
                 "--set", f"pd.samplePeriod={period}", "--output", "pd.joint[1].torque"])
        assert r.returncode == 0, r.stderr
        runs[period] = read_csv(out)
    cont, samp = runs["0"]["pd.joint[1].torque"], runs["0.004"]["pd.joint[1].torque"]
    assert np.max(np.abs(np.diff(cont))) > 0, "the reference moves"
    for k in range(len(samp)):
        held = 4 * (k // 4)
        assert samp[k] == cont[held], (k, samp[k], cont[held])
