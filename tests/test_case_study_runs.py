"""The runs of the paper's section 4 (regressor_ctrl.case_study.runs), findings asserted.

One run of the whole case study (9 simulations on the reduced closed-chain MIT arm, about
11 s here) is shared by the whole session (``case_study_results``, conftest.py). The
figures quoted in the comments are those measured with the default configuration
(seed 0); the bounds leave the margins explained next to each.
"""

from __future__ import annotations

import numpy as np
import pytest

from regressor_ctrl.case_study import (
    LARGE_LOAD_MASS,
    CaseStudyConfig,
    admissible_states,
    build_plant,
    run_case_study,
    true_paper_parameters,
)
from regressor_ctrl.exceptions import InvalidInputError, ModelError
from regressor_ctrl.models.mit_arm import (
    DRAWING_PARAMETERS,
    LINK_LENGTHS,
    PaperArmModel,
    paper_parameters_of,
)


@pytest.fixture
def results(case_study_results):
    """The session's one run of the default case study (tests/conftest.py)."""
    return case_study_results


def whole_run_max(run) -> np.ndarray:
    return np.maximum(run.max_error_deg, run.max_error_deg_after)


def test_adaptive_beats_pd_at_the_end_of_the_motion_without_load(results):
    pd, ad = results["no_load"]["pd"], results["no_load"]["adaptive"]
    # measured at t = 0.5 s: PD [2.82, 0.78] deg, adaptive [0.016, 0.047] deg (ratios
    # 0.006 and 0.06); a factor 4 leaves room for other noise seeds.
    assert np.all(ad.error_end_of_motion_deg < 0.25 * pd.error_end_of_motion_deg)
    # and over the regulation phase (PD [2.82, 0.78], adaptive [0.016, 0.047])
    assert np.all(ad.max_error_deg_after < 0.25 * pd.max_error_deg_after)


def test_pd_does_not_settle_with_the_large_load(results):
    pd, ad = results["large_load"]["pd"], results["large_load"]["adaptive"]
    # measured: PD still [8.5, 4.4] deg after the motion, adaptive [0.25, 0.12] deg; PD
    # gets within 1 deg for good only at t = 0.80 s on joint 1 (adaptive: 0.25 s).
    assert np.all(pd.max_error_deg_after > 3.0)
    assert np.all(pd.max_error_deg_after > 10 * ad.max_error_deg_after)
    assert pd.settling_time[0] > 0.7
    assert np.all(ad.settling_time < 0.5)  # adaptive settles during the motion


def test_computed_torque_degrades_with_the_load_most_on_joint_2(results):
    nl = results["no_load"]["computed_torque"].max_error_deg
    ll = results["large_load"]["computed_torque"].max_error_deg
    # measured: [0.24, 0.28] -> [2.54, 4.19] deg (x10.7 and x15); increases 2.30 < 3.91.
    assert np.all(ll > 4 * nl)
    increase = ll - nl
    assert increase[1] > 1.3 * increase[0]
    # with the drawing parameters and no load, computed torque is the most accurate during
    # the motion (its model is almost exact: a_true is the drawing values to 0.03 %)
    no_load = results["no_load"]
    assert np.all(no_load["computed_torque"].max_error_deg < no_load["adaptive"].max_error_deg)


def test_adaptive_is_best_with_the_large_load(results):
    ll = results["large_load"]
    ad = whole_run_max(ll["adaptive"])
    # measured: adaptive [1.13, 1.12], PD [9.47, 5.97], computed torque [2.54, 4.19] deg
    for other in ("pd", "computed_torque"):
        assert np.all(ad < 0.6 * whole_run_max(ll[other])), other


def test_warm_started_adaptive_stays_within_one_degree(results):
    warm = results["large_load_warm"]
    ad = whole_run_max(warm["adaptive"])
    # the paper's claim: within 1 deg. Measured [0.47, 0.39] deg, so 0.75 deg still holds
    # with a 50 % margin.
    assert np.all(ad < 1.0)
    assert np.all(ad < 0.75)
    # warm start halves the adaptive error of the cold large-load run (1.13, 1.12 deg)
    assert np.all(ad < 0.6 * whole_run_max(results["large_load"]["adaptive"]))
    # the learned parameters also help the fixed-parameter controller: computed torque
    # with them beats computed torque with the drawing values ([1.06, 1.90] vs [2.54, 4.19])
    ct_warm = warm["computed_torque"].max_error_deg
    assert np.all(ct_warm < 0.8 * results["large_load"]["computed_torque"].max_error_deg)
    # PD has nothing to warm-start: its entry is the large-load run
    assert (
        warm["pd"].max_error_deg.tolist() == results["large_load"]["pd"].max_error_deg.tolist()
    )


