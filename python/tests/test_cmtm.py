"""The Python module against the command line (bitwise), against finite differences computed here, and against
Pinocchio's Python module; bad input raises ValueError naming the argument."""
import json
import os
import subprocess

import numpy as np
import pytest

import cmtm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("CMTM_BENCH", os.path.join(ROOT, "build", "cli", "cmtm-bench"))


def fd_torque_jacobian(model, q, dq, ddq, step=1e-6):
    """Central differences of tau w.r.t. [q | dq | ddq] (coordinate joints only: q moves additively)."""
    ws = cmtm.Workspace(model)
    cols = []
    for part in range(3):
        for k in range(model.nv):
            values = []
            for sign in (1.0, -1.0):
                x = [q.copy(), dq.copy(), ddq.copy()]
                x[part][k] += sign * step
                ws.compute_derivatives(*x)
                values.append(ws.tau())
            cols.append((values[0] - values[1]) / (2 * step))
    return np.column_stack(cols)


@pytest.mark.parametrize("spec", ["serial:6", "humanoid", "spherical:3"])
def test_torque_jacobian_equals_eval_bitwise(spec, tmp_path):
    model = cmtm.generate(spec)
    q, dq, ddq = cmtm.random_state(model, 3)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    out = tmp_path / "eval.json"
    subprocess.run([BIN, "eval", "--model", spec, "--seed", "3", "--quantity", "torque", "--out", str(out)], check=True)
    e = json.loads(out.read_text())
    J = np.hstack([np.array(e["d_q"]), np.array(e["d_dq"]), np.array(e["d_ddq"])])
    assert np.array_equal(ws.torque_jacobian(), J)
    assert np.array_equal(ws.tau(), np.array(e["value"]))


@pytest.mark.parametrize("quantity,getter", [
    ("link:l_sole", lambda ws: ws.link_jacobian("l_sole")),
    ("link-world:r_hand", lambda ws: ws.link_world_jacobian("r_hand")),
    ("inertial-force:l_shank", lambda ws: ws.inertial_force_jacobian("l_shank")),
    ("joint-force:r_thigh_joint", lambda ws: ws.joint_force_jacobian("r_thigh_joint")),
    ("wrench", lambda ws: ws.wrench_jacobian()),
    ("zmp:0.05", lambda ws: ws.zmp_jacobian(0.05)),
])
def test_every_getter_equals_eval_bitwise(quantity, getter, tmp_path):
    model = cmtm.generate("humanoid")
    q, dq, ddq = cmtm.random_state(model, 3)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    out = tmp_path / "eval.json"
    subprocess.run([BIN, "eval", "--model", "humanoid", "--seed", "3", "--quantity", quantity, "--out", str(out)], check=True)
    e = json.loads(out.read_text())
    J = np.hstack([np.array(e["d_q"]), np.array(e["d_dq"]), np.array(e["d_ddq"])])
    assert np.array_equal(getter(ws), J)
    assert np.array_equal(ws.quantity(quantity)[0], np.array(e["value"]))


@pytest.mark.parametrize("spec", ["serial:5", "tree:8", "humanoid"])
def test_torque_jacobian_matches_finite_differences(spec):
    model = cmtm.generate(spec)
    q, dq, ddq = cmtm.random_state(model, 4)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    J = ws.torque_jacobian()
    fd = fd_torque_jacobian(model, q, dq, ddq)
    assert np.abs(J - fd).max() <= 1e-6 * max(1.0, np.abs(J).max())
    joint = model.joints[-1]["name"]
    row = ws.torque_row(joint)
    v = model.joints[-1]["v_index"]
    assert np.allclose(row, J[v:v + model.joints[-1]["nv"]], rtol=0, atol=1e-12 * max(1.0, np.abs(J).max()))


