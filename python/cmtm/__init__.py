"""CMTM: analytical derivatives of robot kinematics and dynamics (Ayusawa & Yoshida, IJRR 2018).

    import cmtm
    model = cmtm.Model.from_urdf("robot.urdf")
    q, dq, ddq = cmtm.random_state(model, seed=1)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    J = ws.torque_jacobian()          # nv x 3 nv: d tau / d[q, dq, ddq]

cmtm.pinocchio converts states and torques to and from a Pinocchio model's vectors.
"""
from ._cmtm import (Batch, Cost, best_start, IdentificationScenario, Model, MotionProblem, MotionScenario, Workspace, __version__, build_info,
                    from_tangent_state, from_tangent_torque, generate, optimize_identification, optimize_motion,
                    random_state, reference_gradient, reference_jacobian, to_tangent_state, to_tangent_torque)

__all__ = ["Batch", "Cost", "best_start", "IdentificationScenario", "Model", "MotionProblem", "MotionScenario", "Workspace", "__version__", "build_info", "from_tangent_state",
           "from_tangent_torque", "generate", "optimize_identification", "optimize_motion", "random_state", "reference_gradient",
           "reference_jacobian", "to_tangent_state", "to_tangent_torque"]
