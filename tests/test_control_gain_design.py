"""The rate-limited adaptation gain: the excitation matrix M, the rates of Gamma M, its
limits, unit covariance, and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from _control_helpers import TwoLinkGravityArm, sinusoid_reference
from regressor_ctrl.control import AdaptiveController
from regressor_ctrl.control.gain_design import excitation_matrix, rate_limited_gamma
from regressor_ctrl.exceptions import GainError, InvalidInputError

REF = sinusoid_reference([0.3, 1.2], [[0.4, 0.1], [0.5, 0.2]], [[1.3, 3.1], [1.7, 4.3]])
TIMES = np.linspace(0.0, 3.0, 61)
KD = np.array([[3.0, 0.5], [0.5, 1.0]])


class _Scaled:
    """The arm's parameters in other units: ``a' = C^-1 a``, regressor ``Y C``."""

    def __init__(self, model, c):
        self.model, self.c = model, np.asarray(c, dtype=float)
        self.n_coordinates = model.n_params
        self.names = [f"{n}'" for n in model.parameter_names]

    def project(self, Y_full):
        return Y_full * self.c

    def full_parameters(self, a):
        return self.c * a


def test_excitation_matrix_is_the_mean_of_y_kd_inverse_y_at_the_desired_states():
    model = TwoLinkGravityArm()
    M = excitation_matrix(model, REF, KD, TIMES)
    Kinv = np.linalg.inv(KD)
    expected = np.zeros((5, 5))
    for t in TIMES:
        q, v, a = REF(t)
        Y = model.regressor(q, v, v, a)  # qr = q_d on the desired trajectory
        expected += Y.T @ Kinv @ Y
    expected /= TIMES.size
    np.testing.assert_allclose(M, expected, rtol=1e-12, atol=1e-14 * np.abs(expected).max())
    np.testing.assert_array_equal(M, M.T)


@pytest.mark.parametrize(("gain", "max_rate"), [(1.0, 20.0), (30.0, 5.0)])
def test_rates_are_the_harmonic_combination_of_the_scalar_rate_and_the_cap(gain, max_rate):
    # Gamma = (M / r + I / g)^-1 commutes with M: for an eigenvalue mu of M the rate
    # (eigenvalue of Gamma M) is g mu r / (g mu + r) <= min(g mu, r).
    model = TwoLinkGravityArm()
    M = excitation_matrix(model, REF, KD, TIMES)
    G = rate_limited_gamma(model, REF, KD, TIMES, gamma0=gain, max_rate=max_rate)
    np.testing.assert_array_equal(G, G.T)
    assert np.linalg.eigvalsh(G).min() > 0
    mu = np.linalg.eigvalsh(M)
    rates = np.sort(np.linalg.eigvals(G @ M).real)
    expected = np.sort(gain * mu * max_rate / (gain * mu + max_rate))
    np.testing.assert_allclose(rates, expected, rtol=1e-9, atol=1e-12 * max_rate)
    assert np.all(rates < np.minimum(gain * np.sort(mu), max_rate) * (1 + 1e-12))
    # the excitation here spans mu = 0.076 .. 10.3 (this arm and K_D): with g = 30 the
    # scalar gain's rates would reach 308/s; the cap holds them below 5/s
    if gain == 30.0:
        assert gain * mu.max() > 10 * max_rate
        assert rates.max() < max_rate


def test_limits_scalar_gain_when_nothing_is_excited_or_the_cap_is_huge():
    model = TwoLinkGravityArm()
    G = rate_limited_gamma(
        model, REF, KD, TIMES, gamma0=[1.0, 2.0, 3.0, 4.0, 5.0], max_rate=1e15
    )
    np.testing.assert_allclose(G, np.diag([1.0, 2.0, 3.0, 4.0, 5.0]), atol=1e-12)

    class _Zero(TwoLinkGravityArm):
        def regressor(self, q, v, vr, ar):
            return np.zeros((2, 5))

    np.testing.assert_array_equal(rate_limited_gamma(_Zero(), REF, KD, TIMES), np.eye(5))


def test_gamma_is_covariant_under_a_change_of_parameter_units():
    # The same physical adaptation in any units: for a' = C^-1 a (Y' = Y C) and
    # Gamma_0' = C^-1 Gamma_0 C^-1, the gain is C^-1 Gamma C^-1, so
    # a'_dot = -Gamma' Y'^T s = C^-1 a_dot.
    model = TwoLinkGravityArm()
    c = np.array([1e-3, 10.0, 0.5, 1e2, 3.0])
    g0 = np.array([1.0, 0.5, 2.0, 1.0, 0.1])
    G = rate_limited_gamma(model, REF, KD, TIMES, gamma0=g0)
    G_scaled = rate_limited_gamma(_Scaled(model, c), REF, KD, TIMES, gamma0=g0 / c**2)
    np.testing.assert_allclose(G_scaled, G / np.outer(c, c), rtol=1e-9)


def test_rate_limited_gamma_works_in_the_controller_and_is_not_diagonal():
    model = TwoLinkGravityArm()
    G = rate_limited_gamma(model, REF, KD, TIMES)
    ctrl = AdaptiveController(model, Lambda=5.0, Kd=KD, Gamma=G)
    np.testing.assert_array_equal(ctrl.Gamma, G)
    assert np.abs(G - np.diag(np.diag(G))).max() > 1e-3 * np.abs(G).max()


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"max_rate": 0.0}, InvalidInputError, "max_rate must be a positive"),
        ({"max_rate": np.nan}, InvalidInputError, "max_rate must be a positive"),
        ({"gamma0": -1.0}, InvalidInputError, "gamma0 must be a positive"),
        ({"gamma0": [1.0, 2.0]}, InvalidInputError, "5 positive values"),
        ({"times": []}, InvalidInputError, "times must be a non-empty"),
        ({"Kd": -1.0}, GainError, "Kd"),
    ],
)
def test_bad_arguments_raise(kwargs, exc, match):
    args = {"Kd": KD, "times": TIMES, **kwargs}
    Kd, times = args.pop("Kd"), args.pop("times")
    with pytest.raises(exc, match=match):
        rate_limited_gamma(TwoLinkGravityArm(), REF, Kd, times, **args)
