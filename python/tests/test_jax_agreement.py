"""JAX reverse mode (adam-robotics' JAX backend, the function bench/jax_ad.py times) against CMTM and DGC: the full
torque Jacobian by jax.jacrev and the gradient of 1/2 |tau|^2 by jax.grad agree with ours to 1e-9 (relative to
max(1, |ours|)) on the serial-arm fixture, at three states. scripts/setup.sh --peers installs JAX; without it the
test is skipped with the reason."""
import os
import sys

import numpy as np
import pytest

import cmtm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "bench"))


def test_jax_reverse_mode_agrees_with_cmtm_and_dgc():
    jax = pytest.importorskip("jax")
    pytest.importorskip("adam")
    jax.config.update("jax_enable_x64", True)
    jax.config.update("jax_platforms", "cpu")
    import jax.numpy as jnp
    from adam.jax import KinDynComputations
    from jax_ad import torque_function

    urdf = os.path.join(ROOT, "fixtures", "serial_arm.urdf")
    model = cmtm.Model.from_urdf(urdf)
    tau = torque_function(urdf, [j["name"] for j in model.joints if j["type"] != "fixed"], model.nv, jnp,
                          KinDynComputations)
    full, grad = jax.jit(jax.jacrev(tau)), jax.jit(jax.grad(lambda x: 0.5 * jnp.sum(tau(x) ** 2)))
    ws = cmtm.Workspace(model)
    cost = cmtm.Cost.parse(model, "torque")
    for seed in (1, 2, 3):
        q, dq, ddq = cmtm.random_state(model, seed)
        x = jnp.asarray(np.concatenate([q, dq, ddq]))
        ws.compute_derivatives(q, dq, ddq)
        ours_full = ws.torque_jacobian()
        ours_grad = np.concatenate(ws.dgc_gradient(cost, q, dq, ddq)[1:])
        assert np.max(np.abs(np.asarray(full(x)) - ours_full)) <= 1e-9 * max(1.0, np.max(np.abs(ours_full)))
        assert np.max(np.abs(np.asarray(grad(x)) - ours_grad)) <= 1e-9 * max(1.0, np.max(np.abs(ours_grad)))
