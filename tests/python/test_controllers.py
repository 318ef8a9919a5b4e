"""Each controller FMU driven in FMPy (FMU2Slave), its outputs compared with values computed
here from the papers' equations, independently of the Rust code."""

import math

import numpy as np
import pytest

from slave import Slave

RNG = np.random.default_rng(7)


def deluca_eq38(t, t0, T, a, b):
    """De Luca & Siciliano Eq. 38 (argument 2 pi t / T), held at the end after T."""
    tau = min(max((t - t0) / T, 0.0), 1.0)
    s = tau - math.sin(2 * math.pi * tau) / (2 * math.pi)
    ds = (1 - math.cos(2 * math.pi * tau)) / T
    dds = 2 * math.pi * math.sin(2 * math.pi * tau) / T**2
    return a + (b - a) * s, (b - a) * ds, (b - a) * dds


def quintic(t, t0, T, a, b):
    tau = min(max((t - t0) / T, 0.0), 1.0)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T
    dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2
    return a + (b - a) * s, (b - a) * ds, (b - a) * dds


@pytest.mark.parametrize("profile,start,formula", [
    (1, {}, lambda t, j: deluca_eq38(t, 0.0, 8.0, 0.0, math.radians(45))),
    (2, {"joint[1].end": math.radians(30), "joint[2].end": math.radians(-30), "travelTime": 1.0,
         "startTime": 0.5}, lambda t, j: quintic(t, 0.5, 1.0, 0.0, math.radians(30 if j == 1 else -30))),
])
def test_trajectory_matches_the_papers_profiles(profile, start, formula):
    s = Slave("JointTrajectory", start={"profile": profile, **start})
    h = 0.01
    worst = 0.0
    for _ in range(1000):
        for j in (1, 2):
            got = s.get([f"joint[{j}].angle", f"joint[{j}].rate", f"joint[{j}].acceleration"])
            want = formula(s.time, j)
            worst = max(worst, max(abs(g - w) for g, w in zip(got, want)))
        s.step(h)
    assert worst < 1e-12
    # held at the end point, at rest
    assert s.get(["joint[1].rate", "joint[1].acceleration"]) == [0.0, 0.0]
    s.close()


def test_joint_pd_is_the_pd_law():
    s = Slave("JointPD", start={"joint[1].kp": 3.0, "joint[2].kd": 0.7})
    kp, kd = [3.0, 0.04], [2.0, 0.7]
    for _ in range(20):
        x = RNG.normal(size=(2, 5))
        inputs = {}
        for j in range(2):
            inputs.update({f"joint[{j+1}].angle": x[j, 0], f"joint[{j+1}].rate": x[j, 1],
                           f"joint[{j+1}].angleRef": x[j, 2], f"joint[{j+1}].rateRef": x[j, 3],
                           f"joint[{j+1}].torqueFeedforward": x[j, 4]})
        s.set(inputs)
        u = s.get(["joint[1].torque", "joint[2].torque"])
        for j in range(2):
            want = kp[j] * (x[j, 2] - x[j, 0]) + kd[j] * (x[j, 3] - x[j, 1]) + x[j, 4]
            assert abs(u[j] - want) < 1e-14
        s.step(1e-3)
    s.close()


def khorrami_eq36(th, w, v, printed):
    """Khorrami & Zheng Eq. 36 in the nondimensional variables of Eqs. 21-25, scaled back to
    joint torques: u_1 = rho_1 L_1^3 u_1^ (Eqs. 24/26) or rho_2 L_1^3 u_1^ (Eq. 22 as printed),
    u_2 = rho_2 L_1 L_2^2 u_2^."""
    L1, L2, rho1, rho2, Ih = 0.6, 1.0, 1.1 / 0.6, 0.15, 0.847386
    J = 1 / 3 + Ih / (rho1 * L1**3) + rho2 * L2 / (rho1 * L1) + rho2 * L2**3 / (3 * rho1 * L1**3)
    rho, L = rho2 / rho1, L2 / L1
    c2, s2 = math.cos(th[1]), math.sin(th[1])
    D = np.array([[J + rho * L**2 * c2, rho * L**3 / 3 + 0.5 * rho * L**2 * c2],
                  [L / 3 + 0.5 * c2, L / 3]])
    h = np.array([-0.5 * rho * L**2 * s2 * (w[1]**2 + 2 * w[0] * w[1]), 0.5 * w[0]**2 * s2])
    uh = D @ np.asarray(v) + h
    return [(rho2 if printed else rho1) * L1**3 * uh[0], rho2 * L1 * L2**2 * uh[1]]


@pytest.mark.parametrize("scaling", [1, 2])
def test_inner_loop_is_eq_36_with_the_scaling_undone(scaling):
    s = Slave("InnerLoop", start={"scaling": scaling})
    k1, k2 = 100.0, 20.0
    for _ in range(20):
        th, w, thr, wr, ar, corr = RNG.normal(size=(6, 2))
        inputs = {}
        for j in range(2):
            i = j + 1
            inputs.update({f"joint[{i}].angle": th[j], f"joint[{i}].rate": w[j],
                           f"joint[{i}].angleRef": thr[j], f"joint[{i}].rateRef": wr[j],
                           f"joint[{i}].accelerationRef": ar[j], f"joint[{i}].w": corr[j]})
        s.set(inputs)
        v = [ar[j] - k1 * (th[j] - thr[j]) - k2 * (w[j] - wr[j]) + corr[j] for j in range(2)]
        want = khorrami_eq36(th, w, v, printed=scaling == 2)
        got = s.get(["joint[1].torque", "joint[2].torque"])
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12), (got, want)
    s.close()


