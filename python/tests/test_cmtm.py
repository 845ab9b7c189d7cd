"""The Python module against the command line (bitwise), against finite differences computed here, and against
Pinocchio's Python module; bad input raises ValueError naming the argument."""
import glob
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import cmtm
import cmtm.pinocchio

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


def test_hessian_matches_differences_of_the_dgc_gradient():
    """H v by forward over reverse against central differences of DGC's gradient (a model of hinges: its q moves
    additively, so differences of the gradient are the Hessian's chart); the Hessians are symmetric and agree with
    the products; the torque Hessian's ddq-ddq block is zero."""
    model = cmtm.generate("tree:8")
    q, dq, ddq = cmtm.random_state(model, 7)
    nv = model.nv
    cost = cmtm.Cost.parse(model, "torque*0.01,zmp:0,0.05*10")
    ws = cmtm.Workspace(model)
    v = np.random.default_rng(8).uniform(-1, 1, 3 * nv)
    value, Hv = ws.hessian_vector(cost, q, dq, ddq, v)
    assert value == pytest.approx(ws.dgc_gradient(cost, q, dq, ddq)[0], rel=1e-12)
    step, g = 1e-6, []
    for sign in (1.0, -1.0):
        x = [q + sign * step * v[:nv], dq + sign * step * v[nv:2 * nv], ddq + sign * step * v[2 * nv:]]
        g.append(np.concatenate(ws.dgc_gradient(cost, *x)[1:]))
    fd = (g[0] - g[1]) / (2 * step)
    assert np.abs(Hv - fd).max() <= 1e-5 * max(1.0, np.abs(Hv).max())
    H = ws.cost_hessian(cost, q, dq, ddq)
    assert H.shape == (3 * nv, 3 * nv) and np.array_equal(H, H.T)
    assert np.abs(H @ v - Hv).max() <= 1e-10 * max(1.0, np.abs(Hv).max())
    lam = np.random.default_rng(9).uniform(-1, 1, nv)
    T = ws.torque_hessian(lam, q, dq, ddq)
    assert np.array_equal(T, T.T) and not T[2 * nv:, 2 * nv:].any()
    tv, THv = ws.torque_hessian_vector(lam, q, dq, ddq, v)
    assert np.abs(T @ v - THv).max() <= 1e-10 * max(1.0, np.abs(THv).max())
    with pytest.raises(ValueError):
        ws.hessian_vector(cost, q, dq, ddq, v[:-1])


def test_torque_tensors_contract_to_the_torque_hessian():
    """The four tensors contracted with lambda are the blocks of torque_hessian (an independent assembly: one Hessian
    per torque against one for lambda)."""
    model = cmtm.generate("tree:8")
    q, dq, ddq = cmtm.random_state(model, 11)
    nv = model.nv
    lam = np.random.default_rng(12).uniform(-1, 1, nv)
    ws = cmtm.Workspace(model)
    qq, vv, qv, aq = ws.torque_tensors(q, dq, ddq)
    assert qq.shape == (nv, nv, nv)
    H = ws.torque_hessian(lam, q, dq, ddq)
    scale = max(1.0, np.abs(H).max())
    for block, rows, cols in ((qq, slice(0, nv), slice(0, nv)), (vv, slice(nv, 2 * nv), slice(nv, 2 * nv)),
                              (qv, slice(0, nv), slice(nv, 2 * nv))):
        assert np.abs(np.einsum("i,ijk->jk", lam, block) - H[rows, cols]).max() <= 1e-12 * scale
    assert np.abs(np.einsum("i,ijk->jk", lam, aq) - H[2 * nv:, :nv]).max() <= 1e-12 * scale
    # dM/dq against differences of the mass matrix (the torque Jacobian's ddq block) along q_k.
    k, step = 3, 1e-6
    M = []
    for sign in (1.0, -1.0):
        x = q.copy()
        x[k] += sign * step
        ws.compute_derivatives(x, dq, ddq)
        M.append(ws.torque_jacobian()[:, 2 * nv:])
    assert np.abs((M[0] - M[1]) / (2 * step) - aq[:, :, k]).max() <= 1e-6 * max(1.0, np.abs(aq).max())


def test_batch_hessian_vectors_equal_the_single_products_bitwise():
    model = cmtm.generate("humanoid:tangent")
    B, nv = 7, model.nv
    rng = np.random.default_rng(10)
    states = [cmtm.random_state(model, 20 + b) for b in range(B)]
    Q, DQ, DDQ = (np.array([s[i] for s in states]) for i in range(3))
    V = rng.uniform(-1, 1, (B, 3 * nv))
    cost = "torque*0.01,position:l_sole:0.1,0,0"
    ws = cmtm.Workspace(model)
    for threads in (1, 2):
        values, products = cmtm.Batch(model, threads=threads).cost_hessian_vectors(Q, DQ, DDQ, cost, V)
        for b in range(B):
            value, Hv = ws.hessian_vector(cmtm.Cost.parse(model, cost), Q[b], DQ[b], DDQ[b], V[b])
            assert values[b] == value and np.array_equal(products[b], Hv)
    V[3, 2] = np.nan
    with pytest.raises(ValueError, match="state 3"):
        cmtm.Batch(model, threads=2).cost_hessian_vectors(Q, DQ, DDQ, cost, V)


def robot_path(relative):
    """A URDF of example-robot-data in .venv (installed with the peers), or skip."""
    found = glob.glob(os.path.join(ROOT, ".venv", "lib", "python3*", "site-packages", "cmeel.prefix", "share",
                                   "example-robot-data", "robots", relative))
    if not found:
        pytest.skip("example-robot-data not installed")
    return found[0]


