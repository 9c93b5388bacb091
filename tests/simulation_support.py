"""Helpers for the trajectory and simulation tests (owned by the simulator's tests).

Tiny models and controllers satisfying :mod:`regressor_ctrl.protocol`, written here so the
simulator's tests do not depend on the other subpackages.
"""

from __future__ import annotations

import numpy as np


def central_difference(f, t: float, h: float = 1e-5) -> np.ndarray:
    """(f(t + h) - f(t - h)) / 2h for a vector-valued f."""
    return (np.asarray(f(t + h)) - np.asarray(f(t - h))) / (2 * h)


def check_derivatives(traj, times, *, h: float = 1e-5, atol: float = 1e-7) -> None:
    """Assert v_d = d q_d/dt and a_d = d v_d/dt at each time, by central differences.

    The truncation error of the central difference is h^2/6 |x'''| (about 1e-10 for the
    profiles tested, with |x'''| < 1e2) and the round-off eps |x| / h about 1e-11; atol
    1e-7 leaves a wide margin while any wrong factor in a derivative (order 1) fails.
    """
    for t in times:
        _, v, a = traj(t)
        dq = central_difference(lambda s: traj(s)[0], t, h)
        dv = central_difference(lambda s: traj(s)[1], t, h)
        np.testing.assert_allclose(v, dq, rtol=0, atol=atol * max(1.0, np.abs(v).max()))
        np.testing.assert_allclose(a, dv, rtol=0, atol=atol * max(1.0, np.abs(a).max()))


class UnitInertia:
    """n decoupled unit inertias: H = diag(inertia), C = 0, g = 0 (a double integrator)."""

    def __init__(self, n: int = 1, inertia: float | np.ndarray = 1.0):
        self.nq = self.nv = n
        self._I = np.broadcast_to(np.asarray(inertia, dtype=float), (n,)).copy()
        self.n_params = n
        self.parameter_names = [f"I{i}" for i in range(n)]

    @property
    def parameters(self):
        return self._I.copy()

    def regressor(self, q, v, vr, ar):
        return np.diag(ar)

    def mass_matrix(self, q):
        return np.diag(self._I)

    def coriolis_matrix(self, q, v):
        return np.zeros((self.nv, self.nv))

    def gravity(self, q):
        return np.zeros(self.nv)

    def forward_dynamics(self, q, v, tau):
        return np.asarray(tau, dtype=float) / self._I


class Pendulum:
    """Point-mass pendulum: m l^2 a + m g0 l sin(q) = tau. Parameters [m l^2, m g0 l]."""

    nq = nv = 1
    n_params = 2
    parameter_names = ("ml2", "mgl")

    def __init__(self, ml2: float = 1.0, mgl: float = 9.81):
        self._p = np.array([ml2, mgl])

    @property
    def parameters(self):
        return self._p.copy()

    def regressor(self, q, v, vr, ar):
        return np.array([[ar[0], np.sin(q[0])]])

    def mass_matrix(self, q):
        return np.array([[self._p[0]]])

    def coriolis_matrix(self, q, v):
        return np.zeros((1, 1))

    def gravity(self, q):
        return np.array([self._p[1] * np.sin(q[0])])

    def forward_dynamics(self, q, v, tau):
        return (np.asarray(tau, dtype=float) - self.gravity(q)) / self._p[0]


