"""The arm FMUs against a geometrically exact finite-element model of the same arms (fe_arm.py:
Exudyn ANCF cables, converged), as a user of either would compare them: the packaged FMUs in
FMPy driven by the same joint torques, their tip deflections against the FE model's; the
spinning forearm's frequency from `flexarm linearize` against the FE model's oscillation.
docs/model-notes.md ("Against finite elements") quotes what this measures; the tables there
are checked against it row for row."""

import json
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

import fe_arm
from conftest import ROOT, fmu_path, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
NOTES = ROOT / "docs" / "model-notes.md"
PRESETS = ROOT / "fmu-plant" / "presets"


def preset(name):
    return json.loads((PRESETS / f"{name}.json").read_text())


def straight_inertia(c):
    """B11 and B21 of the two-link arm held straight and rigid: the torques that turn it as one
    body give both joints the same angular acceleration profile."""
    (l1, l2), (r1, r2) = [l["length"] for l in c["links"]], [l["massPerLength"] for l in c["links"]]
    h1, h2, p = c["hubs"][0], c["hubs"][1], c["payload"]
    b11 = (r1 * l1 ** 3 / 3 + h1["inertia"] + h2["mass"] * l1 ** 2 + h2["inertia"]
           + r2 * ((l1 + l2) ** 3 - l1 ** 3) / 3 + p["mass"] * (l1 + l2) ** 2 + p["inertia"])
    b21 = h2["inertia"] + r2 * (l1 * l2 ** 2 / 2 + l2 ** 3 / 3) + p["mass"] * (l1 + l2) * l2 + p["inertia"]
    return b11, b21


def manoeuvre(c, degrees, duration):
    """Open-loop torques that turn the straight rigid arm through `degrees` about joint 1 in
    `duration` (acceleration a sin(2 pi t / T), rest to rest), then none."""
    b11, b21 = straight_inertia(c)
    a = 2 * math.pi * math.radians(degrees) / duration ** 2

    def torques(t):
        s = a * math.sin(2 * math.pi * t / duration) if t < duration else 0.0
        return [b11 * s, b21 * s]
    return torques


def ours(fmu, torques, stop, start_values, outputs):
    """The FMU in FMPy, Co-Simulation at 0.1 ms (the torque held over 0.1 ms: a lag of 0.05 ms,
    below 0.1 % of the slowest period here)."""
    t = np.arange(0.0, stop + 1e-9, 1e-4)
    u = np.array([(ti, *torques(ti)) for ti in t],
                 dtype=[("time", float), ("joint[1].torque", float), ("joint[2].torque", float)])
    return simulate_fmu(str(fmu), input=u, stop_time=stop, output_interval=1e-4, start_values=start_values,
                        output=outputs)


def errors(config, fmu, degrees, duration, start_values, elements=8):
    """Per link: the largest difference of the tip deflection from the FE model's over the
    manoeuvre and 1 s after it, relative to the FE model's largest deflection [%], and that
    largest deflection [mm] (None for a rigid link)."""
    torques = manoeuvre(config, degrees, duration)
    stop = duration + 1.0
    t, fe = fe_arm.Arm(config, torques=torques, elements=elements).simulate(stop)
    flexible = [k for k, link in enumerate(config["links"]) if link.get("modes", 0) > 0]
    r = ours(fmu, torques, stop, start_values, [f"link[{k + 1}].tip.deflection" for k in flexible])
    out = []
    for k, link in enumerate(config["links"]):
        if link.get("modes", 0) == 0:
            out.append(None)
            continue
        w = np.interp(t, r["time"], r[f"link[{k + 1}].tip.deflection"])
        peak = np.max(np.abs(fe[:, k]))
        out.append((100 * np.max(np.abs(w - fe[:, k])) / peak, 1000 * peak))
    return out


UNDAMPED = {"link[1].dampingFactor": 0.0, "link[2].dampingFactor": 0.0}
STIFFENED = {**UNDAMPED, "link[1].geometricStiffening": True, "link[2].geometricStiffening": True}


@pytest.fixture(scope="module")
def arms_with_modes(tmp_path_factory):
    """`flexarm package --arm` of both presets with 1 to 6 modes per flexible link (damping 0:
    the FE model has none)."""
    out = tmp_path_factory.mktemp("modes")
    made = {}
    for name in ("DeLucaSicilianoArm", "KhorramiZhengArm"):
        for modes in range(1, 7):
            c = preset(name)
            c["modelIdentifier"] = f"{name}{modes}"
            for link in c["links"]:
                if link.get("modes", 0) > 0:
                    link["modes"], link["dampingFactor"] = modes, 0.0
            file = out / f"{name}{modes}.json"
            file.write_text(json.dumps(c))
            r = run([FLEXARM, "package", "--arm", file, "--platforms", "linux64", "--no-build", "--out", out])
            assert r.returncode == 0, r.stderr
            made[name, modes] = (c, out / f"{name}{modes}.fmu")
    return made