def pinocchio_torque_jacobian(pin, pmodel, pdata, q, v, a):
    pin.computeRNEADerivatives(pmodel, pdata, q, v, a)
    M = np.triu(pdata.M) + np.triu(pdata.M, 1).T  # Pinocchio fills M's upper triangle
    return pdata.tau.copy(), np.hstack([pdata.dtau_dq, pdata.dtau_dv, M])


def test_torque_jacobian_matches_pinocchio():
    pin = pytest.importorskip("pinocchio")
    path = robot_path("ur_description/urdf/ur5_robot.urdf")
    model = cmtm.Model.from_urdf(path)
    pmodel = pin.buildModelFromUrdf(path)
    q, dq, ddq = cmtm.random_state(model, 6)
    # Both order the joints of this serial arm root to tip; check the names to be sure.
    assert [j["name"] for j in model.joints] == list(pmodel.names)[1:]
    _, theirs = pinocchio_torque_jacobian(pin, pmodel, pmodel.createData(), q, dq, ddq)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    assert np.abs(ws.torque_jacobian() - theirs).max() <= 1e-9 * max(1.0, np.abs(theirs).max())


# Floating robots of example-robot-data as Pinocchio loads them (free flyer, its own joint order; pr2 has URDF
# continuous joints, which Pinocchio stores as (cos, sin)), through cmtm.pinocchio's map.
@pytest.mark.parametrize("relative", ["talos_data/robots/talos_full_v2.urdf", "solo_description/robots/solo12.urdf",
                                      "pr2_description/urdf/pr2.urdf"])
def test_floating_robots_match_pinocchio_through_the_map(relative):
    pin = pytest.importorskip("pinocchio")
    path = robot_path(relative)
    model = cmtm.Model.from_urdf(path, floating_base=True)
    pmodel = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    pdata = pmodel.createData()
    pm = cmtm.pinocchio.PinocchioMap(model, pmodel)
    ws = cmtm.Workspace(model)
    for seed in (2, 3):
        q, dq, ddq = cmtm.random_state(model, seed)
        qp, vp, ap = pm.state_to_pinocchio(q, dq, ddq)
        tau, theirs = pinocchio_torque_jacobian(pin, pmodel, pdata, qp, vp, ap)
        ws.compute_derivatives(q, dq, ddq)
        assert np.abs(pm.torque_to_pinocchio(q, ws.tau()) - tau).max() <= 1e-9 * max(1.0, np.abs(tau).max())
        J = pm.torque_jacobian_to_pinocchio(ws.torque_jacobian())
        assert np.abs(J - theirs).max() <= 1e-9 * max(1.0, np.abs(theirs).max())
        back = pm.state_from_pinocchio(qp, vp, ap)
        for mine, again in zip((q, dq, ddq), back):
            assert np.abs(mine - again).max() <= 1e-12
        assert np.allclose(pm.torque_from_pinocchio(q, tau), ws.tau(), rtol=0, atol=1e-9 * max(1.0, np.abs(tau).max()))
        assert np.allclose(pm.configuration_to_pinocchio(q), qp, rtol=0, atol=0)


def test_rotation_vector_states_convert_to_the_quaternion_conventions():
    # The same humanoid with rotation-vector joints and with quaternion joints: the quaternion model's torques at the
    # converted state are the generalized forces f = S^-T tau of ours.
    coordinates, tangent = cmtm.generate("humanoid"), cmtm.generate("humanoid:tangent")
    assert coordinates.tangent_nq == tangent.nq
    q, dq, ddq = cmtm.random_state(coordinates, 8)
    qt, v, a = cmtm.to_tangent_state(coordinates, q, dq, ddq)
    wc, wt = cmtm.Workspace(coordinates), cmtm.Workspace(tangent)
    wc.compute_derivatives(q, dq, ddq)
    wt.compute_derivatives(qt, v, a)
    f = cmtm.to_tangent_torque(coordinates, q, wc.tau())
    assert np.abs(f - wt.tau()).max() <= 1e-10 * max(1.0, np.abs(f).max())
    assert np.abs(cmtm.from_tangent_torque(coordinates, q, wt.tau()) - wc.tau()).max() <= 1e-9
    for mine, back in zip((q, dq, ddq), cmtm.from_tangent_state(coordinates, qt, v, a)):
        assert np.abs(mine - back).max() <= 1e-10


def test_pinocchio_map_refuses_another_robot():
    pin = pytest.importorskip("pinocchio")
    model = cmtm.Model.from_urdf(robot_path("ur_description/urdf/ur5_robot.urdf"))
    pmodel = pin.buildModelFromUrdf(robot_path("ur_description/urdf/ur5_robot.urdf"))
    with pytest.raises(ValueError, match="nv = 6"):
        cmtm.pinocchio.PinocchioMap(cmtm.generate("serial:3"), pmodel)
    with pytest.raises(ValueError, match="no joint named 'link1_joint'.*shoulder_pan_joint"):
        cmtm.pinocchio.PinocchioMap(cmtm.generate("serial:6"), pmodel)
    pm = cmtm.pinocchio.PinocchioMap(model, pmodel)
    with pytest.raises(ValueError, match="v: expected 6 entries"):
        pm.state_from_pinocchio(np.zeros(6), np.zeros(5), np.zeros(6))


@pytest.mark.parametrize("spec,method,tolerance", [("humanoid", "fd", 1e-6), ("humanoid", "autodiff", 1e-11),
                                                  ("serial:7", "suleiman", 1e-11), ("humanoid", "cmtm", 1e-14)])