def test_large_load_keeps_every_controller_under_the_torque_limit(results):
    # the load was chosen so (peak 7.96 N.m for PD on joint 1, limit 9 N.m)
    for scenario in ("no_load", "large_load", "large_load_warm"):
        for name, run in results[scenario].items():
            assert np.all(run.peak_torque < 9.0), (scenario, name, run.peak_torque)
            assert np.all(run.saturated_fraction == 0.0)


def test_estimates_move_towards_the_true_parameters(results):
    # One point-to-point motion is not persistently exciting, so the estimates need not
    # converge; they do approach a_true: error norm 0.073 after the cold large-load run
    # (from 0.241 at a_hat = 0) and 0.036 after the warm run.
    cold, warm = results["large_load"]["adaptive"], results["large_load_warm"]["adaptive"]
    start = np.linalg.norm(cold.a_true)
    assert np.linalg.norm(cold.a_hat_final - cold.a_true) < 0.5 * start
    assert np.linalg.norm(warm.a_hat_final - warm.a_true) < 0.25 * start
    assert cold.a_hat_final[0] == pytest.approx(cold.a_true[0], rel=0.1)  # 0.199 vs 0.192


def test_true_parameters_of_the_urdf_plant_match_the_drawing_and_the_load_formula():
    config = CaseStudyConfig()
    _, a_no_load = build_plant(config)
    # mit_arm.urdf was designed so that a equals the drawing values within 1 %
    np.testing.assert_allclose(a_no_load, DRAWING_PARAMETERS, rtol=0, atol=0.01 * 0.11)
    # A point mass m at the tip of link 2 (delta = 0) adds m [l1^2, l2^2, l1 l2, 0]
    # (paper's formulas with J = 0): an independent check of the payload on the reduced
    # closed chain and of the parameter map.
    _, a_load = build_plant(config, load_mass=LARGE_LOAD_MASS)
    l1, l2 = LINK_LENGTHS
    expected = a_no_load + LARGE_LOAD_MASS * np.array([l1**2, l2**2, l1 * l2, 0.0])
    np.testing.assert_allclose(a_load, expected, rtol=0, atol=1e-10)


def test_reduced_and_closed_form_plants_give_the_same_run(results, case_study_closed_form):
    # The closed-form plant (used by the fast CLI test and the notebook) has the reduced
    # model's exact dynamics, so the same seed gives the same motion up to round-off.
    fast = case_study_closed_form
    for scenario in ("no_load", "large_load"):
        q_reduced = results[scenario]["adaptive"].log.q
        q_fast = fast[scenario]["adaptive"].log.q
        np.testing.assert_allclose(q_fast, q_reduced, rtol=0, atol=1e-8)


def test_constraint_dynamics_plant_gives_the_same_no_load_runs(results):
    # Pinocchio's constraintDynamics on the closed tree: an independent dynamics path.
    # Measured agreement with the reduced model: 1e-15 rad (the parallelogram's proximal
    # solve converges exactly); 1e-9 rad allows for other Pinocchio builds.
    other = run_case_study(CaseStudyConfig(plant="constraint"), scenarios=["no_load"])
    assert list(other.runs) == ["no_load"]
    assert set(other.findings()) == {"adaptive_beats_pd_no_load"}
    assert other.plant.startswith("constraint dynamics")
    for name, run in other["no_load"].items():
        np.testing.assert_allclose(
            run.log.q, results["no_load"][name].log.q, rtol=0, atol=1e-9, err_msg=name
        )


def test_scenario_subsets_run_what_they_need():
    with pytest.raises(InvalidInputError, match="subset"):
        run_case_study(scenarios=["heavy"])
    with pytest.raises(InvalidInputError, match="subset"):
        run_case_study(scenarios=[])


