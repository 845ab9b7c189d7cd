"""JAX reverse mode (adam-robotics' JAX backend, the function bench/jax_ad.py times) against CMTM and DGC: the full
torque Jacobian by jax.jacrev and the gradient of 1/2 |tau|^2 by jax.grad agree with ours to 1e-9 (relative to
max(1, |ours|)) on the serial-arm fixture, at three states. scripts/setup.sh --peers installs JAX; without it the
test is skipped with the reason."""
import os
import sys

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
    from jax_ad import agreement, torque_function

    urdf = os.path.join(ROOT, "fixtures", "serial_arm.urdf")
    model = cmtm.Model.from_urdf(urdf)
    tau = torque_function(urdf, [j["name"] for j in model.joints if j["type"] != "fixed"], model.nv, jnp,
                          KinDynComputations)
    full, grad = jax.jit(jax.jacrev(tau)), jax.jit(jax.grad(lambda x: 0.5 * jnp.sum(tau(x) ** 2)))
    err_full, err_grad = agreement(model, full, grad, jnp, cmtm)
    assert err_full <= 1e-9, err_full
    assert err_grad <= 1e-9, err_grad
