"""Second dynamics engine: MuJoCo's rigid-body algorithms against regressor_ctrl.

Open trees (the Panda and UR5 of example-robot-data, meshes stripped from the text):
MuJoCo's ``M(q)`` and bias ``b(q, v) = C(q, v) v + g(q)`` against ``mass_matrix`` and
``inverse_dynamics(q, v, 0)``, and the Slotine-Li regressor against MuJoCo alone through
polarisation (``C(q, x) y`` is symmetric in ``x, y`` for these fixed-base 1-DoF trees):
``Y(q, v, vr, ar) pi == M ar + (b(q, v + vr) - b(q, v - vr)) / 4 + b(q, 0)``. Measured
worst relative gaps over 50 states: 2.4e-15 (M), 3.3e-15 (bias), 2.0e-15 (Y); tolerance
1e-10 relative. The Panda's locked fingers: MuJoCo keeps them as joints, held at 0 with
zero velocity, so its arm block is the locked model's (the kinetic energy is the same).

Closed chains:

MuJoCo compiles each URDF itself (its own parser; links welded by fixed joints are fused
into their moving body), and gives, for the open spanning tree at ``qt``: the joint-space
mass matrix ``M`` (``mj_fullM``), the bias ``C(qt, vt) vt + g`` (``qfrc_bias``), and the
Jacobian ``J`` and its time derivative ``Jdot`` of the closure points (``mj_jac``,
``mj_jacDot``). From those alone this module solves the IDEAL constrained dynamics

    [ M   J^T ] [ at     ]   [ tau_t - bias ]
    [ J   0   ] [ -lambda ] = [ -Jdot vt     ]

(rank-revealing: the planar loop's out-of-plane row is dropped through an SVD of J), and
compares with regressor_ctrl's reduced closed chain: ``at == G a + Gdot v`` with
``a = forward_dynamics(q, v, tau)``, plus ``J G == 0`` and ``G^T M G == H(q)``.

MuJoCo's own constrained solution (``<equality><connect>`` and ``mj_forward``) is NOT
used: its equality constraints are soft (solref/solimp regularisation). Measured on the
MIT arm over 10 states: its ``qacc`` is off the ideal constrained accelerations by 2.4
(relative) with the default solref/solimp, still 8e-3 with solimp 0.9999 and solref 0.4 ms:
a comparison would need a loosened tolerance. The algorithms used here are exact.

Tolerances. Measured worst gaps over 50 random states per arm: accelerations 1.8e-14
relative, ``J G`` 3.2e-16 m/rad, ``G^T M G`` 4.2e-15 relative to ``|H|``, closure points
6.9e-16 m; the KKT matrices have condition numbers up to 5.5e2. Hence 1e-10 relative on
accelerations and 1e-12 on the rest: two to four orders of magnitude above round-off,
far below any modelling error (1 % on link 2's inertia shows at 1e-3, see the last test).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from cross_check_support import CLOSED_CHAINS, EXAMPLE_ROBOTS, example_robot_urdf
from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

mujoco = pytest.importorskip(
    "mujoco", reason="mujoco (the `check` extra) is needed for this second-engine check"
)

# MuJoCo refuses an inertia whose principal moments break the triangle inequality: the
# test files' thin bars have Ixx + Izz <= Iyy (exactly, or by 5 %: not a physical body).
# Both engines are then given the same text with Ixx raised by 1e-4 kg.m^2, a moment about
# the bar's own axis that no joint of these planar (y-axis) loops turns; its
# "balanceinertia" option would instead average the moments in MuJoCo only.
THICKER_BARS = {"skewed_arm", "crank_rocker"}


def urdf_text(name: str) -> str:
    text = Path(CLOSED_CHAINS[name]).read_text()
    if name in THICKER_BARS:
        text = re.sub(r'ixx="([^"]+)"', lambda m: f'ixx="{float(m.group(1)) + 1e-4!r}"', text)
    return text


class MujocoTree:
    """A URDF's spanning tree in MuJoCo, with the rigid-body quantities used here."""

    def __init__(self, text: str, model) -> None:
        self.m = mujoco.MjModel.from_xml_string(text)
        self.d = mujoco.MjData(self.m)
        self.closures = [
            (c.link1, np.array(c.point1), c.link2, np.array(c.point2)) for c in model.closures
        ]
        names = model.tree_joint_names  # order of qt
        assert self.m.nq == self.m.nv == len(names)
        self.qadr = np.array([self.m.joint(n).qposadr[0] for n in names])
        self.vadr = np.array([self.m.joint(n).dofadr[0] for n in names])
        g = model.pinocchio_model.gravity.linear
        self.m.opt.gravity[:] = g  # the same gravity vector as the Pinocchio model

    def set_state(self, qt: np.ndarray, vt: np.ndarray) -> None:
        self.d.qpos[self.qadr] = qt
        self.d.qvel[self.vadr] = vt
        mujoco.mj_forward(self.m, self.d)

    def mass_matrix(self) -> np.ndarray:
        M = np.zeros((self.m.nv, self.m.nv))
        mujoco.mj_fullM(self.m, self.d, M)
        return M[np.ix_(self.vadr, self.vadr)]

    def bias(self) -> np.ndarray:
        return self.d.qfrc_bias[self.vadr].copy()

    def _point(self, body: str, local: np.ndarray) -> tuple[int, np.ndarray]:
        b = self.m.body(body).id
        return b, self.d.xpos[b] + self.d.xmat[b].reshape(3, 3) @ local

    def closure_gap(self) -> np.ndarray:
        gaps = []
        for link1, p1, link2, p2 in self.closures:
            gaps.append(self._point(link1, p1)[1] - self._point(link2, p2)[1])
        return np.concatenate(gaps)

    def closure_jacobians(self) -> tuple[np.ndarray, np.ndarray]:
        """``(J, Jdot)`` of the closure-point gaps, each ``(3 * n_closures, n)``."""
        rows, rows_dot = [], []
        for link1, p1, link2, p2 in self.closures:
            J, Jd = [], []
            for body, local in ((link1, p1), (link2, p2)):
                b, x = self._point(body, local)
                jac, jac_dot = np.zeros((3, self.m.nv)), np.zeros((3, self.m.nv))
                mujoco.mj_jac(self.m, self.d, jac, None, x, b)
                mujoco.mj_jacDot(self.m, self.d, jac_dot, None, x, b)
                J.append(jac[:, self.vadr])
                Jd.append(jac_dot[:, self.vadr])
            rows.append(J[0] - J[1])
            rows_dot.append(Jd[0] - Jd[1])
        return np.vstack(rows), np.vstack(rows_dot)