def test_reference_jacobians_agree_with_the_workspace(spec, method, tolerance):
    model = cmtm.generate(spec)  # Suleiman's method has revolute and prismatic joints only
    q, dq, ddq = cmtm.random_state(model, 9)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    names = ["torque", "torque-row:" + model.joints[-1]["name"]]
    if method != "suleiman":  # it computes torques only
        names += ["link:" + model.frames[-1], "zmp:0.05"]
    for name in names:
        value, J = cmtm.reference_jacobian(model, name, q, dq, ddq, method=method)
        mine_value, mine = ws.quantity(name)
        assert np.abs(J - mine).max() <= tolerance * max(1.0, np.abs(mine).max()), name
        assert np.abs(value - mine_value).max() <= 1e-9 * max(1.0, np.abs(mine_value).max()), name


def test_gradient_routes_and_references_agree():
    model = cmtm.generate("humanoid")
    q, dq, ddq = cmtm.random_state(model, 10)
    cost = cmtm.Cost.parse(model, "torque*0.01,zmp:0,0.05*10,position:r_hand:0.1,0.2,0.3*2")
    ws = cmtm.Workspace(model)
    dgc = ws.dgc_gradient(cost, q, dq, ddq)
    scale = max(1.0, max(np.abs(g).max() for g in dgc[1:]))
    for other, tolerance in ((ws.jacobian_route_gradient(cost, q, dq, ddq), 1e-11),
                             (cmtm.reference_gradient(model, cost, q, dq, ddq, method="autodiff"), 1e-11),
                             (cmtm.reference_gradient(model, cost, q, dq, ddq, method="fd"), 1e-6)):
        assert abs(other[0] - dgc[0]) <= 1e-12 * max(1.0, abs(dgc[0]))
        for a, b in zip(dgc[1:], other[1:]):
            assert np.abs(a - b).max() <= tolerance * scale
    with pytest.raises(ValueError, match="expected fd or autodiff"):
        cmtm.reference_gradient(model, cost, q, dq, ddq, method="cmtm")
    with pytest.raises(ValueError, match="fd, autodiff|valid|expected"):
        cmtm.reference_jacobian(model, "torque", q, dq, ddq, method="symbolic")
    with pytest.raises(ValueError, match="step"):
        cmtm.reference_jacobian(model, "torque", q, dq, ddq, step=-1.0)


def test_link_pose_and_velocity_are_the_values_of_the_link_quantities():
    model = cmtm.generate("humanoid")
    q, dq, ddq = cmtm.random_state(model, 11)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    for frame in ("l_sole", "pelvis", "r_hand"):
        R, p = ws.link_pose(frame)
        v, a = ws.link_velocity(frame)
        value = ws.quantity("link:" + frame)[0]  # [p, R row-major, v, a], body-frame motion
        assert np.allclose(np.concatenate([p, R.ravel(), v, a]), value, rtol=0, atol=1e-14)
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert "l_sole" in model.frames


def test_motion_optimization_equals_the_command_line(tmp_path):
    scenario_path = os.path.join(ROOT, "fixtures", "scenarios", "small-arm.json")
    out = tmp_path / "cli"
    run = subprocess.run([BIN, "optimize", "--scenario", scenario_path, "--max-iterations", "20", "--quiet", "--out",
                          str(out)], capture_output=True, text=True)
    assert run.returncode in (0, 1), run.stderr  # 1: the constraints are not met yet after 20 iterations
    cli = np.loadtxt(out / "control_points.csv", delimiter=",", skiprows=1)[:, 1:]
    scenario = cmtm.MotionScenario.load(scenario_path)
    seen = []
    result = cmtm.optimize_motion(scenario, max_iterations=20, progress=lambda *row: seen.append(row))
    assert np.array_equal(result["control_points"], cli)
    assert 0 < result["iterations"] <= 20 and seen and max(row[1] for row in seen) <= 20
    n = len(result["t"])
    assert result["q"].shape == (n, scenario.model.nv) and result["tau"].shape == (n, scenario.model.nv)
    run = json.loads((out / "summary.json").read_text())["run"]
    for key in ("iterations", "initial_cost", "final_cost", "gradient_evaluations"):
        assert result[key] == run[key], key
    assert result["constraints"]["feasible"] == run["feasible"]
    assert result["constraints"]["min_clearance"] == run["min_clearance"]
    # A variation scripted in Python: the same scenario with a shorter horizon, from its JSON.
    text = json.loads(open(scenario_path).read())
    text["horizon"] = 0.8 * text["horizon"]
    shorter = cmtm.MotionScenario.from_json(json.dumps(text), os.path.dirname(scenario_path))
    assert abs(shorter.horizon - 0.8 * scenario.horizon) < 1e-15
    assert cmtm.optimize_motion(shorter, route="jacobian", max_iterations=3)["iterations"] <= 3
    with pytest.raises(ValueError, match="route: expected dgc or jacobian"):
        cmtm.optimize_motion(scenario, route="newton")
    with pytest.raises(ValueError, match="horizon"):
        cmtm.MotionScenario.from_json(json.dumps(dict(text, horizon=-1.0)), os.path.dirname(scenario_path))


