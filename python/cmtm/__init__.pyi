"""Type stubs of cmtm (the pybind11 module cmtm._cmtm).

Conventions: arrays are float64 numpy arrays; q has model.nq entries, dq and ddq model.nv, in the model's joint
order (model.joints gives each joint's slices). Rotation-vector ("coordinate") spherical and free joints have q = phi
(free: [p; phi]) and dq = d(phi)/dt (free: [dp/dt in the parent frame; d(phi)/dt]); quaternion (":tangent") joints
have q = [qx, qy, qz, qw] (free: [p; quaternion]) and the child-frame velocity (linear first). Jacobians have 3 nv
columns [d/dq | d/ddq | d/dddq], d/dq w.r.t. the tangent variation q exp(delta) for quaternion joints. 6-vectors are
linear first; body-frame quantities are in the link's frame. cmtm.pinocchio converts to Pinocchio's vectors.
Errors (bad sizes, NaN, unknown names, bad files) raise ValueError with a message naming the argument or field.
"""
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
Gradient = Tuple[float, Array, Array, Array]  # (value, d/dq, d/ddq, d/dddq)

__version__: str

def build_info() -> Dict[str, str]:
    """version, git_revision, compiler (with flags) and build_type of the library."""

class Model:
    """An immutable robot model."""
    @staticmethod
    def from_urdf(path: str, floating_base: bool = False) -> "Model":
        """A URDF file; fixed joints merged (their links kept as frames); floating_base adds the free joint
        'root_joint' (quaternion, body-frame velocity: Pinocchio's free flyer)."""
    @staticmethod
    def from_json(path: str, floating_base: bool = False) -> "Model":
        """A cmtm-model JSON file (docs/model-format.md)."""
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int:
        """size of q"""
    @property
    def nv(self) -> int:
        """size of dq and ddq"""
    @property
    def tangent_nq(self) -> int:
        """size of q in the tangent conventions (4 per spherical joint, 7 per free joint)"""
    @property
    def joints(self) -> List[Dict[str, Any]]:
        """moving joints in order: name, link, type, parameterization, q_index, nq, v_index, nv, tangent_q_index,
        tangent_nq"""
    @property
    def frames(self) -> List[str]:
        """link names, then extra frames: what link_jacobian and link_pose accept"""
    def to_json(self) -> str:
        """the model as cmtm-model JSON text"""

def generate(spec: str, seed: int = 1, floating_base: bool = False) -> Model:
    """serial:N, spherical:N, humanoid, tree:N (append :tangent for quaternion joints), or a URDF/JSON path."""

def random_state(model: Model, seed: int) -> Tuple[Array, Array, Array]:
    """(q, dq, ddq), reproducible; the numbers of cmtm-bench --seed."""

def to_tangent_state(model: Model, q: Array, dq: Array, ddq: Array) -> Tuple[Array, Array, Array]:
    """(q_t, v, a): quaternions, v = S dq, a = S ddq + Sdot dq (child-frame joint motions), our joint order."""

def from_tangent_state(model: Model, q: Array, v: Array, a: Array) -> Tuple[Array, Array, Array]:
    """the inverse of to_tangent_state (rotation vectors with |phi| <= pi)"""

def to_tangent_torque(model: Model, q: Array, tau: Array) -> Array:
    """f = S(q)^-T tau: our torques as the tangent conventions' generalized forces"""

def from_tangent_torque(model: Model, q: Array, f: Array) -> Array:
    """tau = S(q)^T f"""

class Cost:
    """A scalar cost of torques, link motions, forces and the ZMP (docs/theory.md §6)."""
    @staticmethod
    def parse(model: Model, text: str) -> "Cost":
        """e.g. 'torque*0.01,zmp:0,0.05*10,position:r_hand:0.1,0.2,0.3*2'"""

def reference_jacobian(model: Model, quantity: str, q: Array, dq: Array, ddq: Array, method: str = "fd",
                       step: float = 1e-6) -> Tuple[Array, Array]:
    """(value, Jacobian) of an eval quantity by 'fd' (central differences), 'autodiff' (ceres::Jet), 'suleiman'
    (torques of revolute/prismatic models) or 'cmtm'."""