def test_dgc_gradient_matches_finite_differences_of_its_cost():
    model = cmtm.generate("humanoid")
    q, dq, ddq = cmtm.random_state(model, 5)
    cost = cmtm.Cost.parse(model, "torque*0.01,zmp:0,0.05*10")
    ws = cmtm.Workspace(model)
    value, gq, gdq, gddq = ws.dgc_gradient(cost, q, dq, ddq)
    g = np.concatenate([gq, gdq, gddq])
    step, fd = 1e-6, []
    for part in range(3):
        for k in range(model.nv):
            v = []
            for sign in (1.0, -1.0):
                x = [q.copy(), dq.copy(), ddq.copy()]
                x[part][k] += sign * step
                v.append(ws.dgc_gradient(cost, *x)[0])
            fd.append((v[0] - v[1]) / (2 * step))
    assert np.isfinite(value)
    assert np.abs(g - np.array(fd)).max() <= 1e-6 * max(1.0, np.abs(g).max())


def test_torque_jacobian_matches_pinocchio():
    pin = pytest.importorskip("pinocchio")

    path = os.path.join(ROOT, ".venv", "lib", "python3.11", "site-packages", "cmeel.prefix", "share",  # the peers
                        "example-robot-data", "robots", "ur_description", "urdf", "ur5_robot.urdf")
    if not os.path.exists(path):
        pytest.skip("example-robot-data not installed")
    model = cmtm.Model.from_urdf(path)
    pmodel = pin.buildModelFromUrdf(path)
    pdata = pmodel.createData()
    q, dq, ddq = cmtm.random_state(model, 6)
    # Both order the joints of this serial arm root to tip; check the names to be sure.
    assert [j["name"] for j in model.joints] == list(pmodel.names)[1:]
    pin.computeRNEADerivatives(pmodel, pdata, q, dq, ddq)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    theirs = np.hstack([pdata.dtau_dq, pdata.dtau_dv, pdata.M])
    theirs[:, 2 * model.nv:] = np.triu(pdata.M) + np.triu(pdata.M, 1).T  # Pinocchio fills M's upper triangle
    assert np.abs(ws.torque_jacobian() - theirs).max() <= 1e-9 * max(1.0, np.abs(theirs).max())


def test_bad_input_raises_value_error_naming_the_argument():
    model = cmtm.generate("serial:3")
    q, dq, ddq = cmtm.random_state(model, 1)
    ws = cmtm.Workspace(model)
    with pytest.raises(ValueError, match="q: expected 3 entries, got 2"):
        ws.compute_derivatives(q[:2], dq, ddq)
    with pytest.raises(ValueError, match="ddq: has a NaN"):
        ws.compute_derivatives(q, dq, np.array([0.0, np.nan, 0.0]))
    with pytest.raises(ValueError, match="compute_derivatives"):
        cmtm.Workspace(model).torque_jacobian()
    ws.compute_derivatives(q, dq, ddq)
    with pytest.raises(ValueError, match="no moving joint named 'elbow'"):
        ws.torque_row("elbow")
    with pytest.raises(ValueError, match="no link or frame named .nowhere."):
        ws.link_jacobian("nowhere")
    with pytest.raises(ValueError, match="torqe"):
        cmtm.Cost.parse(model, "torqe")
    with pytest.raises(ValueError):
        cmtm.generate("serial:-2")
    with pytest.raises(ValueError, match="no_such.urdf"):
        cmtm.Model.from_urdf("no_such.urdf")


def test_example_runs(tmp_path):
    pytest.importorskip("matplotlib")
    example = os.path.join(ROOT, "examples", "python", "torque_jacobian.py")
    run = subprocess.run([os.sys.executable, example, os.path.join(ROOT, "fixtures", "serial_arm.urdf"), str(tmp_path)],
                         capture_output=True, text=True, env=dict(os.environ))
    assert run.returncode == 0, run.stderr
    assert "cost" in run.stdout
    assert (tmp_path / "python_scaling.png").stat().st_size > 0
