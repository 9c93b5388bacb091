"""Shared helpers of the control tests: a small hand-written model and closed-loop RK4.

Kept independent of the simulator on purpose: the controller tests check the control laws
against their own integrator, so a simulator bug cannot hide a controller bug.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


class TwoLinkGravityArm:
    """Planar 2R arm in a vertical plane (relative angles), closed form, 5 parameters.

    ``H = [[a1 + a2 + 2 a3 c2, a2 + a3 c2], [a2 + a3 c2, a2]]``,
    ``C = a3 s2 [[-v2, -(v1 + v2)], [v1, 0]]`` (Christoffel),
    ``g = [a4 c1 + a5 c12, a5 c12]``; frame "tip" at ``(l1 c1 + l2 c12, l1 s1 + l2 s12, 0)``.
    Satisfies DynamicsModel and KinematicModel (a user's hand-written model).
    """

    nq = nv = 2
    n_params = 5

    def __init__(self, parameters=(0.5, 0.2, 0.15, 6.0, 2.0), l1=0.4, l2=0.3):
        self._a = np.asarray(parameters, dtype=float)
        self.l1, self.l2 = l1, l2

    @property
    def parameters(self):
        return self._a

    @property
    def parameter_names(self):
        return ["a1", "a2", "a3", "a4", "a5"]

    def with_parameters(self, a):
        return TwoLinkGravityArm(a, self.l1, self.l2)

    def regressor(self, q, v, vr, ar):
        c1, c2, c12 = np.cos(q[0]), np.cos(q[1]), np.cos(q[0] + q[1])
        s2 = np.sin(q[1])
        return np.array(
            [
                [
                    ar[0],
                    ar[0] + ar[1],
                    c2 * (2 * ar[0] + ar[1]) - s2 * (v[1] * vr[0] + (v[0] + v[1]) * vr[1]),
                    c1,
                    c12,
                ],
                [0.0, ar[0] + ar[1], c2 * ar[0] + s2 * v[0] * vr[0], 0.0, c12],
            ]
        )

    def mass_matrix(self, q):
        a1, a2, a3 = self._a[:3]
        c2 = np.cos(q[1])
        return np.array([[a1 + a2 + 2 * a3 * c2, a2 + a3 * c2], [a2 + a3 * c2, a2]])

    def coriolis_matrix(self, q, v):
        h = self._a[2] * np.sin(q[1])
        return h * np.array([[-v[1], -(v[0] + v[1])], [v[0], 0.0]])

    def gravity(self, q):
        c12 = np.cos(q[0] + q[1])
        return np.array([self._a[3] * np.cos(q[0]) + self._a[4] * c12, self._a[4] * c12])

    def forward_dynamics(self, q, v, tau):
        rhs = tau - self.coriolis_matrix(q, v) @ v - self.gravity(q)
        return np.linalg.solve(self.mass_matrix(q), rhs)

    def neutral_configuration(self):
        return np.array([0.3, 1.2])

    def frame_position(self, q, frame="tip"):
        t1, t12 = q[0], q[0] + q[1]
        return np.array(
            [
                self.l1 * np.cos(t1) + self.l2 * np.cos(t12),
                self.l1 * np.sin(t1) + self.l2 * np.sin(t12),
                0.0,
            ]
        )

    def frame_jacobian(self, q, frame="tip"):
        t1, t12 = q[0], q[0] + q[1]
        return np.array(
            [
                [-self.l1 * np.sin(t1) - self.l2 * np.sin(t12), -self.l2 * np.sin(t12)],
                [self.l1 * np.cos(t1) + self.l2 * np.cos(t12), self.l2 * np.cos(t12)],
                [0.0, 0.0],
            ]
        )

    def frame_jacobian_dot_v(self, q, v, frame="tip"):
        t1, t12 = q[0], q[0] + q[1]
        w1, w12 = v[0], v[0] + v[1]
        return np.array(
            [
                -self.l1 * np.cos(t1) * w1**2 - self.l2 * np.cos(t12) * w12**2,
                -self.l1 * np.sin(t1) * w1**2 - self.l2 * np.sin(t12) * w12**2,
                0.0,
            ]
        )


def sinusoid_reference(q0, amplitudes, omegas):
    """``q_d = q0 + sum_k A_k sin(w_k t)`` per joint; returns ``f(t) -> (q_d, v_d, a_d)``.

    ``amplitudes``, ``omegas``: shape (nv, K).
    """
    q0, A, W = np.asarray(q0, float), np.asarray(amplitudes, float), np.asarray(omegas, float)

    def f(t):
        sn, cs = np.sin(W * t), np.cos(W * t)
        return q0 + (A * sn).sum(1), (A * W * cs).sum(1), -(A * W**2 * sn).sum(1)

    return f


def run_sampled(
    plant,
    controller,
    reference: Callable,
    duration: float,
    *,
    control_rate: float,
    substeps: int = 4,
    q0=None,
    v0=None,
):
    """Closed loop: controller at ``control_rate`` with zero-order hold, plant by RK4.

    Returns a dict of arrays sampled at the control instants: t, q, v, q_d, tau, a_hat, s.
    """
    dt = 1.0 / control_rate
    n = round(duration * control_rate)
    h = dt / substeps
    q_d0, v_d0, _ = reference(0.0)
    q = np.array(q_d0 if q0 is None else q0, dtype=float)
    v = np.array(v_d0 if v0 is None else v0, dtype=float)

    def f(x, tau):
        nv = x.size // 2
        return np.concatenate([x[nv:], plant.forward_dynamics(x[:nv], x[nv:], tau)])

    log = {k: [] for k in ("t", "q", "v", "q_d", "tau", "a_hat", "s")}
    x = np.concatenate([q, v])
    nv = q.size
    for k in range(n):
        t = k * dt
        q_d, v_d, a_d = reference(t)
        tau = controller(t, x[:nv], x[nv:], q_d, v_d, a_d)
        for key, val in (("t", t), ("q", x[:nv]), ("v", x[nv:]), ("q_d", q_d), ("tau", tau)):
            log[key].append(np.copy(val))
        log["a_hat"].append(np.copy(getattr(controller, "a_hat", np.zeros(0))))
        log["s"].append(np.copy(getattr(controller, "s", np.zeros(nv))))
        for _ in range(substeps):
            k1 = f(x, tau)
            k2 = f(x + 0.5 * h * k1, tau)
            k3 = f(x + 0.5 * h * k2, tau)
            k4 = f(x + h * k3, tau)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return {k: np.array(v) for k, v in log.items()}


def run_continuous(plant, controller, reference: Callable, duration: float, h: float, a_hat0):
    """Closed loop in continuous time, state ``(q, v, a_hat)``, RK4 with step ``h``.

    The controller is evaluated at every RK4 stage through ``continuous_law``.
    Returns t, q, v, a_hat arrays (one row per step, including t = 0).
    """
    nv = plant.nv
    q_d0, v_d0, _ = reference(0.0)
    x = np.concatenate([q_d0, v_d0, a_hat0]).astype(float)

    def f(t, x):
        q, v, a = x[:nv], x[nv : 2 * nv], x[2 * nv :]
        tau, a_dot = controller.continuous_law(q, v, *reference(t), a)
        return np.concatenate([v, plant.forward_dynamics(q, v, tau), a_dot])

    n = round(duration / h)
    xs, ts = [x], [0.0]
    for k in range(n):
        t = k * h
        k1 = f(t, x)
        k2 = f(t + h / 2, x + h / 2 * k1)
        k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        xs.append(x)
        ts.append(t + h)
    X = np.array(xs)
    return {"t": np.array(ts), "q": X[:, :nv], "v": X[:, nv : 2 * nv], "a_hat": X[:, 2 * nv :]}


# The MIT-arm test plant: the drawing parameters plus a load (a4 != 0 so every parameter
# is exercised), [a1, a2, a3, a4] in kg.m^2.
MIT_A_TRUE = np.array([0.12, 0.03, 0.035, 0.006])
# A persistently exciting reference for the MIT arm: two sinusoids on both joints plus a
# third on q2 only, so that the relative angle q2 - q1 = 89 +- 35 deg stays inside the
# linkage's 39..139 deg and sweeps cos/sin(q2 - q1) (needed to separate a3 from a4).
MIT_PE_REF = sinusoid_reference(
    np.deg2rad([45.0, 134.0]),
    np.deg2rad([[30.0, 15.0, 0.0], [30.0, 15.0, 35.0]]),
    np.array([[2.1, 5.3, 1.0], [2.1, 5.3, 3.7]]),
)


def clip_one_joint(ctrl, q, tau_clipped):
    """Drive the saturation hook of ``ctrl`` (torque limit [1, 2] N.m declared here).

    One step at ``t = 0`` on ``q`` with a tracking error, then an unclipped applied torque
    (the held rate must stay), then ``tau_clipped`` (joint 1 at its limit), an unclipped
    report (the rate must be the sample's own again, bit for bit) and ``tau_clipped``
    again. Returns the step's arguments (for the next step) and the unclipped rate.
    """
    ctrl.declare_imperfections(torque_limit=[1.0, 2.0])
    v = np.array([0.2, -0.1])
    args = (q, v, q + 0.05, v * 0, np.zeros(2))
    ctrl(0.0, *args)
    rate = ctrl.a_hat_dot
    ctrl.observe_applied_torque(np.array([0.5, 1.5]))  # not clipped: untouched
    np.testing.assert_array_equal(ctrl.a_hat_dot, rate)
    clipped = np.asarray(tau_clipped, dtype=float)
    ctrl.observe_applied_torque(clipped)
    masked = ctrl.a_hat_dot
    # a later report of the period replaces it: unclipped restores the sample's own rate
    ctrl.observe_applied_torque(np.array([0.5, 1.5]))
    np.testing.assert_array_equal(ctrl.a_hat_dot, rate)
    ctrl.observe_applied_torque(clipped)
    np.testing.assert_array_equal(ctrl.a_hat_dot, masked)
    return args, rate


def assert_plain_law_ignores_clipping(ctrl, args):
    """With ``AdaptationOptions.plain()`` (``saturation="ignore"``) a clipped report
    leaves the rate of the step on ``args`` at ``t = 0`` as it is (the published law)."""
    ctrl.declare_imperfections(torque_limit=1.0)
    ctrl(0.0, *args)
    rate = ctrl.a_hat_dot
    ctrl.observe_applied_torque(np.array([-1.0, 1.0]))
    np.testing.assert_array_equal(ctrl.a_hat_dot, rate)