def reference_gradient(model: Model, cost: Cost, q: Array, dq: Array, ddq: Array, method: str = "fd",
                       step: float = 1e-6) -> Gradient:
    """the cost's gradient by 'fd' or 'autodiff'"""

class Workspace:
    """CMTM data of one model: compute_derivatives(q, dq, ddq), then the getters (each a new array)."""
    def __init__(self, model: Model) -> None: ...
    @property
    def model(self) -> str: ...
    def compute_derivatives(self, q: Array, dq: Array, ddq: Array) -> None:
        """the CMTM pass, O(N); releases the GIL"""
    def tau(self) -> Array:
        """joint torques (nv)"""
    def torque_jacobian(self) -> Array:
        """nv x 3 nv, O(N^2)"""
    def torque_row(self, joint: str) -> Array:
        """n_j x 3 nv"""
    def quantity(self, name: str) -> Tuple[Array, Array]:
        """(value, Jacobian) of torque, torque-row:J, joint-force:J, inertial-force:L, link:F, link-world:F, wrench,
        zmp[:h]; a link value is [p, R row-major, v, a] (forward dynamics: forward_dynamics_jacobian)"""
    def link_jacobian(self, frame: str) -> Array:
        """18 x 3 nv: body-frame pose variation, velocity, acceleration"""
    def link_world_jacobian(self, frame: str) -> Array:
        """18 x 3 nv, world-frame components"""
    def inertial_force_jacobian(self, link: str) -> Array:
        """6 x 3 nv, body frame, gravity included"""
    def joint_force_jacobian(self, joint: str) -> Array:
        """6 x 3 nv, child frame"""
    def wrench_jacobian(self) -> Array:
        """6 x 3 nv: external wrench, world frame, moment about the origin"""
    def zmp_jacobian(self, h: float = 0.0) -> Array:
        """2 x 3 nv: ZMP on the floor z = h"""
    def link_pose(self, frame: str) -> Tuple[Array, Array]:
        """(R 3x3, p 3): world pose"""
    def link_velocity(self, frame: str) -> Tuple[Array, Array]:
        """(v, a): body-frame velocity and acceleration, linear first"""
    def dgc_gradient(self, cost: Cost, q: Array, dq: Array, ddq: Array) -> Gradient:
        """DGC, O(N), no Jacobian formed"""
    def jacobian_route_gradient(self, cost: Cost, q: Array, dq: Array, ddq: Array) -> Gradient:
        """the same gradient through CMTM Jacobians times the cost's partials"""
    def hessian_vector(self, cost: Cost, q: Array, dq: Array, ddq: Array, v: Array) -> Tuple[float, Array]:
        """(h, H v): Hessian of the cost w.r.t. [delta q, dq, ddq] times v (3 nv), forward over reverse, O(N)"""
    def torque_hessian_vector(self, lam: Array, q: Array, dq: Array, ddq: Array, v: Array) -> Tuple[float, Array]:
        """(lam . tau, H v) for the Hessian of lam^T tau, O(N)"""
    def cost_hessian(self, cost: Cost, q: Array, dq: Array, ddq: Array) -> Array:
        """the cost's Hessian, 3 nv x 3 nv, symmetric, O(N^2)"""
    def torque_hessian(self, lam: Array, q: Array, dq: Array, ddq: Array) -> Array:
        """the contracted Hessian of lam^T tau, 3 nv x 3 nv, symmetric, O(N^2)"""
    def torque_tensors(self, q: Array, dq: Array, ddq: Array,
                       local_frame: bool = False) -> Tuple[Array, Array, Array, Array]:
        """(d2tau/dq2, d2tau/ddq2, d2tau/dq ddq, dM/dq), each (nv, nv, nv) [i, j, k], Pinocchio's layout, O(N^3)"""
    def forward_dynamics(self, q: Array, dq: Array, tau: Array) -> Array:
        """ddq = FD(q, dq, tau), articulated-body algorithm, O(N); ValueError naming the joint if M is singular"""
    def forward_dynamics_jacobian(self, q: Array, dq: Array, tau: Array) -> Tuple[Array, Array, Array, Array]:
        """(ddq, d ddq/dq, d ddq/ddq, d ddq/dtau = M^-1), each nv x nv"""
    def forward_dynamics_vjp(self, q: Array, dq: Array, tau: Array, mu: Array) -> Tuple[Array, Array, Array]:
        """mu^T d ddq/d(q, dq, tau) as (g_q, g_dq, g_tau), O(N)"""
    def acceleration_cost_gradient(self, q: Array, dq: Array, tau: Array, weights: Optional[Array] = None) -> Gradient:
        """(h, dh/dq, dh/ddq, dh/dtau) of h = 1/2 sum w ddq^2 at ddq = FD(q, dq, tau), O(N)"""
    def step(self, q: Array, v: Array, tau: Array, h: float, integrator: str = "euler") -> Tuple[Array, Array]:
        """(q', v') of one step: 'euler' is MuJoCo's semi-implicit Euler, v' = v + h FD(q, v, tau), q' = q (+) h v' per
        joint, a tangent free joint integrating its world-frame linear velocity; 'rk4' is MuJoCo's RK4 (docs/theory.md
        §14)"""
    def step_derivatives(self, q: Array, v: Array, tau: Array, h: float,
                         integrator: str = "euler") -> Tuple[Array, Array, Array, Array]:
        """(q', v', A, B): A = d(q', v')/d(q, v), B = d(q', v')/dtau (mjd_transitionFD's layout), 'euler' or 'rk4'"""
    def rollout(self, q0: Array, v0: Array, taus: Array, h: float, integrator: str = "euler") -> Tuple[Array, Array]:
        """(qs, vs): K steps under taus (K x nv), (K + 1) x nq and (K + 1) x nv, row 0 the start"""
    def rollout_gradient(self, q0: Array, v0: Array, taus: Array, h: float,
                         cost: Callable[[int, Array, Array], Tuple[float, Array, Array]],
                         integrator: str = "euler") -> Tuple[float, Array, Array, Array]:
        """(c, dc/dq0, dc/dv0, dc/dtaus) of c = sum_k l_k(q_k, v_k), k = 1..K, by the discrete adjoint, O(N K);
        'euler' or 'rk4' (reverse mode through the four stages)"""
    def _time_cpp(self, what: str, repetitions: int) -> float: ...

