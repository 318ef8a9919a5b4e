"""The Model Exchange interface of every packaged FMU, in FMPy: validation, simulation with
FMPy's CVode, and the arm's right-hand side against its own Co-Simulation step."""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import ALL, PLANTS, fmu_path


@pytest.mark.parametrize("name", ALL)
def test_validates_and_simulates_as_model_exchange(name):
    path = fmu_path(name)
    assert validate_fmu(str(path)) == []
    md = read_model_description(path)
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    r = simulate_fmu(path, fmi_type="ModelExchange", stop_time=1.0, output_interval=0.01)
    assert len(r) == 101
    for col in r.dtype.names:
        assert np.all(np.isfinite(r[col])), col


def torque(stop):
    """Constant torques: held over a communication step or interpolated by FMPy's ME input,
    the same signal, so that the two interfaces are compared and not two input treatments."""
    t = np.array([0.0, stop])
    u = np.zeros(2, dtype=[("time", float), ("joint[1].torque", float), ("joint[2].torque", float)])
    u["time"] = t
    u["joint[1].torque"] = 0.02
    u["joint[2].torque"] = -0.004
    return u


ANGLES = ["joint[1].angle", "joint[2].angle"]


def model_exchange(name, stop, rtol):
    return simulate_fmu(fmu_path(name), fmi_type="ModelExchange", input=torque(stop), stop_time=stop,
                        relative_tolerance=rtol, output_interval=0.01, output=ANGLES)


@pytest.mark.parametrize("name", PLANTS)
def test_the_arm_in_model_exchange_equals_its_co_simulation(name):
    """10 s of the arm spun up by a constant torque (a nonlinear motion through several
    radians): CVode on the ME interface against the CS step at RK4 with 0.1 ms sub-steps.
    The difference is CVode's: it shrinks with CVode's tolerance."""
    stop = 10.0
    cs = simulate_fmu(fmu_path(name), fmi_type="CoSimulation", input=torque(stop), stop_time=stop,
                      output_interval=0.01, start_values={"solver.maxStep": 1e-4}, output=ANGLES)
    assert np.max(np.abs(cs["joint[1].angle"])) > 1.0, "the arm moved through a large angle"
    diff = {}
    for rtol in (1e-8, 1e-10):
        me = model_exchange(name, stop, rtol)
        assert len(me) == len(cs)
        diff[rtol] = max(np.max(np.abs(me[a] - cs[a])) for a in ANGLES)
    print(f"{name}: |ME - CS| = {diff[1e-8]:.2e} rad at rtol 1e-8, {diff[1e-10]:.2e} at rtol 1e-10")
    assert diff[1e-10] <= 1e-6
    assert diff[1e-10] < diff[1e-8] / 5, "the difference converges with CVode's tolerance"


@pytest.mark.parametrize("name", PLANTS)
def test_the_implicit_solvers_agree_with_rk4(name):
    """solver.method = 3 (ROS2) and 4 (RODAS3), the implicit options for arms with many modes,
    both with the exact Jacobian, against RK4 at 0.1 ms, 5 s of the spun-up arm."""
    stop = 5.0
    runs = {}
    implicit = {"solver.tolerance": 1e-7, "solver.maxStep": 0.01}
    for method, extra in ((1, {"solver.maxStep": 1e-4}), (3, implicit), (4, implicit)):
        runs[method] = simulate_fmu(fmu_path(name), fmi_type="CoSimulation", input=torque(stop), stop_time=stop,
                                    output_interval=0.01, start_values={"solver.method": method, **extra},
                                    output=ANGLES)
    for method in (3, 4):
        diff = max(np.max(np.abs(runs[1][a] - runs[method][a])) for a in ANGLES)
        print(f"{name}: |method {method} - RK4| = {diff:.2e} rad")
        assert diff < 1e-5


def test_geometric_stiffening_in_both_interfaces():
    """link[2].geometricStiffening on the Khorrami arm driven hard (joint 1 spun up to several
    rad/s): the forearm deflects less than without (the foreshortening stiffens it), and
    FMPy's CVode through Model Exchange agrees with the Co-Simulation step."""
    stop, tau = 3.0, 2.0
    u = np.array([(0.0, tau, 0.0), (stop, tau, 0.0)],
                 dtype=[("time", float), ("joint[1].torque", float), ("joint[2].torque", float)])
    out = ["link[2].tip.deflection", "joint[1].rate"]
    path = fmu_path("KhorramiZhengArm")
    runs = {}
    for on in (False, True):
        start = {"link[2].geometricStiffening": on, "solver.method": 2, "solver.tolerance": 1e-10,
                 "solver.maxStep": 1e-3}
        runs[on] = simulate_fmu(path, fmi_type="CoSimulation", input=u, stop_time=stop, output_interval=1e-3,
                                start_values=start, output=out)
    diff = {}
    for rtol in (1e-8, 1e-10):
        me = simulate_fmu(path, fmi_type="ModelExchange", input=u, stop_time=stop, output_interval=1e-3,
                          start_values={"link[2].geometricStiffening": True}, output=out, relative_tolerance=rtol)
        diff[rtol] = np.abs(me["link[2].tip.deflection"] - runs[True]["link[2].tip.deflection"]).max()
    assert runs[True]["joint[1].rate"].max() > 3.0, "the arm spins up"
    soft, stiff = (np.abs(runs[k]["link[2].tip.deflection"]).max() for k in (False, True))
    print(f"max forearm tip deflection: {soft:.4f} m without stiffening, {stiff:.4f} m with")
    assert stiff < soft
    # The CS step is converged (1e-10 vs 1e-12: 2e-9 m); CVode's error shrinks with its tolerance.
    print(f"|ME - CS|: {diff[1e-8]:.1e} m at rtol 1e-8, {diff[1e-10]:.1e} m at 1e-10")
    assert diff[1e-10] < 1e-5 and diff[1e-10] < diff[1e-8] / 5