def least_squares_paper_parameters(plant, n_samples: int = 24, seed: int = 0):
    """Fit a with Y_paper(x) a = tau_plant(x) over random admissible states (lstsq)."""
    paper, pi = PaperArmModel(), np.asarray(plant.parameters)
    rows, rhs = [], []
    for x in admissible_states(n_samples, seed):
        rows.append(paper.regressor(*x))
        rhs.append(plant.regressor(*x) @ pi)
    A, b = np.vstack(rows), np.concatenate(rhs)
    a, *_ = np.linalg.lstsq(A, b, rcond=None)
    return a, float(np.linalg.norm(A @ a - b) / np.linalg.norm(b))


@pytest.mark.parametrize("load_mass", [0.0, LARGE_LOAD_MASS])
def test_true_paper_parameters_equal_a_least_squares_fit_of_the_plant_dynamics(load_mass):
    # The exact parameter map (paper_parameters_of) against the fit of the paper's
    # regressor to the reduced closed chain's torques: they agree to round-off (measured
    # <= 4e-15 relative) and the fit is exact (residual 1.2e-14): the URDF model really has
    # the paper's 4-parameter structure. 1e-10 leaves room for other BLAS builds.
    plant, a_true = build_plant(CaseStudyConfig(), load_mass=load_mass)
    a_fit, residual = least_squares_paper_parameters(plant)
    assert residual < 1e-10
    np.testing.assert_allclose(a_true, a_fit, rtol=0, atol=1e-10 * np.linalg.norm(a_fit))
    np.testing.assert_allclose(true_paper_parameters(plant), paper_parameters_of(plant))


def test_true_paper_parameters_rejects_a_model_that_is_not_the_mit_arm(planar_arm, panda):
    with pytest.raises(ModelError, match="2-DoF"):
        true_paper_parameters(panda)
    # a 2-DoF arm of other bodies (and with gravity in its plane of motion)
    with pytest.raises(ModelError, match=r"link1, link2, crank, coupler.*coupler"):
        true_paper_parameters(planar_arm)


def test_true_paper_parameters_rejects_a_model_of_another_form():
    class NotTheArm(PaperArmModel):
        def regressor(self, q, v, vr, ar):  # adds a gravity-like term in cos(q1)
            Y = super().regressor(q, v, vr, ar)
            return Y + np.cos(q[0]) * np.array([[1.0, 0, 0, 0], [0, 0, 0, 0]])

    with pytest.raises(ModelError, match="not of the paper's 4-parameter form"):
        true_paper_parameters(NotTheArm())
    np.testing.assert_allclose(
        true_paper_parameters(PaperArmModel()), DRAWING_PARAMETERS, atol=1e-14
    )


def test_the_mujoco_plant_reproduces_the_case_study_and_its_findings(results):
    # MuJoCo: the closed tree with the four-bar as a soft equality, RK4 at 10 kHz, the
    # load a welded body, the paper's friction inside MuJoCo (docs/mujoco.md). Measured
    # against the reduced plant: trajectories within 5.9e-5 rad (encoder counts flipped
    # by 1e-6 rad differences), the README table equal to its printed digits; loop
    # closure gap below 2.1e-9 m along every run.
    pytest.importorskip("mujoco", reason="the MuJoCo plant needs the `mujoco` extra")
    gaps: list[float] = []

    def closure(scenario, controller, plant):
        return lambda *args, **kw: gaps.append(plant.closure_error())

    other = run_case_study(CaseStudyConfig(plant="mujoco"), callback_factory=closure)
    assert other.plant.startswith("MuJoCo")
    assert all(other.findings().values()), other.findings()
    assert max(gaps) < 1e-8
    for scenario, runs in other.runs.items():
        for name, run in runs.items():
            ref = results[scenario][name]
            assert np.abs(run.log.q - ref.log.q).max() < 5e-4, (scenario, name)  # < 1 count
            np.testing.assert_allclose(
                run.max_error_deg, ref.max_error_deg, rtol=0, atol=5e-3, err_msg=name
            )


def test_mujoco_friction_loss_gives_the_papers_static_friction_steady_state(results):
    # MuJoCo's dry friction (0.05 N.m, the paper's Coulomb level, in place of the smooth
    # tanh term): the arm sticks inside the band |e_i| < f / (K_D Lambda_i) = 0.072 deg
    # and 0.095 deg. Measured adaptive final errors without load: 0.004 / 0.045 deg,
    # against 0.002 / 0.002 deg on the smooth-friction reduced plant.
    pytest.importorskip("mujoco", reason="the MuJoCo plant needs the `mujoco` extra")
    config = CaseStudyConfig(plant="mujoco", frictionloss=0.05)
    run = run_case_study(config, scenarios=["no_load"])["no_load"]["adaptive"]
    smooth = results["no_load"]["adaptive"].final_error_deg
    band = np.rad2deg(0.05 / (config.adaptive_kd * np.asarray(config.Lambda)))
    assert np.all(run.final_error_deg < band)
    assert run.final_error_deg.max() > 10 * smooth.max()
    late = run.log.t >= 0.8  # at rest: joint 2 does not move over the last 0.2 s
    assert np.ptp(run.log.q[late, 1]) < np.deg2rad(1e-4)


