"""Settings of the case study (regressor_ctrl.case_study.config)."""

from __future__ import annotations

import numpy as np
import pytest

from regressor_ctrl.case_study import (
    CaseStudyConfig,
    computed_torque_gains,
)
from regressor_ctrl.exceptions import InvalidInputError
from regressor_ctrl.models.mit_arm import (
    DRAWING_PARAMETERS,
)


def test_computed_torque_gains_match_the_adaptive_loop_poles():
    config = CaseStudyConfig()
    k1, k2 = computed_torque_gains(config, DRAWING_PARAMETERS)
    # roots of s^2 + k1 s + k2 are Lambda_i and K_D / a_i
    for i, (lam, a) in enumerate(zip(config.Lambda, DRAWING_PARAMETERS[:2], strict=True)):
        roots = np.sort(np.roots([1.0, k1[i], k2[i]]).real)
        np.testing.assert_allclose(roots, np.sort([-lam, -config.adaptive_kd / a]))
    with pytest.raises(InvalidInputError):
        computed_torque_gains(config, [0.0, 0.03, 0, 0])


def test_config_rejects_bad_values():
    with pytest.raises(InvalidInputError, match="plant must be one of"):
        CaseStudyConfig(plant="bullet")
    with pytest.raises(InvalidInputError, match="needs plant='mujoco'"):
        CaseStudyConfig(frictionloss=0.05)
    with pytest.raises(InvalidInputError, match="frictionloss must be a non-negative"):
        CaseStudyConfig(plant="mujoco", frictionloss=-0.1)
    with pytest.raises(InvalidInputError):
        CaseStudyConfig(duration=0.2)  # shorter than the motion
    with pytest.raises(InvalidInputError):
        CaseStudyConfig(load_mass=-1.0)
    # the paper's printed (garbled) end point: caught before any simulation
    with pytest.raises(InvalidInputError, match=r"elbow angle q2 - q1 = 30 deg .* 39\.\.139"):
        CaseStudyConfig(q_end_deg=(70.0, 100.0))
    with pytest.raises(InvalidInputError, match="shoulder angle q1 = -100 deg"):
        CaseStudyConfig(q_start_deg=(-100.0, -20.0))
    for bad in (
        {"kp": (-1.0, 30.0)},
        {"Lambda": (20.0,)},
        {"Lambda": (0.0, 15.0)},
        {"adaptive_kd": -2.0},
        {"motion_time": "a"},
        {"load_mass": float("nan")},
        {"seed": -1},
        {"q_start_deg": (20.0, float("nan"))},
    ):
        with pytest.raises(InvalidInputError, match=next(iter(bad))):
            CaseStudyConfig(**bad)


def test_stiction_option_adds_the_presets_break_away_torque():
    from regressor_ctrl.simulation import Imperfections

    config = CaseStudyConfig(stiction=True)
    imp = config.plant_imperfections
    assert (imp.static_friction, imp.stribeck_velocity, imp.coulomb) == (0.075, 0.01, 0.05)
    assert config.imperfections.static_friction is None  # the setting itself is unchanged
    assert CaseStudyConfig().plant_imperfections.static_friction is None
    with pytest.raises(InvalidInputError, match="use frictionloss"):
        CaseStudyConfig(plant="mujoco", stiction=True)
    with pytest.raises(InvalidInputError, match=r"imperfections=None \(ideal\) has none"):
        CaseStudyConfig(imperfections=None, stiction=True)
    with pytest.raises(InvalidInputError, match="give one or the other"):
        CaseStudyConfig(imperfections=Imperfections.mit_arm(stiction=True), stiction=True)
    with pytest.raises(InvalidInputError, match="stiction must be True or False"):
        CaseStudyConfig(stiction=1)


def test_adaptation_selects_the_tracking_laws_options():
    from regressor_ctrl.adaptation_study import case_study_adaptive_controller
    from regressor_ctrl.control import AdaptationOptions
    from regressor_ctrl.models.mit_arm import PaperArmModel

    for name, options in (
        ("robust", AdaptationOptions()),
        ("plain", AdaptationOptions.plain()),
    ):
        config = CaseStudyConfig(adaptation=name)
        ctrl = case_study_adaptive_controller("tracking", config, PaperArmModel(), np.zeros(4))
        assert ctrl.options == options
        # the composite and natural laws run as published (the case study's recorded runs)
        for law in ("composite", "natural"):
            ctrl = case_study_adaptive_controller(law, config, PaperArmModel(), np.zeros(4))
            inner = getattr(ctrl, "inner", ctrl)
            assert inner.options == AdaptationOptions.plain(), law
    assert CaseStudyConfig().adaptation == "robust"
    with pytest.raises(InvalidInputError, match="adaptation must be one of"):
        CaseStudyConfig(adaptation="gentle")