class Batch:
    """Derivatives of B states in one call on a thread pool: states (B, nq), (B, nv), (B, nv); results (B, ...), bitwise
    equal to the Workspace's single calls whatever the thread count; an error names the first bad state."""
    def __init__(self, model: Model, threads: int = 0) -> None: ...
    @property
    def threads(self) -> int: ...
    def inverse_dynamics(self, q: Array, dq: Array, ddq: Array, out: Optional[Array] = None) -> Array:
        """tau per state, (B, nv); out: an array of that shape and layout (a previous result) to write into"""
    def torque_jacobians(self, q: Array, dq: Array, ddq: Array, out: Optional[Array] = None) -> Array:
        """[dtau/dq | dtau/ddq | dtau/dddq] per state, (B, nv, 3 nv), each block column-major; out: a previous result
        or np.empty((B, 3 nv, nv)).transpose(0, 2, 1)"""
    def torque_rows(self, q: Array, dq: Array, ddq: Array, joint: str, out: Optional[Array] = None) -> Array:
        """one joint's torque rows per state by reverse mode, (B, nv_j, 3 nv); out as for torque_jacobians"""
    def cost_gradients(self, q: Array, dq: Array, ddq: Array, cost: str,
                       out: Optional[Tuple[Array, Array]] = None) -> Tuple[Array, Array]:
        """(values (B,), gradients (B, 3 nv)) of a cost by DGC per state; out: a previous (values, gradients)"""
    def cost_hessian_vectors(self, q: Array, dq: Array, ddq: Array, cost: str, v: Array,
                             out: Optional[Tuple[Array, Array]] = None) -> Tuple[Array, Array]:
        """(values (B,), products (B, 3 nv)): per state the cost's Hessian times v[b], O(N) each"""

