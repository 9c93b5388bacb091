import numpy as np
import pytest

from regressor_ctrl.simulation import rk4_step


def integrate(accel, q0, v0, h, T):
    q, v = np.array(q0, float), np.array(v0, float)
    for _ in range(round(T / h)):
        q, v = rk4_step(accel, q, v, h)
    return q, v


def test_fourth_order_on_damped_oscillator():
    # q'' = -w^2 q - 2 z w q', exact: q = e^{-z w t} (cos wd t + z w / wd sin wd t)
    w, z, T = 3.0, 0.1, 2.0
    wd = w * np.sqrt(1 - z**2)

    def accel(q, v):
        return -(w**2) * q - 2 * z * w * v

    q_ex = np.exp(-z * w * T) * (np.cos(wd * T) + z * w / wd * np.sin(wd * T))
    v_ex = -np.exp(-z * w * T) * (w**2 / wd) * np.sin(wd * T)

    def error(h):  # state error norm (q alone may cross zero as h changes)
        q, v = integrate(accel, [1.0], [0.0], h, T)
        return np.hypot(q[0] - q_ex, (v[0] - v_ex) / w)

    errors = [error(h) for h in (0.04, 0.02, 0.01, 0.005)]
    ratios = [errors[i] / errors[i + 1] for i in range(3)]
    # global error C h^4: halving h divides it by 2^4 = 16; measured 16.16, 16.08, 16.04
    # (a third-order method would give 8, a fifth-order one 32)
    for r in ratios:
        assert 15.0 < r < 17.0, ratios
    assert errors[-1] < 1e-8


def test_fourth_order_on_nonlinear_pendulum_against_fine_reference():
    def accel(q, v):
        return -9.81 * np.sin(q)

    ref = integrate(accel, [2.5], [0.0], 1e-4, 1.0)[0][0]  # error ~ 1e-16
    e1 = abs(integrate(accel, [2.5], [0.0], 0.02, 1.0)[0][0] - ref)
    e2 = abs(integrate(accel, [2.5], [0.0], 0.01, 1.0)[0][0] - ref)
    assert 15.0 < e1 / e2 < 17.0  # measured 16.13


def test_exact_for_constant_acceleration():
    def accel(q, v):
        return np.array([2.0, -1.0])

    q, v = integrate(accel, [0.0, 1.0], [1.0, 0.0], 0.1, 1.0)
    np.testing.assert_allclose(q, [0.0 + 1.0 + 1.0, 1.0 - 0.5], rtol=1e-14)
    np.testing.assert_allclose(v, [3.0, -1.0], rtol=1e-14)


def test_inputs_are_not_modified():
    q, v = np.array([1.0]), np.array([2.0])
    rk4_step(lambda q, v: -q, q, v, 0.1)
    assert q[0] == 1.0 and v[0] == 2.0


@pytest.mark.parametrize("h", [0.05])
def test_matches_taylor_expansion_on_one_step(h):
    # one step of q'' = -q from (1, 0): q(h) = cos h; local error O(h^5)
    q, v = rk4_step(lambda q, v: -q, np.array([1.0]), np.array([0.0]), h)
    assert abs(q[0] - np.cos(h)) < h**5 / 100
    assert abs(v[0] + np.sin(h)) < h**5 / 100