# --- stick-slip friction (CaseStudyConfig.stiction) --------------------------------------
def test_stiction_gives_the_papers_small_steady_state_errors(case_study_closed_form):
    # closed-form plant (the reduced plant gives the same numbers to 1e-4 deg), no load,
    # the stick-slip preset: break-away 0.075 N.m, Coulomb 0.05, Stribeck 0.01 rad/s.
    # Measured final errors (deg) with stiction / with the smooth friction:
    #   PD               0.0190 / 0.1201   vs 0.0024 / 0.0319
    #   computed torque  0.0715 / 0.1034   vs 0.0120 / 0.0087
    #   adaptive         0.0455 / 0.0335   vs 0.0014 / 0.0024   (robust default)
    #                    0.0091 / 0.0460   vs 0.0020 / 0.0021   (adaptation="plain")
    # The adaptive arm is stuck for 78 / 99 % of the regulation phase (plain: 94 / 99 %)
    # and does not move at all over the last 0.2 s: its errors are held inside the band
    # where the feedback K_D Lambda e cannot break the joints away,
    # F_s / (K_D Lambda_i) = 0.107 / 0.143 deg.
    # Bounds: the measured numbers to 1e-4 deg (the run is seeded and deterministic).
    from regressor_ctrl.simulation import MIT_ARM_STATIC_FRICTION

    config = CaseStudyConfig(plant="closed_form", stiction=True)
    res = run_case_study(config, scenarios=["no_load"])
    runs, smooth = res["no_load"], case_study_closed_form["no_load"]
    assert res.plant.endswith("stick-slip friction") and res.findings() == {
        "adaptive_beats_pd_no_load": True
    }
    measured = {
        "pd": [0.0190091, 0.1201246],
        "computed_torque": [0.0715074, 0.1034027],
        "adaptive": [0.0454806, 0.0334988],
    }
    for name, final in measured.items():
        np.testing.assert_allclose(runs[name].final_error_deg, final, rtol=0, atol=1e-4)
        # the worst joint's final error grows 3.8x (PD), 8.6x (computed torque), 19x
        assert runs[name].final_error_deg.max() > 3 * smooth[name].final_error_deg.max()
    adaptive = runs["adaptive"]
    band = np.rad2deg(
        MIT_ARM_STATIC_FRICTION / (config.adaptive_kd * np.asarray(config.Lambda))
    )
    assert np.all(adaptive.final_error_deg < band)
    assert np.all(adaptive.final_error_deg > 4 * smooth["adaptive"].final_error_deg)
    late = adaptive.log.t >= config.duration - 0.2
    assert np.all(adaptive.log.v[late] == 0.0) and np.all(
        adaptive.log.q[late] == adaptive.log.q[-1]
    )
    regulation = adaptive.log.t >= config.motion_time
    assert np.all(np.mean(adaptive.log.v[regulation] == 0.0, axis=0) > 0.75)