def test_tip_velocity_feedback_is_static_output_feedback():
    s = Slave("TipVelocityFeedback", start={"joint[1].gain": -0.5, "joint[2].gain": -7.0,
                                           "joint[1].rateWeight": 0.3, "joint[2].rateWeight": 1.0})
    for y, w1, w2 in RNG.normal(size=(10, 3)):
        s.set({"tipVelocity": y, "joint[1].rate": w1, "joint[2].rate": w2})
        got = s.get(["joint[1].w", "joint[2].w"])
        meas = y + 0.3 * w1 + 1.0 * w2
        assert np.allclose(got, [-0.5 * meas, -7.0 * meas], rtol=1e-15)
        s.step(1e-3)
    s.close()


def deluca_state():
    names_q = ["joint[1].angle", "joint[2].angle", "link[1].mode[1].q", "link[1].mode[2].q",
               "link[2].mode[1].q", "link[2].mode[2].q"]
    names_r = ["joint[1].rate", "joint[2].rate", "link[1].mode[1].rate", "link[1].mode[2].rate",
               "link[2].mode[1].rate", "link[2].mode[2].rate"]
    q = [0.3, -0.5, 0.01, -0.002, 0.005, 0.001]
    r = [0.2, 0.1, 0.02, -0.01, 0.03, 0.005]
    return dict(zip(names_q, q)) | dict(zip(names_r, r))


def test_inversion_feedback_gives_the_plant_the_commanded_joint_acceleration():
    """Eq. 20: under Eq. 19 the joints accelerate with a of Eq. 22. Checked on the plant FMU:
    apply the controller's torque for a very short step and read the joint rates' change."""
    state = deluca_state()
    refs = {"joint[1].angleRef": 0.35, "joint[2].angleRef": -0.45, "joint[1].rateRef": 0.1,
            "joint[2].rateRef": 0.0, "joint[1].accelerationRef": 0.4, "joint[2].accelerationRef": -0.2}
    ctrl = Slave("InversionFeedback")
    ctrl.set(state | refs)
    u = ctrl.get(["joint[1].torque", "joint[2].torque"])
    kp, kd = [1.0, 4.0], [2.0, 4.0]
    a = [refs[f"joint[{i}].accelerationRef"] + kd[i - 1] * (refs[f"joint[{i}].rateRef"] - state[f"joint[{i}].rate"])
         + kp[i - 1] * (refs[f"joint[{i}].angleRef"] - state[f"joint[{i}].angle"]) for i in (1, 2)]

    def joint_acceleration(h):
        plant = Slave("DeLucaSicilianoArm", start=state | {"solver.maxStep": h / 100})
        plant.set({"joint[1].torque": u[0], "joint[2].torque": u[1]})
        plant.step(h)
        rates = plant.get(["joint[1].rate", "joint[2].rate"])
        plant.close()
        return np.array([(rates[k] - state[f"joint[{k + 1}].rate"]) / h for k in range(2)])

    # The held torque lets the acceleration drift at O(h) (joint 2 is stiffly coupled to the
    # modes: about 1e3 rad/s3); Richardson extrapolation of two steps removes that term.
    h = 2e-6
    accel = 2 * joint_acceleration(h / 2) - joint_acceleration(h)
    print(f"commanded a = {a}, plant joint acceleration = {accel}")
    assert np.allclose(accel, a, rtol=1e-5, atol=1e-6)
    ctrl.close()


def test_feedforward_equals_feedback_on_the_same_state():
    """Eq. 34 along a reference equal to the measured state and nominal deflections equal to
    the measured ones is Eq. 19 with a = theta_ref'': the two FMUs must agree."""
    state = deluca_state()
    accel = {"joint[1].accelerationRef": 0.4, "joint[2].accelerationRef": -0.2}
    refs = {"joint[1].angleRef": state["joint[1].angle"], "joint[2].angleRef": state["joint[2].angle"],
            "joint[1].rateRef": state["joint[1].rate"], "joint[2].rateRef": state["joint[2].rate"]} | accel
    fb = Slave("InversionFeedback")
    fb.set(state | refs)
    nominal = {(k[:-2] + ".qDesired" if k.endswith(".q") else k[:-5] + ".rateDesired"): v
               for k, v in state.items() if ".mode[" in k}
    ff = Slave("InversionFeedforward", start=nominal)
    ff.set({k: v for k, v in state.items() if k.startswith("joint")} | refs)
    names = ["joint[1].torque", "joint[2].torque"]
    assert np.allclose(ff.get(names), fb.get(names), rtol=1e-12, atol=1e-14)
    fb.close()
    ff.close()


def test_feedforward_at_rest_stays_at_rest():
    ff = Slave("InversionFeedforward")
    for _ in range(100):
        ff.step(1e-3)
    names = ["joint[1].torque", "joint[2].torque", "link[2].mode[1].qDesired", "link[1].mode[2].rateDesired"]
    assert ff.get(names) == [0.0] * 4
    ff.close()