def test_motion_problem_for_ones_own_solver():
    # The §6.3 problem as functions of x: the cost and gradient equal optimize_motion's at its start (the same x0 and
    # cost), the product equals differences of the gradient (independent: two gradient calls), weights by name.
    scenario = cmtm.MotionScenario.load(os.path.join(ROOT, "fixtures", "scenarios", "small-arm.json"))
    problem = cmtm.MotionProblem(scenario)
    x = problem.initial_guess()
    assert x.shape == (problem.size,)
    result = cmtm.optimize_motion(scenario, max_iterations=1)
    assert np.array_equal(result["x0"], x)
    assert problem.cost(x) == result["initial_cost"]
    assert set(result["final_weights"]) == set(problem.weights)
    problem.weights = {"clearance": 0.0}  # the differences cross no golden-section noise without the clearances
    assert problem.weights["clearance"] == 0.0 and problem.weights["via"] == scenario_weight(scenario, "via")
    h, g = problem.cost_and_gradient(x)
    assert h == problem.cost(x) and g.shape == x.shape
    v = np.random.default_rng(3).uniform(-1, 1, problem.size)
    hv = problem.hessian_vector(x, v)
    e = 1e-6
    fd = (problem.cost_and_gradient(x + e * v)[1] - problem.cost_and_gradient(x - e * v)[1]) / (2 * e)
    assert np.linalg.norm(hv - fd) <= 1e-7 * np.linalg.norm(fd)
    with pytest.raises(KeyError, match="valid: effort, smoothness"):
        problem.weights = {"clearence": 1.0}
    with pytest.raises(TypeError, match="'via' must be a number"):
        problem.weights = {"via": "high"}
    with pytest.raises(ValueError, match="'via' must be finite"):
        problem.weights = {"via": float("inf")}
    assert problem.weights["via"] == scenario_weight(scenario, "via")  # a refused dict changes nothing
    with pytest.raises(ValueError, match="x"):
        problem.cost(x[:-1])
    with pytest.raises(ValueError, match="v"):
        problem.hessian_vector(x, np.full(problem.size, np.nan))
    assert problem.constraints(x)["feasible"] in (True, False)


def scenario_weight(scenario, name):
    return cmtm.MotionProblem(scenario).weights[name]


def test_long_calls_release_the_gil():
    # A counting thread keeps counting while the main thread is inside a long library call that released the GIL;
    # with the GIL held it stalls for the whole call (the interpreter cannot switch threads inside C++). The control:
    # building a model (cmtm.generate) holds the GIL, and the count must stall there, or the test could not fail.
    big, mid, small = cmtm.generate("serial:1800"), cmtm.generate("serial:400"), cmtm.generate("serial:250")
    ws = cmtm.Workspace(big)
    ws.compute_derivatives(*cmtm.random_state(big, 1))
    count, stop = [0], threading.Event()

    def counter():
        while not stop.is_set():
            count[0] += 1

    def share_while(call):
        """The counter's progress during the call, as a fraction of its progress in the same time while idle."""
        before, start = count[0], time.perf_counter()
        call()
        seconds, counted = time.perf_counter() - start, count[0] - before
        before = count[0]
        time.sleep(seconds)
        return counted / max(1, count[0] - before)

    thread = threading.Thread(target=counter)
    thread.start()
    try:
        time.sleep(0.05)
        assert share_while(lambda: cmtm.generate("serial:100000")) < 0.2  # the control: the GIL is held
        assert share_while(lambda: ws.torque_jacobian()) > 0.3
        assert share_while(lambda: cmtm.reference_jacobian(mid, "torque", *cmtm.random_state(mid, 2), method="fd")) > 0.3
        cost = cmtm.Cost.parse(small, "torque")
        assert share_while(lambda: cmtm.reference_gradient(small, cost, *cmtm.random_state(small, 2), method="autodiff")) > 0.3
    finally:
        stop.set()
        thread.join()


def test_bad_input_raises_value_error_naming_the_argument():
    model = cmtm.generate("serial:3")
    q, dq, ddq = cmtm.random_state(model, 1)
    ws = cmtm.Workspace(model)
    with pytest.raises(ValueError, match="q: expected 3 entries, got 2"):
        ws.compute_derivatives(q[:2], dq, ddq)
    with pytest.raises(ValueError, match="ddq: has a NaN"):
        ws.compute_derivatives(q, dq, np.array([0.0, np.nan, 0.0]))
    with pytest.raises(ValueError, match="dq: expected real numbers, got an array of dtype complex128"):
        ws.compute_derivatives(q, dq + 1j, ddq)  # never cast silently to its real part
    with pytest.raises(ValueError, match="q: expected a 1-D array, got shape \\(1, 3\\)"):
        ws.compute_derivatives(q[None, :], dq, ddq)
    for not_numbers in (None, "abc", ["a", "b", "c"], np.array([True, False, True])):
        with pytest.raises(ValueError, match="q: expected real numbers"):
            ws.compute_derivatives(not_numbers, dq, ddq)
    ws.compute_derivatives([float(x) for x in q], dq.astype(np.float32).astype(np.float64), ddq[::1])  # sequences work
    ws.compute_derivatives(np.arange(9.0)[::3], dq, ddq)  # strided views are read correctly
    strided = cmtm.Workspace(model)
    strided.compute_derivatives(np.array([0.0, 3.0, 6.0]), dq, ddq)
    assert np.array_equal(strided.tau(), ws.tau())
    with pytest.raises(ValueError, match="tau: expected 3 entries"):
        cmtm.to_tangent_torque(model, q, np.zeros(4))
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


def test_motion_example_runs(tmp_path):
    pytest.importorskip("matplotlib")
    example = os.path.join(ROOT, "examples", "python", "motion_variations.py")
    scenario = os.path.join(ROOT, "fixtures", "scenarios", "small-arm.json")
    run = subprocess.run([os.sys.executable, example, scenario, str(tmp_path), "--max-iterations", "30"],
                         capture_output=True, text=True, env=dict(os.environ))
    assert run.returncode == 0, run.stderr
    assert len([line for line in run.stdout.splitlines() if line.strip().startswith(("0.", "1."))]) == 3
    assert (tmp_path / "motion_variations.png").stat().st_size > 0
    bad = subprocess.run([os.sys.executable, example, str(tmp_path / "missing.json"), str(tmp_path)],
                         capture_output=True, text=True, env=dict(os.environ))
    assert bad.returncode == 2 and "missing.json" in bad.stderr


