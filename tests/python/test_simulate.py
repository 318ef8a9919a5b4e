"""The packaged plant FMUs simulated by `fmpy simulate` in a separate process, and the
physics of the results checked against quantities computed here, independently."""

import math

import numpy as np
import pytest
from fmpy.util import read_csv

from conftest import FMPY, fmu_path, run


def simulate(fmu, tmp_path, *, stop=None, interval=None, start_values=None, inputs=None,
             outputs=None):
    """`fmpy simulate` in a subprocess; returns the structured result array."""
    out = tmp_path / "result.csv"
    args = FMPY + ["simulate", fmu, "--output-file", out]
    if stop is not None:
        args += ["--stop-time", stop]
    if interval is not None:
        args += ["--output-interval", interval]
    if start_values:
        args += ["--start-values"]
        for k, v in start_values.items():
            args += [k, v]
    if inputs is not None:
        path = tmp_path / "input.csv"
        names = [n for n in inputs.dtype.names]
        with open(path, "w") as f:
            f.write(",".join(f'"{n}"' for n in names) + "\n")
            for row in inputs:
                f.write(",".join(repr(float(x)) for x in row) + "\n")
        args += ["--input-file", path]
    if outputs:
        args += ["--output-variables"] + list(outputs)
    r = run(args)
    assert r.returncode == 0, r.stdout + r.stderr
    return read_csv(out)


def test_default_simulation_stays_at_rest(plant, tmp_path):
    """With the defaults (no torque, undeformed, at rest) nothing may move."""
    res = simulate(plant, tmp_path)
    assert len(res) > 100
    for name in res.dtype.names[1:]:
        assert np.all(np.isfinite(res[name])), name
    for name in res.dtype.names:
        if name.endswith((".angle", ".rate", ".q", ".deflection", ".deflectionRate")) or name.startswith("energy"):
            assert np.all(res[name] == 0.0), name
    lengths = {"DeLucaSicilianoArm": 1.0, "KhorramiZhengArm": 1.6}[plant.stem]
    assert np.allclose(res["link[2].tip.x"], lengths) and np.all(res["link[2].tip.y"] == 0.0)


def torque_input(stop, h):
    t = np.arange(0.0, stop + h / 2, h)
    u = np.zeros(len(t), dtype=[("time", float), ("joint[1].torque", float), ("joint[2].torque", float)])
    u["time"] = t
    u["joint[1].torque"] = 0.02 * np.sin(2.0 * t)
    u["joint[2].torque"] = 0.004 * np.cos(3.0 * t)
    return u


def test_energy_balance_with_torque_and_no_damping(tmp_path):
    """dE = u . dtheta over each step, because the FMU holds the torque over the step and there
    is no damping. What is left is the integrator's error, so it must shrink at RK4's order as
    solver.maxStep halves."""
    h, stop = 1e-3, 4.0
    u = torque_input(stop, h)
    errors = []
    for max_step in (5e-4, 2.5e-4):
        res = simulate(fmu_path("DeLucaSicilianoArm"), tmp_path, stop=stop, interval=h, inputs=u,
                       start_values={"link[1].dampingFactor": 0, "link[2].dampingFactor": 0,
                                     "solver.maxStep": max_step})
        energy = res["energy.kinetic"] + res["energy.potential"]
        n = len(res) - 1
        work = (u["joint[1].torque"][:n] * np.diff(res["joint[1].angle"])
                + u["joint[2].torque"][:n] * np.diff(res["joint[2].angle"]))
        assert energy[-1] > 1e-5, "the torques put energy in"
        errors.append(np.max(np.abs(energy[1:] - energy[0] - np.cumsum(work))) / np.max(energy))
    print(f"max |E - E0 - W| / max E: {errors[0]:.2e} (maxStep 0.5 ms), {errors[1]:.2e} (0.25 ms)")
    assert errors[1] < 1e-8
    assert errors[0] / errors[1] > 2**3.5, "the residual is integration error of order 4"


