"""Reference signals of the Slotine-Li law (paper eqs. (5), (8))."""

from __future__ import annotations

import numpy as np

from regressor_ctrl.control import (
    reference_acceleration,
    reference_velocity,
    sliding_variable,
    tracking_error,
)

LAMBDA = np.array([[20.0, 1.0], [1.0, 15.0]])


def test_values_match_the_paper_definitions():
    q, v = np.array([0.5, 1.0]), np.array([0.2, -0.1])
    q_d, v_d, a_d = np.array([0.4, 1.1]), np.array([0.0, 0.3]), np.array([1.0, 2.0])
    e, e_dot = tracking_error(q, v, q_d, v_d)
    np.testing.assert_array_equal(e, [0.5 - 0.4, 1.0 - 1.1])
    np.testing.assert_array_equal(e_dot, [0.2, -0.4])
    # by hand: Lambda e = [20 (0.1) + 1 (-0.1), 1 (0.1) + 15 (-0.1)] = [1.9, -1.4] and
    # Lambda e_dot = [20 (0.2) + 1 (-0.4), 1 (0.2) + 15 (-0.4)] = [3.6, -5.8]
    qr_dot = reference_velocity(v_d, e, LAMBDA)
    np.testing.assert_allclose(qr_dot, [0.0 - 1.9, 0.3 + 1.4], rtol=1e-14)
    np.testing.assert_allclose(
        reference_acceleration(a_d, e_dot, LAMBDA), [1.0 - 3.6, 2.0 + 5.8], rtol=1e-14
    )
    s = sliding_variable(e_dot, e, LAMBDA)
    # s = e_dot + Lambda e = v - qr_dot  (eq. (8), both forms)
    np.testing.assert_allclose(s, v - qr_dot, rtol=1e-14, atol=1e-15)


def test_reference_acceleration_is_the_time_derivative_of_reference_velocity():
    def signals(t):
        q = np.array([np.sin(t), np.cos(2 * t)])
        v = np.array([np.cos(t), -2 * np.sin(2 * t)])
        q_d = np.array([t**2, np.sin(3 * t)])
        v_d = np.array([2 * t, 3 * np.cos(3 * t)])
        a_d = np.array([2.0, -9 * np.sin(3 * t)])
        return q, v, q_d, v_d, a_d

    t, h = 0.7, 1e-5
    num = []
    for tt in (t + h, t - h):
        q, v, q_d, v_d, _ = signals(tt)
        num.append(reference_velocity(v_d, tracking_error(q, v, q_d, v_d)[0], LAMBDA))
    q, v, q_d, v_d, a_d = signals(t)
    e_dot = tracking_error(q, v, q_d, v_d)[1]
    # central difference error ~h^2 * |d3/dt3| ~ 1e-8
    np.testing.assert_allclose(
        reference_acceleration(a_d, e_dot, LAMBDA), (num[0] - num[1]) / (2 * h), atol=1e-6
    )
