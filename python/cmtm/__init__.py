"""CMTM: analytical derivatives of robot kinematics and dynamics (Ayusawa & Yoshida, IJRR 2018).

    import cmtm
    model = cmtm.Model.from_urdf("robot.urdf")
    q, dq, ddq = cmtm.random_state(model, seed=1)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    J = ws.torque_jacobian()          # nv x 3 nv: d tau / d[q, dq, ddq]
"""
from ._cmtm import Cost, Model, Workspace, generate, random_state

__all__ = ["Cost", "Model", "Workspace", "generate", "random_state"]
