"""Reference accelerations of the URDF robots here from Pinocchio's `aba`,
written to pinocchio_aba.json for `reference/tests/urdf.rs` and
`generated/tests/solvers/urdf.rs` (so the tests need no Python).

    pip install pin==4.1.0 && python3 mechanisms/urdf/pinocchio_aba.py

For each robot, 50 seeded random states: angles in [-2, 2] rad, finger
slides in [0, 0.04] m, joint rates in [-1, 1], torques/forces in [-5, 5].

Speed conventions. Pinocchio's v and a are the joint rates and their
derivatives. flexloop's revolute speed is the child's absolute angular
velocity along the axis, U = ω_child · axis (its efficient variable), so
U = data.v[i].angular · S and U̇ = data.a[i].angular · S in joint i's frame
(the axis is fixed there, and ω's derivative is the same in the body and
in the inertial frame). Slider speeds are the joint rates in both.

Pinocchio's aba does not apply the URDF's joint damping, which flexloop
imports; it is given τ − c q̇ instead, the same load.
"""

import json
import os

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
ROBOTS = ["ur5", "panda"]
STATES = 50


def joint_axis(model, data, i):
    """Joint i's kind and the direction of its motion subspace S (angular
    for a revolute joint, linear for a prismatic one) in its own frame."""
    s = model.joints[i].shortname()
    if s.startswith("JointModelR"):
        kind = "revolute"
    elif s.startswith("JointModelP"):
        kind = "prismatic"
    else:
        raise SystemExit(f"joint type {s} is not in these robots")
    pin.computeJointJacobians(model, data, pin.neutral(model))
    column = pin.getJointJacobian(model, data, i, pin.LOCAL)[:, model.joints[i].idx_v]
    return kind, (column[3:] if kind == "revolute" else column[:3])


def robot(name, rng):
    model = pin.buildModelFromUrdf(os.path.join(HERE, f"{name}.urdf"))
    data = model.createData()
    joints = []
    for i in range(1, model.njoints):
        kind, axis = joint_axis(model, data, i)
        joints.append((model.names[i], kind, axis, model.joints[i].idx_q))
    states = []
    for _ in range(STATES):
        q = np.zeros(model.nq)
        for _, kind, _, iq in joints:
            q[iq] = rng.uniform(-2, 2) if kind == "revolute" else rng.uniform(0, 0.04)
        v = rng.uniform(-1, 1, model.nv)
        tau = rng.uniform(-5, 5, model.nv)
        a = pin.aba(model, data, q, v, tau - model.damping * v)
        pin.forwardKinematics(model, data, q, v, a)
        u, udot = [], []
        for j, (_, kind, axis, iq) in enumerate(joints, start=1):
            if kind == "revolute":
                u.append(float(data.v[j].angular @ axis))
                udot.append(float(data.a[j].angular @ axis))
            else:
                u.append(float(v[iq]))
                udot.append(float(a[iq]))
        states.append(
            {
                "q": q.tolist(),
                "v": v.tolist(),
                "u": u,
                "tau": tau.tolist(),
                "udot": udot,
                "ddq": a.tolist(),
            }
        )
    return {"joints": [j[0] for j in joints], "states": states}


def main():
    rng = np.random.default_rng(17)
    out = {
        "source": "pinocchio " + pin.__version__ + " aba, by mechanisms/urdf/pinocchio_aba.py",
        "robots": {name: robot(name, rng) for name in ROBOTS},
    }
    with open(os.path.join(HERE, "pinocchio_aba.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