#: The default case study's errors (deg; max over the motion, final) as measured on main
#: at acbef0a, before the stick-slip model existed: the default configuration (smooth
#: friction) must give them to 1e-9 (they are in fact bit for bit the same). A change of
#: the default controllers or imperfections changes them: re-measure then. The rows of the
#: adaptive controller (and of computed torque with its learned parameters) are those of
#: the robust adaptation, the default since issue 9 (ROBUST_NUMBERS below); the paper's
#: plain law, CaseStudyConfig(adaptation="plain"), gives the acbef0a rows below bit for
#: bit (measured: largest relative difference 0; not re-run here, a reduced-plant case
#: study is 11 s).
DEFAULT_NUMBERS = {
    ("no_load", "pd"): (
        [3.684383803653807, 1.755602288123987],
        [0.0024381579209737957, 0.03192631679912926],
    ),
    ("no_load", "computed_torque"): (
        [0.2365864138801836, 0.2806885085762972],
        [0.01200432067989374, 0.008714485150898864],
    ),
    ("no_load", "adaptive"): (
        [0.6934502321978495, 0.42654891162181696],
        [0.002003761274140877, 0.0020829316973514068],
    ),
    ("large_load", "pd"): (
        [9.470759090475491, 5.969714462154873],
        [0.38241700073344015, 0.033331822922178206],
    ),
    ("large_load", "computed_torque"): (
        [2.539176904059609, 4.194398180138047],
        [0.012883099594222347, 0.002070008797634927],
    ),
    ("large_load", "adaptive"): (
        [1.1332494589487767, 1.1242504624369694],
        [0.0299865432235811, 0.02564163834403042],
    ),
    ("large_load_warm", "computed_torque"): (
        [1.0548994351136771, 1.9016678836406935],
        [0.037867770792502344, 0.03910643362751202],
    ),
    ("large_load_warm", "adaptive"): (
        [0.47337908556308966, 0.38703699447142254],
        [0.0016524703173664277, 0.0007861862095213393],
    ),
}


#: The rows of DEFAULT_NUMBERS that the robust default changed, as measured with it.
ROBUST_NUMBERS = {
    ("no_load", "adaptive"): (
        [0.6949365284368161, 0.4261387943323566],
        [0.001384210770398862, 0.0023755994792938983],
    ),
    ("large_load", "adaptive"): (
        [1.13253070755747, 1.1207574978819663],
        [0.02988828497178419, 0.025854740002575573],
    ),
    ("large_load_warm", "computed_torque"): (
        [1.051184609213416, 1.9126308390909852],
        [0.03698675794431062, 0.038765989139885146],
    ),
    ("large_load_warm", "adaptive"): (
        [0.4704784760005893, 0.39251295362863386],
        [0.002020715552284216, 0.0004930643535778605],
    ),
}


def test_default_case_study_is_unchanged_by_the_stick_slip_model(results):
    assert not results.config.stiction
    assert results.config.plant_imperfections.static_friction is None
    assert results.config.adaptation == "robust"
    for (scenario, controller), (max_error, final) in {
        **DEFAULT_NUMBERS,
        **ROBUST_NUMBERS,
    }.items():
        run = results[scenario][controller]
        np.testing.assert_allclose(run.max_error_deg, max_error, rtol=1e-9, atol=0)
        np.testing.assert_allclose(run.final_error_deg, final, rtol=1e-9, atol=0)


# --- other adaptation laws (CaseStudyConfig.law) ----------------------------------------
def _paper_error(run) -> float:
    return float(np.linalg.norm(run.a_hat_final - run.a_true) / np.linalg.norm(run.a_true))


def test_composite_law_keeps_the_findings_and_estimates_better(case_study_closed_form):
    # closed-form plant, large load: relative error of the final a_hat, tracking 30 %
    # (the shared closed-form run), composite with BGF 19.7 % (measured)
    config = CaseStudyConfig(plant="closed_form", law="composite")
    res = run_case_study(config, scenarios=["large_load"])
    composite = res["large_load"]["adaptive"]
    tracking = case_study_closed_form["large_load"]["adaptive"]
    assert _paper_error(composite) < 0.8 * _paper_error(tracking)
    assert np.all(whole_run_max(composite) < 1.5)  # measured 1.00, 1.37 deg
    assert res.findings()["adaptive_best_large_load"]


def test_natural_law_warm_start_continues_from_the_full_estimate():
    # natural adapts the URDF's 40 parameters from the file's (no-load) values; the warm
    # run starts from the large-load run's 40-vector (not from its 4-parameter image):
    # measured final errors 32 % after the large-load run, 6.2 % after the warm run
    config = CaseStudyConfig(plant="closed_form", law="natural")
    res = run_case_study(config, scenarios=["large_load_warm"])
    first, warm = res["large_load"]["adaptive"], res["large_load_warm"]["adaptive"]
    assert first.a_hat_final.shape == (4,)
    assert _paper_error(warm) < 0.1 < _paper_error(first)
    assert np.all(whole_run_max(warm) < 0.5)  # measured 0.22, 0.34 deg
    assert res.findings()["warm_adaptive_within_1deg"]


def test_unknown_law_is_rejected():
    with pytest.raises(InvalidInputError, match="law must be one of"):
        CaseStudyConfig(law="gradient")