def test_damped_free_vibration_loses_energy_monotonically(tmp_path):
    res = simulate(fmu_path("DeLucaSicilianoArm"), tmp_path, stop=8.0, interval=1e-3,
                   start_values={"link[2].mode[1].q": 0.01, "link[1].mode[1].q": -0.02})
    energy = res["energy.kinetic"] + res["energy.potential"]
    assert energy[0] > 0
    assert np.all(np.diff(energy) <= 1e-12 * energy[0]), "dE/dt = -delta' D delta' <= 0"
    assert energy[-1] < 0.5 * energy[0]
    # the joints are free: the vibration sets them moving
    assert np.max(np.abs(res["joint[1].angle"])) > 1e-4


def rigid_two_link(p, u, stop, h):
    """Khorrami & Zheng Eqs. 11-12 with alpha_2 = 0 (the rigid arm), integrated here by RK4."""
    rho1, l1, rho2, l2, ih = p

    def f(x):
        th2, w1, w2 = x[1], x[2], x[3]
        c2, s2 = math.cos(th2), math.sin(th2)
        m11 = ih + rho1 * l1**3 / 3 + rho2 * l1**2 * l2 + rho2 * l2**3 / 3 + rho2 * l1 * l2**2 * c2
        m12 = rho2 * l2**3 / 3 + 0.5 * rho2 * l1 * l2**2 * c2
        m22 = rho2 * l2**3 / 3
        f1 = 0.5 * rho2 * l1 * l2**2 * s2 * (w2**2 + 2 * w1 * w2) + u[0]
        f2 = -0.5 * rho2 * l1 * l2**2 * s2 * w1**2 + u[1]
        a = np.linalg.solve([[m11, m12], [m12, m22]], [f1, f2])
        return np.array([w1, w2, a[0], a[1]])

    x = np.zeros(4)
    for _ in range(int(round(stop / h))):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_stiff_forearm_converges_to_the_rigid_arm(tmp_path):
    """As EI grows the flexible forearm must behave as Khorrami's rigid two-link arm: the
    joint-angle error shrinks like 1/EI."""
    stop, torque = 1.0, (0.2, 0.02)
    u = np.zeros(2, dtype=[("time", float), ("joint[1].torque", float), ("joint[2].torque", float)])
    u["time"] = [0.0, stop]
    u["joint[1].torque"] = torque[0]
    u["joint[2].torque"] = torque[1]
    rigid = rigid_two_link((1.1 / 0.6, 0.6, 0.15, 1.0, 0.847386), torque, stop, 1e-4)
    errors = []
    for ei in (1e2, 1e3):
        res = simulate(fmu_path("KhorramiZhengArm"), tmp_path, stop=stop, interval=0.01, inputs=u,
                       start_values={"link[2].EI": ei, "solver.maxStep": 1e-4})
        err = max(abs(res["joint[1].angle"][-1] - rigid[0]), abs(res["joint[2].angle"][-1] - rigid[1]))
        errors.append(err)
    print(f"rigid theta(1 s) = {rigid[:2]}, errors for EI=1e2, 1e3: {errors}")
    assert abs(rigid[0]) > 0.05
    assert errors[1] < errors[0] / 5, "error ~ 1/EI"
    assert errors[1] < 2e-3 * abs(rigid[0])


def cantilever_roots(count):
    """Roots of cos(x) cosh(x) = -1 (Khorrami & Zheng Eq. 19c) by bisection."""
    f = lambda x: math.cos(x) * math.cosh(x) + 1.0
    roots = []
    for k in range(count):
        lo, hi = (k + 0.5) * math.pi - 1.2, (k + 0.5) * math.pi + 1.2
        lo = max(lo, 0.5)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if (f(lo) > 0) == (f(mid) > 0):
                lo = mid
            else:
                hi = mid
        roots.append(0.5 * (lo + hi))
    return roots


