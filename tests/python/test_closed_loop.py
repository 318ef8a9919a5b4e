"""A closed loop scripted in FMPy as a user would: the De Luca & Siciliano arm, the Eq. 38
trajectory of Eq. 41 (both joints 0 -> 45 deg in T = 8 s) and the inversion feedback with the
gains of Eq. 40, Gauss-Seidel at a 1 ms communication step."""

import math

import numpy as np

from slave import Slave


def run_deluca_inversion(stop=10.0, h=1e-3, fmi=2):
    traj = Slave("JointTrajectory", fmi=fmi)
    ctrl = Slave("InversionFeedback", fmi=fmi)
    plant = Slave("DeLucaSicilianoArm", fmi=fmi)
    state = [n for n in plant.names(suffix=".angle") + plant.names(suffix=".rate") + plant.names(suffix=".q")
             if plant.vars[n].causality == "output"]
    refs = {f"joint[{i}].{a}": f"joint[{i}].{b}Ref" for i in (1, 2)
            for a, b in [("angle", "angle"), ("rate", "rate"), ("acceleration", "acceleration")]}
    l1, l2 = 0.5, 0.5
    rows = []
    for _ in range(int(round(stop / h))):
        y = dict(zip(state, plant.get(state)))
        r = dict(zip(refs, traj.get(list(refs))))
        ctrl.set(y | {refs[k]: v for k, v in r.items()})
        u = ctrl.get(["joint[1].torque", "joint[2].torque"])
        plant.set({"joint[1].torque": u[0], "joint[2].torque": u[1]})
        th_d = (r["joint[1].angle"], r["joint[2].angle"])
        rigid_tip = (l1 * math.cos(th_d[0]) + l2 * math.cos(th_d[0] + th_d[1]),
                     l1 * math.sin(th_d[0]) + l2 * math.sin(th_d[0] + th_d[1]))
        tip = plant.get(["link[2].tip.x", "link[2].tip.y"])
        rows.append((plant.time, y["joint[1].angle"] - th_d[0], y["joint[2].angle"] - th_d[1],
                     tip[0] - rigid_tip[0], tip[1] - rigid_tip[1], u[0], u[1]))
        for s in (plant, traj, ctrl):
            s.step(h)
    for s in (plant, traj, ctrl):
        s.close()
    return np.array(rows)


def window_max(res, col, a, b):
    m = (res[:, 0] >= a) & (res[:, 0] < b)
    return np.max(np.abs(res[m, col]))


def test_inversion_feedback_tracks_the_eq_41_slew():
    res = run_deluca_inversion(stop=20.0)
    max_e = [math.degrees(window_max(res, c, 0, 20)) for c in (1, 2)]
    max_tip = [100 * window_max(res, c, 0, 20) for c in (3, 4)]
    late = [math.degrees(window_max(res, c, 18, 20)) for c in (1, 2)]
    print("\nDe Luca & Siciliano Eq. 41 with inversion feedback (Eq. 40 gains), 1 ms steps:")
    print(f"  max joint errors {max_e[0]:.4f} deg, {max_e[1]:.3f} deg (paper: 0.33 deg on joint 2)")
    print(f"  max tip errors x {max_tip[0]:.2f} cm, y {max_tip[1]:.2f} cm (paper: ~2 cm on both)")
    print(f"  largest joint errors in 18-20 s: {late[0]:.5f} deg, {late[1]:.4f} deg; "
          f"max torques {np.max(np.abs(res[:, 5])):.4f}, {np.max(np.abs(res[:, 6])):.4f} N.m")
    assert np.all(np.isfinite(res))
    # The joints track the 45 deg slew of both joints ...
    assert max(max_e) < 1.0
    # ... and the residual error, left by the torque being held over each 1 ms step while the
    # deflections move, dies out with the modal damping after the motion ends (Remark 14).
    assert late[0] < 0.1 * max_e[0] and late[1] < 0.1 * max_e[1]
