"""The adaptation-law comparison: headline numbers of benchmarks/adaptation_laws.py.

Shortened runs (3 s instead of 6 s / 4 s, periodic trajectory, no noise, no bias); the
bounds bracket the values measured on these runs (in the comments).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from regressor_ctrl.adaptation_study import (
    build_case,
    estimate_error,
    make_controller,
    run_law,
    time_below,
)
from regressor_ctrl.exceptions import InvalidInputError

LAWS = ("tracking", "composite_momentum", "natural")


@pytest.fixture(scope="module")
def mit_runs():
    case = build_case("mit_arm", 3.0)
    return {law: run_law(case, law, "periodic") for law in LAWS}


@pytest.fixture(scope="module")
def panda_runs():
    case = build_case("panda", 3.0)
    return {law: run_law(case, law, "periodic") for law in LAWS}


def test_mit_arm_composite_reaches_5_percent_sooner(mit_runs):
    # measured: tracking 2.01 s, composite (momentum, BGF) 1.45 s; natural (all 40 URDF
    # parameters, prior = the no-load URDF) is not there at 3 s (5.96 %; 4.49 s on 6 s).
    tr, co, na = (mit_runs[k] for k in LAWS)
    assert 1.8 < tr.time_to_5pct < 2.3
    assert co.time_to_5pct < 1.6
    assert co.time_to_5pct < 0.8 * tr.time_to_5pct
    assert math.isinf(na.time_to_5pct) and na.final_error < 0.08
    # RMS of s over the second half: composite 1.40e-2, natural 1.51e-2, tracking 2.86e-2
    assert co.rms_s_second_half < 0.6 * tr.rms_s_second_half
    assert na.rms_s_second_half < 0.6 * tr.rms_s_second_half


def test_mit_arm_only_natural_keeps_a_positive_definite_inertia(mit_runs):
    # samples whose estimated H(q) is not positive definite for some q: tracking 72,
    # composite 132 (of 600); natural 0 (its 40 parameters are consistent bodies)
    assert mit_runs["tracking"].n_inconsistent > 20
    assert mit_runs["composite_momentum"].n_inconsistent > 20
    assert mit_runs["natural"].n_inconsistent == 0


def test_panda_payload_composite_converges_where_tracking_does_not(panda_runs):
    # measured: composite 5 % at 0.70 s, final 0.39 %; tracking never (17.6 % at 3 s)
    tr, co = panda_runs["tracking"], panda_runs["composite_momentum"]
    assert co.time_to_5pct < 1.0
    assert math.isinf(tr.time_to_5pct) and tr.final_error > 0.1
    assert co.final_error < 0.01
    # ||s|| RMS over the second half: composite 1.76e-2, tracking 4.16e-2 rad/s
    assert co.rms_s_second_half < 0.6 * tr.rms_s_second_half


def test_panda_natural_stays_consistent_but_adapts_slowly(panda_runs):
    # natural: 0 inconsistent samples of 3000 (tracking 2824); but its first-moment rate
    # is fixed by the prior's J (gain ~ J^2, gamma matched to Gamma on the mass): final
    # error 48 %, RMS s 0.21 rad/s (5x the tracking law's) and max error 2.15 deg (tracking
    # 0.46 deg): it tracks worse while the payload's first moment is still wrong.
    tr, na = panda_runs["tracking"], panda_runs["natural"]
    assert na.n_inconsistent == 0
    assert tr.n_inconsistent > 2000
    assert 0.35 < na.final_error < 0.6
    assert na.rms_s_second_half > 3.0 * tr.rms_s_second_half
    assert na.max_error_deg > 2.0 * tr.max_error_deg


def test_laws_that_do_not_apply_raise():
    case = build_case("mit_arm", 0.1)
    with pytest.raises(InvalidInputError, match="10-vector"):
        make_controller(case, "tracking_projected")
    with pytest.raises(InvalidInputError, match="law must be one of"):
        make_controller(case, "magic")
    with pytest.raises(InvalidInputError, match="case must be one of"):
        build_case("atlas")


def test_time_below_and_error_coordinates():
    t = np.arange(5.0)
    assert time_below(t, np.array([1.0, 0.04, 0.06, 0.01, 0.0])) == 3.0
    assert math.isinf(time_below(t, np.array([1.0, 0.0, 0.0, 0.0, 0.06])))
    assert time_below(t, np.zeros(5)) == 0.0
    case = build_case("mit_arm", 0.1)
    # natural's 40 URDF parameters map to the paper's a (its prior: the no-load values)
    err = estimate_error(case, case.natural_prior[None, :])
    np.testing.assert_allclose(
        err, np.linalg.norm(case.a_prior - case.a_true) / np.linalg.norm(case.a_true)
    )


def test_simulate_law_builder_priors_and_gains(panda, planar_arm):
    from regressor_ctrl.adaptation_study import (
        adaptive_controller_for_law,
        natural_prior_and_gamma,
    )
    from regressor_ctrl.control import AdaptationOptions
    from regressor_ctrl.control.natural import euclidean_gain_at
    from regressor_ctrl.dynamics import is_physically_consistent
    from regressor_ctrl.parameterization import base_parameters, payload_parameters

    param = payload_parameters(panda, "panda_link7")
    Gamma = np.linspace(1.0, 2.0, 10)
    prior, gamma = natural_prior_and_gamma(param, Gamma)
    # the carrying body's own 10-vector: link7's mass, consistent
    assert abs(prior[0] - panda.parameters[60]) < 1e-12
    assert is_physically_consistent(prior)
    # natural's Euclidean gain at the prior equals Gamma on the mass
    assert abs(euclidean_gain_at(prior, gamma[0])[0, 0] - 1.0) < 1e-12
    gains = {"Lambda": 5.0, "Kd": 2.0, "Gamma": 0.5}
    ctrl = adaptive_controller_for_law("natural", planar_arm, **gains)
    np.testing.assert_array_equal(ctrl.prior, planar_arm.parameters)
    assert ctrl.gamma.shape == (2,)
    composite = adaptive_controller_for_law("composite", planar_arm, **gains)
    assert (composite.source, composite.gain) == ("momentum", "bgf")
    with pytest.raises(InvalidInputError, match="not base parameters"):
        adaptive_controller_for_law("natural", base_parameters(planar_arm), **gains)
    # the dead zone and the saturation rule apply to every law; the rest is the tracking
    # law's own
    composite = adaptive_controller_for_law(
        "composite", planar_arm, **gains, options=AdaptationOptions(dead_zone=0.1)
    )
    assert composite.dead_zone == 0.1
    with pytest.raises(InvalidInputError, match="sigma belongs to the tracking law"):
        adaptive_controller_for_law(
            "composite", planar_arm, **gains, options=AdaptationOptions(sigma=1.0)
        )
    with pytest.raises(InvalidInputError, match="law must be one of"):
        adaptive_controller_for_law("gradient", planar_arm, **gains)
