#!/usr/bin/env python3
"""Load a URDF, compute its torque Jacobian and a DGC gradient, and plot how both scale with the number of joints.

Usage: torque_jacobian.py [ROBOT.urdf] [OUT_DIR]   (defaults: fixtures/serial_arm.urdf, the current directory)
"""
import os
import sys
import time

import numpy as np

import cmtm

here = os.path.dirname(os.path.abspath(__file__))
urdf = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "fixtures", "serial_arm.urdf")
out = sys.argv[2] if len(sys.argv) > 2 else "."

model = cmtm.Model.from_urdf(urdf)
q, dq, ddq = cmtm.random_state(model, seed=1)
ws = cmtm.Workspace(model)
ws.compute_derivatives(q, dq, ddq)
J = ws.torque_jacobian()  # nv x 3 nv: d tau / d[q, dq, ddq]
print(f"{model.name}: nv = {model.nv}, |d tau/dq| = {np.linalg.norm(J[:, :model.nv]):.4g}")
cost = cmtm.Cost.parse(model, "torque")  # 1/2 |tau|^2
value, g_q, g_dq, g_ddq = ws.dgc_gradient(cost, q, dq, ddq)
print(f"cost {value:.6g}, |gradient| = {np.linalg.norm(np.concatenate([g_q, g_dq, g_ddq])):.4g}")


def seconds(f, repeat=50):
    f()
    t0 = time.perf_counter()
    for _ in range(repeat):
        f()
    return (time.perf_counter() - t0) / repeat


sizes, jac, grad = [5, 10, 20, 40, 80], [], []
for n in sizes:
    m = cmtm.generate(f"serial:{n}")
    x = cmtm.random_state(m, 1)
    w = cmtm.Workspace(m)
    c = cmtm.Cost.parse(m, "torque")
    jac.append(seconds(lambda: (w.compute_derivatives(*x), w.torque_jacobian())))
    grad.append(seconds(lambda: w.dgc_gradient(c, *x)))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(6, 4))
ax.loglog(sizes, [1e6 * t for t in jac], "o-", label="full torque Jacobian (CMTM)")
ax.loglog(sizes, [1e6 * t for t in grad], "s-", label="gradient of 1/2 |tau|^2 (DGC)")
ax.set_xlabel("joints N (serial:N)")
ax.set_ylabel("time per call from Python [us]")
ax.legend()
fig.tight_layout()
path = os.path.join(out, "python_scaling.png")
fig.savefig(path, dpi=100)
print(f"wrote {path}")