def quoted(row):
    """A table row as docs/model-notes.md writes it."""
    return "| " + " | ".join(row) + " |"


def test_the_fe_model_is_converged():
    """8 and 16 elements per link agree to 0.1 % of the deflection: the FE model is a
    reference, not a second approximation."""
    c = preset("DeLucaSicilianoArm")
    torques = manoeuvre(c, 5, 2.0)
    t8, w8 = fe_arm.Arm(c, torques=torques, elements=8).simulate(3.0)
    t16, w16 = fe_arm.Arm(c, torques=torques, elements=16).simulate(3.0)
    for k in range(2):
        assert np.max(np.abs(w8[:, k] - w16[:, k])) < 1e-3 * np.max(np.abs(w16[:, k])), k


def test_small_motions_agree_with_finite_elements():
    """5 deg in 2 s: De Luca & Siciliano's arm (two clamped-mass modes per link) within 0.5 % on
    both tips; Khorrami & Zheng's (two clamped-free modes in the forearm) within 1.5 %."""
    (e1, _), (e2, _) = errors(preset("DeLucaSicilianoArm"), fmu_path("DeLucaSicilianoArm"), 5, 2.0, UNDAMPED)
    assert e1 < 0.5 and e2 < 0.5, (e1, e2)
    _, (e, _) = errors(preset("KhorramiZhengArm"), fmu_path("KhorramiZhengArm"), 5, 2.0, {})
    assert e < 1.5, e


def test_the_convergence_table_is_the_measured_one(arms_with_modes):
    """docs/model-notes.md's table: the small-motion error against finite elements with 1 to 6
    modes per flexible link. Clamped-mass modes (De Luca) converge at 2, clamped-free modes on
    Khorrami's forearm (no hub at its joint) need about 4."""
    text = NOTES.read_text()
    rows = []
    for modes in range(1, 7):
        (d1, _), (d2, _) = errors(*arms_with_modes["DeLucaSicilianoArm", modes], 5, 2.0, {})
        _, (k2, _) = errors(*arms_with_modes["KhorramiZhengArm", modes], 5, 2.0, {})
        rows.append(quoted([str(modes), f"{d1:.3f}", f"{d2:.3f}", f"{k2:.3f}"]))
    missing = [r for r in rows if r not in text]
    assert not missing, "docs/model-notes.md should read:\n" + "\n".join(rows)


def spin_frequency_ours(rate, stiffening, fmu, tmp_path):
    """The forearm's first frequency [Hz] spun at `rate` on held hubs, from the eigenvalues of
    the FMU's exact linearisation at the steady spin (`flexarm linearize`); None when unstable."""
    out = tmp_path / f"lin-{rate}-{stiffening}.json"
    r = run([FLEXARM, "linearize", fmu, "--set", "hub[1].inertia=1e9", "--set", "hub[2].inertia=1e9",
             "--set", f"joint[2].rate={rate}", "--set", f"link[2].geometricStiffening={str(stiffening).lower()}",
             "-o", out])
    assert r.returncode == 0, r.stderr
    modes = json.loads(out.read_text())["modes"]
    if any(m["eigenvalue"]["re"] > 1e-6 * max(1.0, abs(m["eigenvalue"]["im"])) for m in modes):
        return None
    return min(m["frequency_hz"] for m in modes if m["frequency_hz"] > 0.01)


def test_the_spinning_forearm_stiffens_as_finite_elements_say(tmp_path, arms_with_modes):
    """Khorrami & Zheng's forearm on a hub held at 4, 8, 10 rad/s: with geometric stiffening its
    first frequency is within 2 % of the FE model's (2 and 4 modes); without it the model
    softens and at 10 rad/s is unstable. The table in docs/model-notes.md is this."""
    forearm = preset("KhorramiZhengArm")
    forearm = {"links": [forearm["links"][1]], "hubs": [{"mass": 0.0, "inertia": 1.0}],
               "payload": forearm["payload"]}
    text = NOTES.read_text()
    rows = []
    four = arms_with_modes["KhorramiZhengArm", 4][1]
    for rate in (4.0, 8.0, 10.0):
        t, w = fe_arm.Arm(forearm, spin=fe_arm.spin_up(rate, 2.0)).simulate(8.0)
        fe = fe_arm.frequency(t, w[:, 0], after=2.5)
        with2 = spin_frequency_ours(rate, True, fmu_path("KhorramiZhengArm"), tmp_path)
        with4 = spin_frequency_ours(rate, True, four, tmp_path)
        without = spin_frequency_ours(rate, False, fmu_path("KhorramiZhengArm"), tmp_path)
        assert abs(with2 / fe - 1) < 0.02 and abs(with4 / fe - 1) < 0.02, (rate, fe, with2, with4)
        assert (without is None) == (rate == 10.0), (rate, without)
        if without is not None:
            assert without < 0.9 * fe
        rows.append(quoted([f"{rate:g}", "unstable" if without is None else f"{without:.4f}", f"{with2:.4f}",
                            f"{with4:.4f}", f"{fe:.4f}"]))
    missing = [r for r in rows if r not in text]
    assert not missing, "docs/model-notes.md should read:\n" + "\n".join(rows)