def test_identification_equals_the_command_line(tmp_path):
    scenario_path = os.path.join(ROOT, "fixtures", "scenarios", "humanoid-pe.json")
    out = tmp_path / "cli"
    run = subprocess.run([BIN, "identify", "--scenario", scenario_path, "--max-iterations", "3", "--quiet", "--out",
                          str(out)], capture_output=True, text=True)
    assert run.returncode in (0, 1), run.stderr  # 1: not feasible yet after 3 iterations
    summary = json.loads((out / "summary.json").read_text())
    scenario = cmtm.IdentificationScenario.load(scenario_path)
    assert (scenario.samples, scenario.base_parameters) == (summary["samples"], summary["base_parameters"])
    seen = []
    result = cmtm.optimize_identification(scenario, threads=1, max_iterations=3, progress=lambda *row: seen.append(row))
    assert result["iterations"] == summary["run"]["iterations"] == 3
    assert [result["initial_kappa"], result["kappa"]] == summary["run"]["kappa"]
    assert [result["initial_cost"], result["final_cost"]] == summary["run"]["cost"]
    assert result["check"]["kappa"] == summary["final_check"]["kappa"]
    assert result["identification"]["relative_error"] == summary["identification"]["optimized"]["relative_error"]
    # The final cost is the last iterate's, under the weights it was optimized with (not raised after the last round).
    assert result["final_cost"] == seen[-1][2]
    assert result["q"].shape == (len(result["t"]), scenario.model.nv) and result["zmp"].shape == (len(result["t"]), 2)
    # The whole-body regressor, scripted: more rows, the same base parameters.
    text = json.loads(open(scenario_path).read())
    whole = cmtm.IdentificationScenario.from_json(json.dumps(dict(text, regressor="whole_body")), os.path.dirname(scenario_path))
    assert whole.whole_body and whole.base_parameters == scenario.base_parameters
    with pytest.raises(ValueError, match="route: expected dgc or jacobian"):
        cmtm.optimize_identification(scenario, route="adam")
    with pytest.raises(ValueError, match="regressor"):
        cmtm.IdentificationScenario.from_json(json.dumps(dict(text, regressor="full")), os.path.dirname(scenario_path))


def test_a_cost_is_refused_on_another_model():
    # A Cost holds the link indices of the model it was parsed on: on another model's Workspace (or reference) it used
    # to read out of bounds; now every route raises, and the same model built again accepts it.
    small, large = cmtm.generate("serial:2"), cmtm.generate("serial:400")
    cost = cmtm.Cost.parse(large, "torque:link400_joint")
    q, dq, ddq = cmtm.random_state(small, 1)
    ws = cmtm.Workspace(small)
    for call in (lambda: ws.dgc_gradient(cost, q, dq, ddq), lambda: ws.jacobian_route_gradient(cost, q, dq, ddq),
                 lambda: cmtm.reference_gradient(small, cost, q, dq, ddq, method="fd"),
                 lambda: cmtm.reference_gradient(small, cost, q, dq, ddq, method="autodiff")):
        with pytest.raises(ValueError, match="was parsed on model 'serial:400', not on 'serial:2'"):
            call()
    again = cmtm.generate("serial:400")
    value, *_ = cmtm.Workspace(again).dgc_gradient(cost, *cmtm.random_state(again, 1))
    assert np.isfinite(value)


def test_a_shared_workspace_serializes_its_callers():
    # Two threads sharing one Workspace. Without the per-object lock the passes interleaved: a DGC gradient (its state
    # given as arguments) differed from the same call made alone in 2-45 % of calls, and a Jacobian read back could
    # mix two states. With it, every gradient equals the lone call bitwise and every read equals one of the two
    # states' values (which one depends on the threads' order: a caller that needs compute_derivatives and its reads
    # together holds its own lock around them, docs/python.md).
    model = cmtm.generate("serial:60")
    states = [cmtm.random_state(model, seed) for seed in (1, 2)]
    cost = cmtm.Cost.parse(model, "torque")
    alone = cmtm.Workspace(model)
    expected_gradients, expected_reads = [], []
    for s in states:
        expected_gradients.append(alone.dgc_gradient(cost, *s))
        alone.compute_derivatives(*s)
        expected_reads.append((alone.tau(), alone.torque_jacobian()))
    shared, mismatches, errors = cmtm.Workspace(model), [0, 0], []

    def worker(k):
        try:
            for _ in range(200):
                value, *gradient = shared.dgc_gradient(cost, *states[k])
                same = value == expected_gradients[k][0] and all(
                    np.array_equal(a, b) for a, b in zip(gradient, expected_gradients[k][1:]))
                shared.compute_derivatives(*states[k])
                tau, jac = shared.tau(), shared.torque_jacobian()
                same = same and any(np.array_equal(tau, t) for t, _ in expected_reads)
                same = same and any(np.array_equal(jac, j) for _, j in expected_reads)
                mismatches[k] += not same
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert mismatches == [0, 0]


