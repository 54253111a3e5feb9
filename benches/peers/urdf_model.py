"""Pinocchio's model of a URDF robot, and one state, as plain text for
pinocchio_urdf.cpp, which rebuilds the model with the header-only API
(Pinocchio's compiled URDF parser would tie the timing program to the
library's build flags). Usage: urdf_model.py URDF ROBOT JSON > FILE

Lines: "joint PARENT TYPE ax ay az R00..R22 tx ty tz" per joint (TYPE as
Pinocchio's parser chose it: RX/RY/RZ/PX/PY/PZ, or RU/PU with the axis),
then "body m cx cy cz Ixx Ixy Ixz Iyy Iyz Izz" per joint (the inertia it
holds, about the centre of mass), then "q …", "v …", "tau …" and "ddq …":
the first state of the robot in mechanisms/urdf/pinocchio_aba.json and
the accelerations of the URDF's model there, which the rebuilt model must
reproduce, and "damping …", the URDF's joint damping c (that file's
accelerations are aba of τ − c v)."""
import json
import sys

import numpy as np
import pinocchio as pin

urdf, robot, data_file = sys.argv[1:4]
model = pin.buildModelFromUrdf(urdf)
data = model.createData()
pin.computeJointJacobians(model, data, pin.neutral(model))
for i in range(1, model.njoints):
    s = model.joints[i].shortname()
    kind = ("R" if s.startswith("JointModelR") else "P") + (s[-1] if s[-1] in "XYZ" else "U")
    column = pin.getJointJacobian(model, data, i, pin.LOCAL)[:, model.joints[i].idx_v]
    axis = column[3:] if kind[0] == "R" else column[:3]
    m = model.jointPlacements[i]
    print("joint", model.parents[i], kind, *axis, *m.rotation.flatten(), *m.translation)
for i in range(1, model.njoints):
    y = model.inertias[i]
    c = y.lever
    I = y.inertia
    print("body", y.mass, *c, I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2])
state = json.load(open(data_file))["robots"][robot]["states"][0]
for k in ("q", "v", "tau", "ddq"):
    print(k, *state[k])
print("damping", *model.damping)