def test_gravity_stiffens_a_hanging_link_and_softens_a_standing_one(tmp_path):
    """Khorrami & Zheng's forearm clamped on a held hub in a vertical plane, hanging from it and
    standing on it (gravity 9.81 along and against the link): with geometric stiffening the
    axial force of its weight moves the first frequency as the FE model's moves, within 0.1 %;
    without it the frequency is the horizontal arm's. The table in docs/model-notes.md is this."""
    c = preset("KhorramiZhengArm")
    forearm = {"links": [c["links"][1]], "hubs": [{"mass": 0.0, "inertia": 1.0}], "payload": c["payload"]}

    def wiggle(t):  # the hub turned by 3 deg and back in 0.3 s, then held
        return 0.05 * math.sin(math.pi * t / 0.3) ** 2 if t < 0.3 else 0.0
    text = NOTES.read_text()
    rows = []
    for name, direction in (("hanging", 0.0), ("standing", math.pi)):
        g = (9.81 * math.cos(direction), 9.81 * math.sin(direction))
        t, w = fe_arm.Arm(forearm, spin=wiggle, gravity=g).simulate(8.0)
        fe = fe_arm.frequency(t, w[:, 0], after=0.5)
        ours = {}
        for stiffening in (True, False):
            out = tmp_path / f"{name}-{stiffening}.json"
            r = run([FLEXARM, "linearize", fmu_path("KhorramiZhengArm"), "--set", "hub[1].inertia=1e9",
                     "--set", "hub[2].inertia=1e9", "--set", "gravity=9.81", "--set", f"gravityDirection={direction}",
                     "--set", f"link[2].geometricStiffening={str(stiffening).lower()}", "-o", out])
            assert r.returncode == 0, r.stderr
            ours[stiffening] = min(m["frequency_hz"] for m in json.loads(out.read_text())["modes"]
                                   if m["frequency_hz"] > 0.01)
        assert abs(ours[True] / fe - 1) < 1e-3, (name, ours, fe)
        assert abs(ours[False] / fe - 1) > 0.05, (name, ours, fe)
        rows.append(quoted([name, f"{ours[False]:.4f}", f"{ours[True]:.4f}", f"{fe:.4f}"]))
    missing = [r for r in rows if r not in text]
    assert not missing, "docs/model-notes.md should read:\n" + "\n".join(rows)


def test_fast_manoeuvres_with_stiffening_agree_with_finite_elements():
    """De Luca & Siciliano's arm turned through 90 deg: the faster, the further the linear
    assumed-modes model falls from finite elements (11-12 % at 3 s, where link 1 deflects 14 %
    of its length); with geometric stiffening (the second-order model: foreshortening in the
    positions, the curvature's second-order term) both tips stay within 3 % of FE down to 3 s,
    issue 28's target. Khorrami & Zheng's arm (no hub at joint 2, two clamped-free modes, which
    alone leave 1.2 % on small motions) turned through 30 and 60 deg in 1 s: stiffened, its B
    stays positive definite at the 18 % deflection of the faster one, and the error drops to a
    fifth. docs/model-notes.md's tables are these."""
    c = preset("DeLucaSicilianoArm")
    text = NOTES.read_text()
    rows = []
    for duration in (8.0, 4.0, 3.0):
        plain = errors(c, fmu_path("DeLucaSicilianoArm"), 90, duration, UNDAMPED)
        stiff = errors(c, fmu_path("DeLucaSicilianoArm"), 90, duration, STIFFENED)
        for k in range(2):
            assert stiff[k][0] < 3.0 and stiff[k][0] < 0.5 * plain[k][0], (duration, plain, stiff)
        rows.append(quoted([f"{duration:g}", f"{plain[0][1]:.1f}", f"{plain[0][0]:.2f}", f"{stiff[0][0]:.2f}",
                            f"{plain[1][1]:.1f}", f"{plain[1][0]:.2f}", f"{stiff[1][0]:.2f}"]))
    c = preset("KhorramiZhengArm")
    for degrees in (30, 60):
        _, plain = errors(c, fmu_path("KhorramiZhengArm"), degrees, 1.0, {"link[2].dampingFactor": 0.0})
        _, stiff = errors(c, fmu_path("KhorramiZhengArm"), degrees, 1.0,
                          {"link[2].dampingFactor": 0.0, "link[2].geometricStiffening": True})
        assert stiff[0] < plain[0], (degrees, plain, stiff)
        if degrees == 60:
            assert stiff[0] < 0.25 * plain[0], (degrees, plain, stiff)
        rows.append(quoted([f"{degrees}", f"{plain[1]:.1f}", f"{plain[0]:.2f}", f"{stiff[0]:.2f}"]))
    missing = [r for r in rows if r not in text]
    assert not missing, "docs/model-notes.md should read:\n" + "\n".join(rows)