class MotionScenario:
    """A §6.3 motion-optimization scenario (docs/scenario-format.md)."""
    @staticmethod
    def load(path: str) -> "MotionScenario": ...
    @staticmethod
    def from_json(text: str, base_directory: str = ".") -> "MotionScenario": ...
    @property
    def name(self) -> str: ...
    @property
    def model(self) -> Model: ...
    @property
    def horizon(self) -> float: ...
    @property
    def control_points(self) -> int: ...
    @property
    def torque_limit(self) -> Array: ...
    @property
    def start(self) -> Array: ...

class MotionProblem:
    """The §6.3 trajectory-optimization problem of a scenario: the penalized cost of the free B-spline control points
    x, for one's own solver (e.g. scipy.optimize.minimize with jac and hessp)."""
    def __init__(self, scenario: MotionScenario, threads: int = 1) -> None: ...
    @property
    def size(self) -> int: ...
    def initial_guess(self) -> Array: ...
    def cost(self, x: Array) -> float: ...
    def cost_and_gradient(self, x: Array) -> Tuple[float, Array]: ...
    def hessian_vector(self, x: Array, v: Array) -> Array:
        """The cost's Hessian at x times v (analytic, the capsule distances' second derivatives included)."""
    def constraints(self, x: Array) -> Dict[str, Any]: ...
    @property
    def weights(self) -> Dict[str, float]: ...
    @weights.setter
    def weights(self, values: Dict[str, float]) -> None: ...

def optimize_motion(scenario: MotionScenario, route: str = "dgc", threads: int = 1, max_iterations: int = -1,
                    progress: Optional[Callable[[int, int, float, float], None]] = None) -> Dict[str, Any]:
    """L-BFGS in penalty rounds (as cmtm-bench optimize); returns x, x0, control_points, t, q, dq, ddq, tau,
    end_effector, min_distance, iterations, rounds, initial_cost, final_cost, seconds, gradient_seconds,
    gradient_evaluations, final_weights, constraints, initial_constraints."""

class IdentificationScenario:
    """A §6.4 excitation-trajectory scenario (cmtm-identification, docs/scenario-format.md)."""
    @staticmethod
    def load(path: str) -> "IdentificationScenario": ...
    @staticmethod
    def from_json(text: str, base_directory: str = ".") -> "IdentificationScenario": ...
    @property
    def name(self) -> str: ...
    @property
    def model(self) -> Model: ...
    @property
    def samples(self) -> int: ...
    @property
    def base_parameters(self) -> int: ...
    whole_body: bool
    """the regressor: the base link's (False) or the whole body's (True)"""
    guess_seed: int
    """the seed of the initial guess's random joint offsets (initial_guess.seed; identify --seed)"""

def optimize_identification(scenario: IdentificationScenario, route: str = "dgc", threads: int = 0,
                            max_iterations: int = -1,
                            progress: Optional[Callable[[int, int, float, float, float], None]] = None,
                            noise_seeds: int = 20) -> Dict[str, Any]:
    """L-BFGS on log kappa in penalty rounds (as cmtm-bench identify); progress(round, iteration, cost, kappa,
    gradient_norm). Returns x, x0, control_points, t, q, dq, ddq, wrench, zmp, stance, swing, torque_ratio,
    iterations, rounds, initial_cost, final_cost, initial_kappa, kappa, seconds, gradient_seconds,
    gradient_evaluations, constraints, check (4x finer grid), identification, identification_initial (noise seed 1;
    over_seeds: median, min and max over seeds 1 .. noise_seeds)."""

def best_start(kappas: List[float], feasible: List[bool]) -> int:
    """The best of several optimized starts as identify --starts keeps it: feasible first, then the smallest kappa,
    then the lowest index; -1 for none."""