def test_overflowing_results_raise_instead_of_returning_nan():
    # dq of 1e200 overflows the Coriolis terms: the CLI exits 2, the module returned NaN arrays silently.
    model = cmtm.generate("serial:4")
    q, dq, ddq = cmtm.random_state(model, 1)
    ws = cmtm.Workspace(model)
    with pytest.raises(ValueError, match="tau is not finite"):
        ws.compute_derivatives(q, dq * 1e200, ddq)
    with pytest.raises(ValueError, match="call compute_derivatives"):  # the failed pass left nothing to read
        ws.tau()
    with pytest.raises(ValueError, match="is not finite"):
        ws.dgc_gradient(cmtm.Cost.parse(model, "torque"), q, dq * 1e200, ddq)
    ws.compute_derivatives(q, dq, ddq)  # and the Workspace is usable again
    assert np.isfinite(ws.torque_jacobian()).all()


def test_threads_has_the_command_lines_bound():
    scenario = cmtm.MotionScenario.load(os.path.join(ROOT, "fixtures", "scenarios", "spherical-arm.json"))
    for threads in (100000, 257, -1):
        with pytest.raises(ValueError, match=r"threads: must be in \[0, 256\]"):
            cmtm.optimize_motion(scenario, threads=threads, max_iterations=1)


@pytest.mark.parametrize("spec", ["serial:6", "humanoid:tangent", "spherical:3"])
def test_forward_dynamics_and_its_derivatives_match_autodiff(spec):
    """At tau = RNEA(state) forward dynamics returns the state's ddq; its Jacobian, products and the gradient of
    1/2 |ddq|^2 against autodiff of the reference forward dynamics (reference_jacobian, quantity forward-dynamics)."""
    model = cmtm.generate(spec)
    q, dq, ddq = cmtm.random_state(model, 5)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, dq, ddq)
    tau = ws.tau()
    assert np.abs(ws.forward_dynamics(q, dq, tau) - ddq).max() <= 1e-10
    value, J = cmtm.reference_jacobian(model, "forward-dynamics", q, dq, ddq, "autodiff")
    acc, d_q, d_dq, d_tau = ws.forward_dynamics_jacobian(q, dq, tau)
    scale = max(1.0, np.abs(J).max())
    assert np.abs(np.hstack([d_q, d_dq, d_tau]) - J).max() <= 1e-9 * scale
    assert np.abs(acc - value).max() <= 1e-10
    mu = np.linspace(-1.0, 1.0, model.nv)
    g = np.concatenate(ws.forward_dynamics_vjp(q, dq, tau, mu))
    assert np.abs(g - mu @ J).max() <= 1e-9 * scale
    h, g_q, g_dq, g_tau = ws.acceleration_cost_gradient(q, dq, tau)
    assert abs(h - 0.5 * value @ value) <= 1e-10 * max(1.0, h)
    assert np.abs(np.concatenate([g_q, g_dq, g_tau]) - value @ J).max() <= 1e-9 * scale
    with pytest.raises(ValueError, match="tau"):
        ws.forward_dynamics(q, dq, np.full(model.nv, np.nan))


@pytest.mark.parametrize("spec", ["serial:5", "humanoid:tangent", "spherical:3:tangent"])
def test_step_derivatives_and_rollout_gradient_match_finite_differences(spec):
    """One semi-implicit Euler step: v' = v + h ddq and (for the velocity rows) A, B = h dFD + [0 I 0] against autodiff
    of the reference forward dynamics on every joint but a tangent free joint, whose body-frame linear velocity
    follows MuJoCo's world-frame rule (nu' = E^T (nu + h (nudot + omega x nu)), E = exp(h omega'^), docs/theory.md
    §14); a rollout's adjoint gradient against central differences of its cost (the cost on velocities only, so that
    the configuration perturbation is the plain one on v0 and taus)."""
    model = cmtm.generate(spec)
    nv = model.nv
    q, v, ddq = cmtm.random_state(model, 3)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, v, ddq)
    tau = ws.tau()
    h = 0.01
    q1, v1 = ws.step(q, v, tau, h)
    plain = np.ones(nv, dtype=bool)  # the coordinates whose velocity steps as v + h ddq
    for j in model.joints:
        if j["type"] == "free" and j["parameterization"] == "tangent":
            k = j["v_index"]
            plain[k:k + 6] = False
            nu, omega, nudot = v[k:k + 3], v[k + 3:k + 6], ddq[k:k + 3]
            omega1 = omega + h * ddq[k + 3:k + 6]
            u = h * omega1
            angle = np.linalg.norm(u)
            K_u = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]]) / angle
            E = np.eye(3) + np.sin(angle) * K_u + (1 - np.cos(angle)) * K_u @ K_u  # Rodrigues
            assert np.abs(v1[k:k + 3] - E.T @ (nu + h * (nudot + np.cross(omega, nu)))).max() <= 1e-10
            assert np.abs(v1[k + 3:k + 6] - omega1).max() <= 1e-10
    assert np.abs(v1 - (v + h * ddq))[plain].max() <= 1e-10
    q1b, v1b, A, B = ws.step_derivatives(q, v, tau, h)
    assert np.abs(q1b - q1).max() <= 1e-14 and np.abs(v1b - v1).max() <= 1e-14
    _, J = cmtm.reference_jacobian(model, "forward-dynamics", q, v, ddq, "autodiff")
    velocity_rows = h * J
    velocity_rows[:, nv:2 * nv] += np.eye(nv)
    difference = np.abs(np.hstack([A, B])[nv:] - velocity_rows)[plain]
    assert difference.max() <= 1e-9 * max(1.0, np.abs(velocity_rows).max())
    K = 3
    taus = np.tile(tau, (K, 1)) + np.linspace(-0.5, 0.5, K * nv).reshape(K, nv)

    def cost(k, qk, vk):
        return 0.5 * k * vk @ vk, np.zeros(nv), k * vk

    def total(v0, ts):
        _, vs = ws.rollout(q, v0, ts, h)
        return sum(0.5 * k * vs[k] @ vs[k] for k in range(1, K + 1))

    c, g_q0, g_v0, g_taus = ws.rollout_gradient(q, v, taus, h, cost)
    assert abs(c - total(v, taus)) <= 1e-12 * max(1.0, abs(c))
    assert g_q0.shape == (nv,) and g_taus.shape == (K, nv)
    e = 1e-6
    fd_v0 = np.array([(total(v + e * np.eye(nv)[j], taus) - total(v - e * np.eye(nv)[j], taus)) / (2 * e) for j in range(nv)])
    assert np.abs(g_v0 - fd_v0).max() <= 1e-6 * max(1.0, np.abs(fd_v0).max())
    bump = np.zeros_like(taus)
    bump[1, 0] = e
    fd_tau = (total(v, taus + bump) - total(v, taus - bump)) / (2 * e)
    assert abs(g_taus[1, 0] - fd_tau) <= 1e-6 * max(1.0, abs(fd_tau))
    with pytest.raises(ValueError, match="h:"):
        ws.step(q, v, tau, 0.0)
    with pytest.raises(ValueError, match="taus"):
        ws.rollout(q, v, np.zeros((K, nv + 1)), h)