def ideal_constrained_acceleration(M, bias, J, Jdot, vt, tau_t) -> np.ndarray:
    """Solve the KKT system above, keeping the independent rows of ``J`` (SVD)."""
    U, S, Vt = np.linalg.svd(J)
    r = int(np.sum(1e-9 * S[0] < S))
    A = S[:r, None] * Vt[:r]  # r independent constraint rows
    b = -(U[:, :r].T @ (Jdot @ vt))
    n = M.shape[0]
    K = np.block([[M, A.T], [A, np.zeros((r, r))]])
    sol = np.linalg.solve(K, np.concatenate([tau_t - bias, b]))
    return sol[:n]


def states(model, n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = model.random_configuration(rng)
        yield q, rng.uniform(-2.0, 2.0, model.nv), rng.uniform(-1.0, 1.0, model.nv)


@pytest.mark.parametrize("name", sorted(CLOSED_CHAINS))
def test_reduced_forward_dynamics_match_mujoco_ideal_constrained_dynamics(name):
    text = urdf_text(name)
    model = ClosedChainModel.from_urdf(text)
    tree = MujocoTree(text, model)
    names = model.tree_joint_names
    actuated = [names.index(j) for j in model.joint_names]
    worst = 0.0
    for q, v, tau in states(model, 20, seed=5):
        qt, G = model.tree_configuration(q), model.velocity_map(q)
        vt = G @ v
        tree.set_state(qt, vt)
        M, J, Jdot = tree.mass_matrix(), *tree.closure_jacobians()
        # MuJoCo's kinematics agree with the solved closure and its velocity map
        assert np.abs(tree.closure_gap()).max() < 1e-12
        assert np.abs(J @ G).max() < 1e-12
        H = model.mass_matrix(q)
        np.testing.assert_allclose(G.T @ M @ G, H, rtol=0, atol=1e-12 * np.abs(H).max())
        tau_t = np.zeros(len(names))
        tau_t[actuated] = tau
        at_ref = ideal_constrained_acceleration(M, tree.bias(), J, Jdot, vt, tau_t)
        at = model.tree_acceleration(q, v, model.forward_dynamics(q, v, tau))
        gap = np.abs(at - at_ref).max() / np.abs(at_ref).max()
        worst = max(worst, gap)
    assert worst < 1e-10, worst


def test_the_mujoco_check_sees_a_wrong_inertia():
    # the same comparison against a plant with link2 1 % heavier fails by far
    model = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    pi = np.array(model.parameters)
    block = model.parameter_names.index("link2.m")
    pi[block : block + 10] *= 1.01
    wrong = model.with_parameters(pi)
    tree = MujocoTree(urdf_text("mit_arm"), model)
    q, v, tau = next(states(model, 1, seed=6))
    qt, G = model.tree_configuration(q), model.velocity_map(q)
    tree.set_state(qt, G @ v)
    J, Jdot = tree.closure_jacobians()
    tau_t = np.zeros(4)
    tau_t[[model.tree_joint_names.index(j) for j in model.joint_names]] = tau
    at_ref = ideal_constrained_acceleration(
        tree.mass_matrix(), tree.bias(), J, Jdot, G @ v, tau_t
    )
    at = wrong.tree_acceleration(q, v, wrong.forward_dynamics(q, v, tau))
    assert np.abs(at - at_ref).max() / np.abs(at_ref).max() > 1e-3


def strip_geometry(text: str) -> str:
    """The URDF without <visual>/<collision> (MuJoCo would try to read the meshes)."""
    return re.sub(r"<(visual|collision)\b.*?</\1>", "", text, flags=re.S)


@pytest.mark.parametrize("name", EXAMPLE_ROBOTS)
def test_mass_matrix_bias_and_slotine_li_regressor_match_mujoco_on_open_trees(name):
    model = RobotModel.from_example_robot_data(name)
    m = mujoco.MjModel.from_xml_string(strip_geometry(example_robot_urdf(name).read_text()))
    d = mujoco.MjData(m)
    m.opt.gravity[:] = model.pinocchio_model.gravity.linear
    qadr = [m.joint(n).qposadr[0] for n in model.joint_names]
    vadr = [m.joint(n).dofadr[0] for n in model.joint_names]
    assert m.nv == model.nv + (2 if name == "panda" else 0)  # the two finger joints

    def forward(q, v):
        d.qpos[:], d.qvel[:] = 0.0, 0.0  # other joints (fingers) at 0, at rest
        d.qpos[qadr], d.qvel[vadr] = q, v
        mujoco.mj_forward(m, d)

    def bias(q, v):
        forward(q, v)
        return d.qfrc_bias[vadr].copy()

    def mass_matrix(q):
        forward(q, np.zeros(model.nv))
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        return full[np.ix_(vadr, vadr)]

    rng = np.random.default_rng(7)
    zero = np.zeros(model.nv)
    for _ in range(10):
        q = model.random_configuration(rng)
        v, vr, ar = (rng.uniform(-2.0, 2.0, model.nv) for _ in range(3))
        M, H = mass_matrix(q), model.mass_matrix(q)
        np.testing.assert_allclose(H, M, rtol=0, atol=1e-10 * np.abs(M).max())
        b = bias(q, v)
        np.testing.assert_allclose(
            model.inverse_dynamics(q, v, zero), b, rtol=0, atol=1e-10 * np.abs(b).max()
        )
        ref = M @ ar + 0.25 * (bias(q, v + vr) - bias(q, v - vr)) + bias(q, zero)
        Y = model.regressor(q, v, vr, ar) @ model.parameters
        np.testing.assert_allclose(Y, ref, rtol=0, atol=1e-10 * np.abs(ref).max())
        # and the polarisation really mixes v and vr: C(q, v) vr is not C(q, vr) vr
        assert np.abs(ref - (M @ ar + bias(q, vr))).max() > 1e-3 * np.abs(ref).max()
