"""States, torques and torque Jacobians of a cmtm Model in the vectors of a Pinocchio model of the same robot.

Two differences, both handled here:

* Joint conventions. Our rotation-vector ("coordinate") spherical and free joints have q = phi (and [p; phi]),
  dq = d(phi)/dt; Pinocchio's have unit quaternions [x, y, z, w] and the child-frame joint velocity v = S(q) dq,
  acceleration S ddq + Sdot dq and force f with tau = S^T f (cmtm.to_tangent_state). Our quaternion (":tangent")
  joints and Model.from_urdf(..., floating_base=True)'s free joint already follow Pinocchio's conventions.
  Pinocchio's unbounded (URDF "continuous") joints store (cos theta, sin theta); ours the angle theta.
* Joint order. Pinocchio orders joints depth first as it parsed them; ours may differ. Joints are matched by name
  (a free joint at the root is "root_joint" on both sides).

The Pinocchio model is read only through its attributes (names, joints[i].idx_q / idx_v / nq / nv, nq, nv), so
this module does not import pinocchio.
"""
import numpy as np

from ._cmtm import from_tangent_state, from_tangent_torque, to_tangent_state, to_tangent_torque


class PinocchioMap:
    """The map between a cmtm Model's vectors and those of a Pinocchio model of the same robot.

    pm = cmtm.pinocchio.PinocchioMap(model, pin_model)
    q_pin, v_pin, a_pin = pm.state_to_pinocchio(q, dq, ddq)
    """

    def __init__(self, model, pin_model):
        self.model = model
        if pin_model.nv != model.nv:
            raise ValueError(f"pin_model: nv = {pin_model.nv}, but model '{model.name}' has nv = {model.nv}")
        names = list(pin_model.names)
        self._joints = []  # (tangent q index, tangent nq, pin q index, our v index, pin v index, nv, unbounded)
        self.velocity_index = np.zeros(model.nv, dtype=int)  # Pinocchio's index of each of our velocity coordinates
        for j in model.joints:
            if j["name"] not in names:
                raise ValueError(f"pin_model: no joint named '{j['name']}' (its joints: {', '.join(names[1:])})")
            pj = pin_model.joints[names.index(j["name"])]
            unbounded = pj.nq == 2 and pj.nv == 1
            if pj.nv != j["nv"] or (pj.nq != j["tangent_nq"] and not unbounded):
                raise ValueError(f"pin_model: joint '{j['name']}' has nq = {pj.nq}, nv = {pj.nv}; "
                                 f"ours is {j['type']} with nv = {j['nv']}")
            self._joints.append((j["tangent_q_index"], j["tangent_nq"], pj.idx_q, j["v_index"], pj.idx_v, j["nv"], unbounded))
            self.velocity_index[j["v_index"]:j["v_index"] + j["nv"]] = np.arange(pj.idx_v, pj.idx_v + pj.nv)
        self._pin_nq = pin_model.nq
        # Joints whose S is not the identity: a Jacobian's q and dq columns need the chain rule through J_r there.
        self.identity_subspaces = all(j["parameterization"] == "tangent" or j["type"] in ("revolute", "prismatic")
                                      for j in model.joints)

    def _velocity_to_pinocchio(self, x):
        out = np.zeros(self.model.nv)
        out[self.velocity_index] = x
        return out

    def _velocity_from_pinocchio(self, x, name):
        x = np.asarray(x, dtype=float)
        if x.shape != (self.model.nv,):
            raise ValueError(f"{name}: expected {self.model.nv} entries (pin_model.nv), got shape {x.shape}")
        return x[self.velocity_index].copy()

    def configuration_to_pinocchio(self, q):
        """Pinocchio's q (pin_model.nq) of our q."""
        z = np.zeros(self.model.nv)
        return self.state_to_pinocchio(q, z, z)[0]

    def state_to_pinocchio(self, q, dq, ddq):
        """(q, v, a) in Pinocchio's vectors of our (q, dq, ddq)."""
        qt, v, a = to_tangent_state(self.model, q, dq, ddq)
        qp = np.zeros(self._pin_nq)
        for at, n, pq, _, _, _, unbounded in self._joints:
            if unbounded:
                qp[pq], qp[pq + 1] = np.cos(qt[at]), np.sin(qt[at])
            else:
                qp[pq:pq + n] = qt[at:at + n]
        return qp, self._velocity_to_pinocchio(v), self._velocity_to_pinocchio(a)

    def state_from_pinocchio(self, q, v, a):
        """Our (q, dq, ddq) of Pinocchio's (q, v, a)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self._pin_nq,):
            raise ValueError(f"q: expected {self._pin_nq} entries (pin_model.nq), got shape {q.shape}")
        qt = np.zeros(self.model.tangent_nq)
        for at, n, pq, _, _, _, unbounded in self._joints:
            if unbounded:
                qt[at] = np.arctan2(q[pq + 1], q[pq])
            else:
                qt[at:at + n] = q[pq:pq + n]
        return from_tangent_state(self.model, qt, self._velocity_from_pinocchio(v, "v"),
                                  self._velocity_from_pinocchio(a, "a"))

    def torque_to_pinocchio(self, q, tau):
        """Pinocchio's generalized forces of our torques tau at our configuration q."""
        return self._velocity_to_pinocchio(to_tangent_torque(self.model, q, tau))

    def torque_from_pinocchio(self, q, tau):
        """Our torques of Pinocchio's generalized forces tau at our configuration q."""
        return from_tangent_torque(self.model, q, self._velocity_from_pinocchio(tau, "tau"))

    def torque_jacobian_to_pinocchio(self, jacobian):
        """Our torque Jacobian (nv x 3 nv) as Pinocchio's [dtau_dq | dtau_dv | M] (rows and columns reordered).

        Only for models whose joint subspaces are the identity (revolute, prismatic and quaternion joints): with
        rotation-vector joints the q and dq columns differ by the chain rule through J_r(phi)."""
        if not self.identity_subspaces:
            raise ValueError("torque_jacobian_to_pinocchio: the model has rotation-vector joints; load it with "
                             "quaternion (':tangent') joints to compare Jacobians column by column")
        nv = self.model.nv
        jacobian = np.asarray(jacobian, dtype=float)
        if jacobian.shape != (nv, 3 * nv):
            raise ValueError(f"jacobian: expected shape ({nv}, {3 * nv}), got {jacobian.shape}")
        cols = np.concatenate([self.velocity_index + k * nv for k in range(3)])
        out = np.zeros_like(jacobian)
        out[np.ix_(self.velocity_index, cols)] = jacobian
        return out