@pytest.mark.parametrize("ei,length", [(1.0, 1.0), (4.0, 0.8)])
def test_calculated_frequencies_are_the_cantilever_ones(tmp_path, ei, length):
    rho = 0.15
    res = simulate(fmu_path("KhorramiZhengArm"), tmp_path, stop=0.01, interval=0.01,
                   start_values={"link[2].EI": ei, "link[2].length": length},
                   outputs=["link[2].mode[1].frequency", "link[2].mode[2].frequency"])
    for j, beta_l in enumerate(cantilever_roots(2)):
        expected = beta_l**2 / (2 * math.pi) * math.sqrt(ei / (rho * length**4))
        got = res[f"link[2].mode[{j + 1}].frequency"][0]
        assert abs(got / expected - 1) < 1e-9, (j, got, expected)


def test_a_payload_lowers_the_clamped_mass_frequencies(tmp_path):
    outputs = ["link[2].mode[1].frequency", "link[2].mode[2].frequency"]
    base = simulate(fmu_path("KhorramiZhengArm"), tmp_path, stop=0.01, interval=0.01, outputs=outputs)
    loaded = simulate(fmu_path("KhorramiZhengArm"), tmp_path, stop=0.01, interval=0.01, outputs=outputs,
                      start_values={"payload.mass": 0.015, "link[2].modeShapes": 2})
    for name in outputs:
        assert loaded[name][0] < base[name][0]


def test_energy_balance_with_joint_friction(tmp_path):
    """With viscous and (tanh-smoothed) Coulomb friction and no structural damping,
    E - E0 = W_torque - W_friction, the friction's work integrated here from the joint rates
    (trapezoid). The residual is that quadrature's error: second order in the output interval."""
    stop = 4.0
    b, fc, vs = 0.004, 0.002, 0.01
    friction = {"joint[1].viscousFriction": b, "joint[2].viscousFriction": b / 4,
                "joint[1].coulombFriction": fc, "joint[2].coulombFriction": fc / 4,
                "joint[1].frictionVelocity": vs, "joint[2].frictionVelocity": vs}
    residuals = []
    for h in (2e-3, 1e-3):
        u = torque_input(stop, h)
        res = simulate(fmu_path("DeLucaSicilianoArm"), tmp_path, stop=stop, interval=h, inputs=u,
                       start_values={"link[1].dampingFactor": 0, "link[2].dampingFactor": 0,
                                     "solver.maxStep": 1e-4, **friction})
        energy = res["energy.kinetic"] + res["energy.potential"]
        n = len(res) - 1
        work = (u["joint[1].torque"][:n] * np.diff(res["joint[1].angle"])
                + u["joint[2].torque"][:n] * np.diff(res["joint[2].angle"]))
        power = sum(friction[f"joint[{i}].viscousFriction"] * res[f"joint[{i}].rate"] ** 2
                    + friction[f"joint[{i}].coulombFriction"] * res[f"joint[{i}].rate"]
                    * np.tanh(res[f"joint[{i}].rate"] / vs) for i in (1, 2))
        dissipated = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * h)])
        assert dissipated[-1] > 0.05 * np.max(energy), "friction took a real share of the energy"
        residuals.append(np.max(np.abs(energy - energy[0] - np.concatenate([[0.0], np.cumsum(work)])
                                       + dissipated)) / np.max(energy))
    print(f"max |E - E0 - W + W_f| / max E: {residuals[0]:.2e} (2 ms), {residuals[1]:.2e} (1 ms)")
    assert residuals[1] < 1e-4
    assert residuals[0] / residuals[1] > 3.0, "the residual is the quadrature's, of order 2"


def test_friction_off_by_default_changes_nothing(tmp_path):
    """The papers' arm, bit for bit: friction parameters present at 0 leave the result as it is."""
    u = torque_input(1.0, 1e-3)
    plain = simulate(fmu_path("DeLucaSicilianoArm"), tmp_path, stop=1.0, interval=1e-3, inputs=u)
    zero = simulate(fmu_path("DeLucaSicilianoArm"), tmp_path, stop=1.0, interval=1e-3, inputs=u,
                    start_values={"joint[1].viscousFriction": 0.0, "joint[1].frictionVelocity": 0.5})
    for name in plain.dtype.names:
        assert np.array_equal(plain[name], zero[name]), name
