"""Continuous coupling (`flexarm run --coupling continuous`): the master integrates the Model
Exchange interfaces of all FMUs as one ODE. Checked against the papers' claim (exact inversion
makes the joint error vanish), against Co-Simulation, and against the same loop built in FMPy
and integrated by scipy's solve_ivp."""

import ctypes
import math

import numpy as np
from fmpy.util import read_csv
from scipy.integrate import solve_ivp

from conftest import ROOT, model_exchange, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
SCENARIOS = ROOT / "scenarios"


def master(tmp_path, scenario, *args):
    out = tmp_path / f"{scenario}-{len(args)}.csv"
    r = run([FLEXARM, "run", SCENARIOS / f"{scenario}.ssd", "-q", "-o", out, *args])
    assert r.returncode == 0, r.stderr
    return read_csv(out)


def joint_errors(res):
    return [np.max(np.abs(res[f"arm.joint[{i}].angle"] - res[f"reference.joint[{i}].angle"])) for i in (1, 2)]


def test_exact_inversion_makes_the_joint_error_vanish(tmp_path):
    """De Luca Eq. 41 with the inversion feedback: e'' + K_D e' + K_P e = 0 with e(0) = 0, so
    under continuous coupling the joint errors are at rounding level; with the torque held over
    1 ms steps they are not."""
    cs = joint_errors(master(tmp_path, "deluca-fig4"))
    me = joint_errors(master(tmp_path, "deluca-fig4", "--coupling", "continuous"))
    print(f"Fig. 4 max joint errors: CS 1 ms {np.degrees(cs)} deg, continuous {np.degrees(me)} deg")
    assert cs[1] > math.radians(0.1)
    for i in range(2):
        assert me[i] < cs[i] / 10
        assert me[i] < 1e-9


def test_the_pd_loop_is_the_same_under_both_couplings(tmp_path):
    """The PD loop's error comes from the uncompensated dynamics, not from the coupling: Fig. 5
    under continuous coupling (adaptive) equals the CS run to well within the figure."""
    cs = master(tmp_path, "deluca-fig5")
    me = master(tmp_path, "deluca-fig5", "--coupling", "continuous", "--tolerance", "1e-8")
    e_cs, e_me = joint_errors(cs)[1], joint_errors(me)[1]
    print(f"Fig. 5 max joint 2 error: CS {math.degrees(e_cs):.4f} deg, continuous {math.degrees(e_me):.4f} deg")
    assert abs(e_me - e_cs) < 1e-3 * e_cs
    assert abs(math.degrees(e_me) - 7.8) < 0.05


class Me:
    """One FMU as Model Exchange in FMPy, variables by name."""

    def __init__(self, name, instance, start=None):
        self.md, self.fmu, self.vr = model_exchange(name, instance, start)
        self.nx = self.md.numberOfContinuousStates
        self.x = np.zeros(self.nx)
        self.dx = np.zeros(self.nx)

    def set(self, values):
        self.fmu.setReal([self.vr[k] for k in values], list(values.values()))

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def ptr(self, a):
        return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    def states(self):
        self.fmu.getContinuousStates(self.ptr(self.x), self.nx)
        return self.x.copy()

    def at(self, t, x):
        self.fmu.setTime(t)
        if self.nx:
            self.x[:] = x
            self.fmu.setContinuousStates(self.ptr(self.x), self.nx)

    def derivatives(self):
        if self.nx:
            self.fmu.getDerivatives(self.ptr(self.dx), self.nx)
        return self.dx.copy()


def test_the_loop_in_fmpy_and_scipy_agrees_with_the_master(tmp_path):
    """The Fig. 4 loop built from the three ME FMUs in FMPy, one ODE for scipy's solve_ivp
    (RK45, tight tolerances), outputs propagated at every evaluation: arm -> controller,
    reference -> controller, controller -> arm."""
    stop = 4.0
    arm = Me("DeLucaSicilianoArm", "arm")
    ref = Me("JointTrajectory", "reference",
             {"joint[1].end": math.radians(45), "joint[2].end": math.radians(45), "travelTime": 8.0})
    ctrl = Me("InversionFeedback", "controller")
    ctrl_in = {v.name for v in ctrl.md.modelVariables if v.causality == "input"}
    measured = [n for n in arm.vr if n in ctrl_in]
    reference = [n for n in ref.vr if n + "Ref" in ctrl_in]
    torques = ["joint[1].torque", "joint[2].torque"]

    def propagate(t, x):
        arm.at(t, x)
        ref.at(t, [])
        ctrl.at(t, [])
        ctrl.set(dict(zip(measured, arm.get(measured))) | dict(zip([n + "Ref" for n in reference], ref.get(reference))))
        arm.set(dict(zip(torques, ctrl.get(torques))))

    def rhs(t, x):
        propagate(t, x)
        return arm.derivatives()

    times = np.arange(0.0, stop + 1e-9, 0.01)
    sol = solve_ivp(rhs, (0.0, stop), arm.states(), method="RK45", t_eval=times, rtol=1e-10, atol=1e-12)
    assert sol.success, sol.message
    ours = master(tmp_path, "deluca-fig4", "--coupling", "continuous", "--tolerance", "1e-10", "--stop", str(stop))
    assert len(ours) == len(times)
    angles = {name: k for k, name in enumerate(n for n in arm.vr if n.endswith(".angle"))}
    diff = max(np.max(np.abs(sol.y[angles[f"joint[{i}].angle"]] - ours[f"arm.joint[{i}].angle"])) for i in (1, 2))
    assert np.max(np.abs(ours["arm.joint[1].angle"])) > 0.1, "the arm moved"
    print(f"Fig. 4 loop, 4 s: |scipy+FMPy - flexarm continuous| = {diff:.2e} rad")
    assert diff <= 1e-6