def test_rk4_step_is_the_classic_tableau_and_its_jacobians_match_finite_differences():
    """On a chain of hinges (coordinates, where MuJoCo's RK4 is the textbook one) the RK4 step equals the tableau
    written out here over ws.forward_dynamics, step_derivatives(integrator="rk4") equals central differences of
    ws.step(integrator="rk4"), and so does a rollout's adjoint gradient those of the rollout's cost; an unknown
    integrator is an error listing the valid names."""
    model = cmtm.generate("serial:4")
    nv = model.nv
    q, v, ddq = cmtm.random_state(model, 5)
    ws = cmtm.Workspace(model)
    ws.compute_derivatives(q, v, ddq)
    tau = ws.tau() + 0.3
    h = 0.01

    def f(qk, vk):
        return ws.forward_dynamics(qk, vk, tau)

    k1v, k1a = v, f(q, v)
    k2v, k2a = v + 0.5 * h * k1a, f(q + 0.5 * h * k1v, v + 0.5 * h * k1a)
    k3v, k3a = v + 0.5 * h * k2a, f(q + 0.5 * h * k2v, v + 0.5 * h * k2a)
    k4v, k4a = v + h * k3a, f(q + h * k3v, v + h * k3a)
    q_ref = q + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    v_ref = v + h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a)
    q1, v1 = ws.step(q, v, tau, h, integrator="rk4")
    assert np.abs(q1 - q_ref).max() <= 1e-13 and np.abs(v1 - v_ref).max() <= 1e-11 * max(1.0, np.abs(v_ref).max())
    q1e, v1e = ws.step(q, v, tau, h)
    assert np.abs(v1e - v1).max() > 1e-6  # the default is still Euler
    q1b, v1b, A, B = ws.step_derivatives(q, v, tau, h, integrator="rk4")
    assert np.array_equal(q1b, q1) and np.array_equal(v1b, v1)
    e = 1e-6
    columns = []
    for c in range(3 * nv):
        d = np.zeros(3 * nv)
        d[c] = e
        qp, vp = ws.step(q + d[:nv], v + d[nv:2 * nv], tau + d[2 * nv:], h, integrator="rk4")
        qm, vm = ws.step(q - d[:nv], v - d[nv:2 * nv], tau - d[2 * nv:], h, integrator="rk4")
        columns.append(np.concatenate([qp - qm, vp - vm]) / (2 * e))
    fd = np.array(columns).T
    AB = np.hstack([A, B])
    assert np.abs(AB - fd).max() <= 1e-6 * max(1.0, np.abs(fd).max())
    # A rollout's adjoint gradient through RK4 against central differences of the RK4 rollout's cost.
    K = 3
    taus = np.tile(tau, (K, 1)) + np.linspace(-0.4, 0.4, K * nv).reshape(K, nv)

    def cost(k, qk, vk):
        return 0.5 * k * (vk @ vk + qk @ qk), k * qk, k * vk

    def total(q0, v0, ts):
        qs, vs = ws.rollout(q0, v0, ts, h, integrator="rk4")
        return sum(0.5 * k * (vs[k] @ vs[k] + qs[k] @ qs[k]) for k in range(1, K + 1))

    c, g_q0, g_v0, g_taus = ws.rollout_gradient(q, v, taus, h, cost, integrator="rk4")
    assert abs(c - total(q, v, taus)) <= 1e-12 * max(1.0, abs(c))
    I = np.eye(nv)
    fd_q0 = np.array([(total(q + e * I[j], v, taus) - total(q - e * I[j], v, taus)) / (2 * e) for j in range(nv)])
    fd_v0 = np.array([(total(q, v + e * I[j], taus) - total(q, v - e * I[j], taus)) / (2 * e) for j in range(nv)])
    fd_taus = np.zeros((K, nv))
    for k in range(K):
        for j in range(nv):
            bump = np.zeros_like(taus)
            bump[k, j] = e
            fd_taus[k, j] = (total(q, v, taus + bump) - total(q, v, taus - bump)) / (2 * e)
    scale = max(1.0, np.abs(fd_v0).max(), np.abs(fd_q0).max())
    assert np.abs(g_q0 - fd_q0).max() <= 1e-6 * scale
    assert np.abs(g_v0 - fd_v0).max() <= 1e-6 * scale
    assert np.abs(g_taus - fd_taus).max() <= 1e-6 * scale
    with pytest.raises(ValueError, match="euler or rk4"):
        ws.step(q, v, tau, h, integrator="rk5")