class PlanarTwoLink:
    """Planar 2-link arm with point masses at the link tips, horizontal (no gravity).

    H = [[a1 + a2 + 2 a3 c2, a2 + a3 c2], [a2 + a3 c2, a2]], a1 = (m1 + m2) l1^2,
    a2 = m2 l2^2, a3 = m2 l1 l2; Christoffel C. Also a KinematicModel (frame "tip").
    """

    nq = nv = 2
    n_params = 3
    parameter_names = ("a1", "a2", "a3")

    def __init__(self, m1=1.0, m2=0.5, l1=0.4, l2=0.3):
        self.l1, self.l2 = l1, l2
        self._p = np.array([(m1 + m2) * l1**2, m2 * l2**2, m2 * l1 * l2])

    @property
    def parameters(self):
        return self._p.copy()

    def regressor(self, q, v, vr, ar):
        c2, s2 = np.cos(q[1]), np.sin(q[1])
        return np.array(
            [
                [
                    ar[0],
                    ar[0] + ar[1],
                    c2 * (2 * ar[0] + ar[1]) - s2 * (v[1] * vr[0] + (v[0] + v[1]) * vr[1]),
                ],
                [0.0, ar[0] + ar[1], c2 * ar[0] + s2 * v[0] * vr[0]],
            ]
        )

    def mass_matrix(self, q):
        a1, a2, a3 = self._p
        c2 = np.cos(q[1])
        return np.array([[a1 + a2 + 2 * a3 * c2, a2 + a3 * c2], [a2 + a3 * c2, a2]])

    def coriolis_matrix(self, q, v):
        h = -self._p[2] * np.sin(q[1])
        return np.array([[h * v[1], h * (v[0] + v[1])], [-h * v[0], 0.0]])

    def gravity(self, q):
        return np.zeros(2)

    def forward_dynamics(self, q, v, tau):
        rhs = np.asarray(tau, dtype=float) - self.coriolis_matrix(q, v) @ v
        return np.linalg.solve(self.mass_matrix(q), rhs)

    def frame_position(self, q, frame="tip"):
        assert frame == "tip"
        return np.array(
            [
                self.l1 * np.cos(q[0]) + self.l2 * np.cos(q[0] + q[1]),
                self.l1 * np.sin(q[0]) + self.l2 * np.sin(q[0] + q[1]),
                0.0,
            ]
        )

    def frame_jacobian(self, q, frame="tip"):
        s1, c1 = np.sin(q[0]), np.cos(q[0])
        s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
        return np.array(
            [
                [-self.l1 * s1 - self.l2 * s12, -self.l2 * s12],
                [self.l1 * c1 + self.l2 * c12, self.l2 * c12],
                [0.0, 0.0],
            ]
        )

    def frame_jacobian_dot_v(self, q, v, frame="tip"):
        c1, s1 = np.cos(q[0]), np.sin(q[0])
        c12, s12 = np.cos(q[0] + q[1]), np.sin(q[0] + q[1])
        w1, w12 = v[0], v[0] + v[1]
        return np.array(
            [
                -self.l1 * c1 * w1**2 - self.l2 * c12 * w12**2,
                -self.l1 * s1 * w1**2 - self.l2 * s12 * w12**2,
                0.0,
            ]
        )


class PD:
    """tau = -Kd (v - v_d) - Kp (q - q_d) (the paper's PD, section 4.1)."""

    def __init__(self, kp, kd):
        self.kp, self.kd = np.asarray(kp, float), np.asarray(kd, float)
        self.calls = 0

    def reset(self):
        self.calls = 0

    def __call__(self, t, q, v, q_d, v_d, a_d):
        self.calls += 1
        return -self.kd * (v - v_d) - self.kp * (q - q_d)


class ComputedTorque:
    """tau = H (a_d - k1 e_dot - k2 e) + C v + g with the model's own parameters."""

    def __init__(self, model, k1, k2):
        self.model, self.k1, self.k2 = model, k1, k2

    def reset(self):
        pass

    def __call__(self, t, q, v, q_d, v_d, a_d):
        m = self.model
        e, ed = q - q_d, v - v_d
        return m.mass_matrix(q) @ (a_d - self.k1 * ed - self.k2 * e) + (
            m.coriolis_matrix(q, v) @ v + m.gravity(q)
        )


class Constant:
    """Constant torque (open loop)."""

    def __init__(self, tau):
        self.tau = np.asarray(tau, float)

    def reset(self):
        pass

    def __call__(self, t, q, v, q_d, v_d, a_d):
        return self.tau.copy()


class _IdentityParameterization:
    """a = pi (all parameters), enough for the simulator's a_true="auto"."""

    def __init__(self, model):
        self.model = model
        self.names = list(model.parameter_names)

    def coordinates_of(self, pi):
        return np.asarray(pi, float)


class ToyAdaptive:
    """Slotine-Li adaptive law on a model's own parameters (Euler update at each step).

    tau = Y(q, v, qr_dot, qr_ddot) a_hat - Kd s;  a_hat += -dt Gamma Y^T s.
    """

    def __init__(self, model, lam=10.0, kd=5.0, gamma=1.0, dt=0.005, a0=None):
        self.model, self.lam, self.kd, self.gamma, self.dt = model, lam, kd, gamma, dt
        self.parameterization = _IdentityParameterization(model)
        self.parameter_names = list(model.parameter_names)
        self._a0 = np.zeros(model.n_params) if a0 is None else np.asarray(a0, float)
        self.reset()

    def reset(self):
        self.a_hat = self._a0.copy()
        self.s = np.zeros(self.model.nv)

    def __call__(self, t, q, v, q_d, v_d, a_d):
        e, ed = q - q_d, v - v_d
        vr = v_d - self.lam * e
        ar = a_d - self.lam * ed
        s = ed + self.lam * e
        Y = self.model.regressor(q, v, vr, ar)
        tau = Y @ self.a_hat - self.kd * s
        self.a_hat = self.a_hat - self.dt * self.gamma * (Y.T @ s)
        self.s = s
        return tau
