"""The arm's result must not depend on the last bits of the communication step an importer
passes. libcosim keeps time in integer nanoseconds and converts each point to seconds,
OMSimulator accumulates t + h: both hand the FMU steps like 0.0010000000000000009 where 1 ms
was meant. Before the sub-step count took rounding into account, such a step cost a second RK4
sub-step and the closed loop drifted."""

import math

import numpy as np
import pytest

from conftest import PLANTS
from slave import Slave

STEPS = 2000
H = 1e-3


def torques(t):
    return [0.02 * math.sin(2.0 * t), 0.004 * math.cos(3.0 * t)]


def run(name, points):
    """Steps the arm through the communication points `points` (seconds) with a torque held
    over each step, and returns every state output after every step."""
    arm = Slave(name)
    states = arm.names(suffix=".angle") + arm.names(suffix=".rate") + arm.names(suffix=".q")
    u = [arm.vars[f"joint[{i}].torque"].valueReference for i in (1, 2)]
    out = []
    for t0, t1 in zip(points[:-1], points[1:]):
        arm.fmu.setReal(u, torques(t0))
        arm.fmu.doStep(currentCommunicationPoint=t0, communicationStepSize=t1 - t0)
        out.append(arm.get(states))
    arm.close()
    return np.array(out)


def exact_points():
    """What our master and FMPy pass: start + k h."""
    return [k * H for k in range(STEPS + 1)]


def nanosecond_points():
    """What libcosim passes: an integer count of nanoseconds converted to seconds at every
    point, so each step is t_{k+1} - t_k of those doubles."""
    return [(k * 1_000_000) * 1e-9 for k in range(STEPS + 1)]


def ulp_points():
    """Every step a few ulps longer than 1 ms (OMSimulator's accumulated time)."""
    h = H
    for _ in range(4):
        h = math.nextafter(h, 1.0)
    return [k * h for k in range(STEPS + 1)]


@pytest.mark.parametrize("name", PLANTS)
@pytest.mark.parametrize("points", [nanosecond_points, ulp_points])
def test_steps_off_by_rounding_give_the_same_result(name, points):
    p = points()
    steps = np.diff(p)
    # The test is only meaningful if some steps really are longer than solver.maxStep = 1 ms.
    assert np.count_nonzero(steps > H) > STEPS // 10, "no step exceeds 1 ms: nothing tested"
    reference = run(name, exact_points())
    other = run(name, p)
    assert np.all(np.isfinite(other))
    assert np.max(np.abs(other - reference)) <= 1e-12, np.max(np.abs(other - reference))
    # And the trajectory moved: equality of two resting arms proves nothing.
    assert np.max(np.abs(reference)) > 1e-3


@pytest.mark.parametrize("name", PLANTS)
def test_a_step_of_two_max_steps_is_not_three(name):
    """2 ms plus an ulp is two sub-steps of 1 ms: equal to two 1 ms communication steps
    (with the same held torque) to rounding."""
    two = math.nextafter(2 * H, 1.0)
    a = Slave(name)
    b = Slave(name)
    u = [a.vars[f"joint[{i}].torque"].valueReference for i in (1, 2)]
    states = a.names(suffix=".rate")
    for k in range(200):
        t = k * 2 * H
        for s in (a, b):
            s.fmu.setReal(u, torques(t))
        a.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=two)
        b.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        b.fmu.doStep(currentCommunicationPoint=t + H, communicationStepSize=H)
    # RK4 over [t, t + 2 ms] in two sub-steps is two RK4 steps of 1 ms: same arithmetic
    # up to the ulp in the step.
    diff = np.max(np.abs(np.array(a.get(states)) - np.array(b.get(states))))
    assert diff <= 1e-12, diff
    a.close()
    b.close()