def test_batch_equals_the_single_calls_for_every_thread_count():
    """cmtm.Batch on (B, n) arrays: the full torque Jacobians and DGC gradients bitwise those of the Workspace's single
    calls, the torque rows (reverse mode) and torques equal to the Workspace's composite rows and CMTM torques to
    rounding, every result the same bitwise on 1 and 2 threads; a bad state is a ValueError naming its index."""
    model = cmtm.generate("humanoid:tangent")
    nv, B = model.nv, 11
    states = [cmtm.random_state(model, 60 + b) for b in range(B)]
    Q, DQ, DDQ = (np.array([s[i] for s in states]) for i in range(3))
    cost = "torque*0.01,zmp:0.05,0,position:l_sole:0,0.1,0"
    ws = cmtm.Workspace(model)
    parsed = cmtm.Cost.parse(model, cost)
    results = {}
    for threads in (1, 2):
        batch = cmtm.Batch(model, threads)
        assert batch.threads == threads
        results[threads] = (batch.inverse_dynamics(Q, DQ, DDQ), batch.torque_jacobians(Q, DQ, DDQ),
                            batch.torque_rows(Q, DQ, DDQ, "r_upper_arm_joint"), *batch.cost_gradients(Q, DQ, DDQ, cost))
    for a, b in zip(results[1], results[2]):
        assert np.array_equal(a, b)
    tau, J, rows, values, gradients = results[2]
    assert tau.shape == (B, nv) and J.shape == (B, nv, 3 * nv) and rows.shape == (B, 3, 3 * nv)
    assert values.shape == (B,) and gradients.shape == (B, 3 * nv)
    for b in range(B):
        ws.compute_derivatives(Q[b], DQ[b], DDQ[b])
        assert np.array_equal(J[b], ws.torque_jacobian())
        assert np.abs(tau[b] - ws.tau()).max() <= 1e-12 * max(1.0, np.abs(tau[b]).max())
        row = ws.torque_row("r_upper_arm_joint")
        assert np.abs(rows[b] - row).max() <= 1e-12 * max(1.0, np.abs(row).max())
        h, g_q, g_dq, g_ddq = ws.dgc_gradient(parsed, Q[b], DQ[b], DDQ[b])
        assert values[b] == h and np.array_equal(gradients[b], np.concatenate([g_q, g_dq, g_ddq]))
    bad = DQ.copy()
    bad[7, 2] = np.nan
    with pytest.raises(ValueError, match="state 7: "):
        cmtm.Batch(model, 2).torque_jacobians(Q, bad, DDQ)
    with pytest.raises(ValueError, match="shape"):
        cmtm.Batch(model, 1).inverse_dynamics(Q[:, :-1], DQ, DDQ)


def test_batch_writes_into_given_outputs():
    """out=: the library writes into the caller's array (a previous result, or the documented transposed layout) and
    returns it, bitwise what a fresh call returns; a wrong shape, layout, dtype or a read-only array is a ValueError
    saying which."""
    model = cmtm.generate("tree:6")
    nv, B = model.nv, 5
    states = [cmtm.random_state(model, 80 + b) for b in range(B)]
    Q, DQ, DDQ = (np.array([s[i] for s in states]) for i in range(3))
    batch = cmtm.Batch(model, 2)
    joint = model.joints[2]["name"]
    fresh = (batch.inverse_dynamics(Q, DQ, DDQ), batch.torque_jacobians(Q, DQ, DDQ), batch.torque_rows(Q, DQ, DDQ, joint),
             batch.cost_gradients(Q, DQ, DDQ, "torque"))
    tau = np.full((B, nv), np.nan)
    J = np.full((B, 3 * nv, nv), np.nan).transpose(0, 2, 1)  # column-major blocks, as documented
    rows = np.full_like(fresh[2], np.nan)
    values, gradients = np.full(B, np.nan), np.full((B, 3 * nv), np.nan)
    assert batch.inverse_dynamics(Q, DQ, DDQ, out=tau) is tau
    assert batch.torque_jacobians(Q, DQ, DDQ, out=J) is J
    assert batch.torque_rows(Q, DQ, DDQ, joint, out=rows) is rows
    v, g = batch.cost_gradients(Q, DQ, DDQ, "torque", out=(values, gradients))
    assert v is values and g is gradients
    assert np.array_equal(tau, fresh[0]) and np.array_equal(J, fresh[1]) and np.array_equal(rows, fresh[2])
    assert np.array_equal(values, fresh[3][0]) and np.array_equal(gradients, fresh[3][1])
    with pytest.raises(ValueError, match=r"out: expected shape \(5, %d\), got \(4, %d\)" % (nv, nv)):
        batch.inverse_dynamics(Q, DQ, DDQ, out=np.zeros((4, nv)))
    with pytest.raises(ValueError, match="memory layout of this call's own result"):
        batch.torque_jacobians(Q, DQ, DDQ, out=np.zeros((B, nv, 3 * nv)))  # C order: blocks row-major
    with pytest.raises(ValueError, match="float64"):
        batch.inverse_dynamics(Q, DQ, DDQ, out=np.zeros((B, nv), dtype=np.float32))
    frozen = np.zeros((B, nv))
    frozen.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        batch.inverse_dynamics(Q, DQ, DDQ, out=frozen)
    with pytest.raises(ValueError, match=r"tuple \(values, gradients\)"):
        batch.cost_gradients(Q, DQ, DDQ, "torque", out=(values,))
