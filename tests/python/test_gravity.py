"""Gravity, joint friction and the root strain gauges in FMPy, against the packaged
FMUs: static deflection and root moment under gravity against beam theory (the equilibrium
found here by Newton's method on the Model Exchange derivatives), energy with gravity, and the
defaults leaving the papers' horizontal arms exactly as they were."""

from ctypes import POINTER, c_double

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import fmu_path, model_exchange


class ArmModel:
    """The arm's ME interface driven directly: states and torques in, derivatives and outputs
    out."""

    def __init__(self, name, start):
        self.md, self.fmu, self.vr = model_exchange(name, "arm", start)
        self.var = {v.name: v for v in self.md.modelVariables}
        self.nx = self.md.numberOfContinuousStates
        self.torques = [self.vr[f"joint[{i}].torque"] for i in (1, 2)]

    def start(self, name):
        return float(self.var[name].start)

    def accelerations(self, u, delta):
        """q'' at rest with the joints at 0 and the modal coordinates `delta`."""
        x = np.zeros(self.nx)
        x[2:2 + len(delta)] = delta
        dx = np.zeros(self.nx)
        self.fmu.setReal(self.torques, list(u))
        self.fmu.setContinuousStates(x.ctypes.data_as(POINTER(c_double)), self.nx)
        self.fmu.getDerivatives(dx.ctypes.data_as(POINTER(c_double)), self.nx)
        return dx[self.nx // 2:]

    def get(self, name):
        return self.fmu.getReal([self.vr[name]])[0]

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def static_equilibrium(arm):
    """Torques and modal coordinates with every acceleration zero, the joints held at 0:
    Newton's method with a finite-difference Jacobian of the FMU's own derivatives."""
    m = arm.nx // 2 - 2
    z = np.zeros(2 + m)
    for _ in range(20):
        r = arm.accelerations(z[:2], z[2:])
        jac = np.empty((len(z), len(z)))
        for k in range(len(z)):
            dz = np.zeros(len(z))
            dz[k] = 1e-6 * max(1.0, abs(z[k]))
            jac[:, k] = (arm.accelerations((z + dz)[:2], (z + dz)[2:])
                         - arm.accelerations((z - dz)[:2], (z - dz)[2:])) / (2 * dz[k])
        step = np.linalg.solve(jac, -r)
        z += step
        if np.max(np.abs(step)) < 1e-14 * max(1.0, np.max(np.abs(z))):
            break
    assert np.max(np.abs(arm.accelerations(z[:2], z[2:]))) < 1e-9
    return z[:2], z[2:]


def cantilever(weight_per_length, length, ei, tip_force=0.0, tip_moment=0.0):
    """Tip deflection and root moment of a horizontal cantilever loaded downwards (beam
    theory, sign as the FMU's: w and EI w''(0) negative when it bends down)."""
    w = -(tip_force * length**3 / 3 + tip_moment * length**2 / 2
          + weight_per_length * length**4 / 8) / ei
    moment = -(tip_force * length + tip_moment + weight_per_length * length**2 / 2)
    return w, moment


# The De Luca arm is far too soft to hold itself up against 9.81 m/s2 (beam theory puts link
# 1's tip 0.6 m down), outside any small-deflection model: its test uses a weak field.
GRAVITY = {"DeLucaSicilianoArm": 0.01, "KhorramiZhengArm": 0.5}


@pytest.mark.parametrize("name", ["DeLucaSicilianoArm", "KhorramiZhengArm"])
def test_static_deflection_and_root_moment_under_gravity_are_the_beams(name):
    g = GRAVITY[name]
    arm = ArmModel(name, {"gravity": g})
    try:
        u, _ = static_equilibrium(arm)
        s = arm.start
        l1, l2 = s("link[1].length"), s("link[2].length")
        rho1, rho2 = s("link[1].massPerLength"), s("link[2].massPerLength")
        m2, mp = rho2 * l2, s("payload.mass")
        held2 = g * (mp * l2 + m2 * l2 / 2)
        w2, moment2 = cantilever(rho2 * g, l2, s("link[2].EI"), tip_force=mp * g)
        force1 = g * (s("hub[2].mass") + m2 + mp)
        held1 = force1 * l1 + held2 + rho1 * g * l1**2 / 2
        got = {"w2": arm.get("link[2].tip.deflection"), "M2": arm.get("link[2].root.bendingMoment")}
        want = {"w2": w2, "M2": moment2}
        if "link[1].EI" in arm.vr:
            w1, moment1 = cantilever(rho1 * g, l1, s("link[1].EI"), tip_force=force1, tip_moment=held2)
            got |= {"w1": arm.get("link[1].tip.deflection"), "M1": arm.get("link[1].root.bendingMoment")}
            want |= {"w1": w1, "M1": moment1}
        else:
            assert "link[1].root.bendingMoment" not in arm.vr, "a rigid link has no strain gauge"
        err = {k: abs(got[k] / want[k] - 1) for k in want}
        err |= {"u1": abs(u[0] / held1 - 1), "u2": abs(u[1] / held2 - 1)}
        print(name, {k: f"{e:.1e}" for k, e in err.items()}, f"w2 = {got['w2']:.3e} m")
        # Two modes per link: deflections to 1e-3 of beam theory, the root moments (second
        # derivatives of the modal expansion) to 5 %; the torques holding the joints are the
        # weights' moments up to second-order geometry.
        assert all(err[k] < 1e-3 for k in err if k[0] in "wu"), err
        assert all(err[k] < 0.05 for k in err if k[0] == "M"), err
    finally:
        arm.close()


def test_energy_is_conserved_with_gravity():
    """The Khorrami arm released from 0.3 rad in a vertical plane, no damping, no torque:
    kinetic + elastic + gravitational energy is constant up to RK4's error, which falls at
    its order as solver.maxStep halves."""
    drift = []
    for max_step in (1e-3, 5e-4):
        r = simulate_fmu(fmu_path("KhorramiZhengArm"), stop_time=3.0, output_interval=1e-3,
                         start_values={"gravity": 9.81, "joint[1].angle": 0.3, "link[2].dampingFactor": 0.0,
                                       "solver.maxStep": max_step},
                         output=["energy.kinetic", "energy.potential", "joint[1].angle"])
        assert np.min(r["joint[1].angle"]) < -0.2, "it swings down through the horizontal"
        energy = r["energy.kinetic"] + r["energy.potential"]
        drift.append(np.max(np.abs(energy - energy[0])) / np.max(r["energy.kinetic"]))
    print(f"energy drift / max kinetic energy: {drift[0]:.1e} (1 ms), {drift[1]:.1e} (0.5 ms)")
    assert drift[1] < 1e-8
    assert drift[0] / drift[1] > 2**3.5


def test_the_accelerometer_reads_gravity_at_rest():
    """An accelerometer at rest reads the specific force, -g: +g upwards."""
    g = 0.01
    arm = ArmModel("DeLucaSicilianoArm", {"gravity": g})
    try:
        u, delta = static_equilibrium(arm)
        arm.accelerations(u, delta)
        # At the tip of the bent arm the tip frame is tilted by the tip slope; normal is up.
        at, an = arm.get("tip.acceleration.tangential"), arm.get("tip.acceleration.normal")
        assert np.hypot(at, an) == pytest.approx(g, rel=1e-9)
        assert an == pytest.approx(g, rel=1e-3) and an > 0
    finally:
        arm.close()


def test_the_inner_loop_compensates_gravity_when_told(tmp_path):
    """Khorrami's Fig. 3 manoeuvre in a vertical plane through our master: the inner loop's
    nominal model shares the arm's equations, so with its `gravity` set it cancels the weights
    and the joints end near the reference; told nothing, it leaves the sag of a PD loop."""
    import csv
    from conftest import ROOT, run

    final = {}
    for label, sets in (("told", ["arm.gravity=9.81", "controller.gravity=9.81"]),
                        ("not told", ["arm.gravity=9.81"])):
        out = tmp_path / f"{label}.csv"
        args = [ROOT / "target" / "release" / "flexarm", "run", ROOT / "scenarios" / "khorrami-fig3-inner.ssd",
                "--stop", "3", "-q", "-o", out]
        for s in sets:
            args += ["--set", s]
        r = run(args)
        assert r.returncode == 0, r.stderr
        last = list(csv.DictReader(open(out)))[-1]
        final[label] = [abs(float(last[f"arm.joint[{i}].angle"]) - float(last[f"reference.joint[{i}].angle"]))
                        for i in (1, 2)]
    print({k: [f"{np.degrees(e):.3f} deg" for e in v] for k, v in final.items()})
    assert min(final["not told"]) > np.radians(1.0), "uncompensated gravity leaves a joint error"
    for told, not_told in zip(final["told"], final["not told"]):
        assert told < 0.4 * not_told
