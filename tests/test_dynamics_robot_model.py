"""RobotModel: the Slotine-Li identities, dynamics properties, copies and kinematics.

Tolerances. Every identity below compares two double-precision evaluations of the same
rigid-body quantity (a few hundred flops per entry, condition ~1): rounding gives
~1e-15 relative (measured over 50 random states per model: <= 5e-15). We assert 1e-10
relative to the magnitude of the terms being compared, the issue's "about 1e-10": loose
enough to be
robust to summation order, tight enough that any wrong term (a missing C column,
a wrong sign, gravity in the wrong slot) fails by many orders of magnitude.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.dynamics.slotine_li import SlotineLiRegressor
from regressor_ctrl.exceptions import MissingInertiaWarning

RTOL = 1e-10
MODEL_FIXTURES = [
    "planar_arm",
    "double_pendulum",
    "ur5",
    "panda",
    "random_revolute_tree",
    "multi_dof_tree",
    # continuous joints, one angle each (issue 8, item 1)
    "continuous_arm",
    "double_pendulum_continuous",
    "kinova",
    "tiago_no_hand",
    "bravo7_no_ee",
]


def _state(model: RobotModel, rng: np.random.Generator):
    q = model.random_configuration(rng)
    v, vr, ar = rng.normal(size=(3, model.nv))
    return q, v, vr, ar


def _close(a: np.ndarray, b: np.ndarray, scale: float) -> float:
    """Max abs difference divided by the scale of the compared terms."""
    return float(np.abs(a - b).max() / scale)


@pytest.mark.parametrize("fixture", MODEL_FIXTURES)
def test_regressor_times_parameters_is_H_ar_plus_C_vr_plus_g(fixture, request, rng):
    model: RobotModel = request.getfixturevalue(fixture)
    for _ in range(5):
        q, v, vr, ar = _state(model, rng)
        H, C, g = model.mass_matrix(q), model.coriolis_matrix(q, v), model.gravity(q)
        terms = [H @ ar, C @ vr, g]
        scale = max(np.abs(t).max() for t in terms)
        Y = model.regressor(q, v, vr, ar)
        assert Y.shape == (model.nv, model.n_params)
        assert _close(Y @ model.parameters, sum(terms), scale) < RTOL


@pytest.mark.parametrize("fixture", MODEL_FIXTURES)
def test_regressor_with_v_in_both_slots_is_rnea(fixture, request, rng):
    model: RobotModel = request.getfixturevalue(fixture)
    for _ in range(5):
        q, v, _, a = _state(model, rng)
        tau = pin.rnea(model.pinocchio_model, model.pinocchio_model.createData(), q, v, a)
        assert np.allclose(model.inverse_dynamics(q, v, a), tau, rtol=0, atol=1e-14 * 1e2)
        Y = model.regressor(q, v, v, a)
        assert _close(Y @ model.parameters, tau, np.abs(tau).max()) < RTOL


def test_regressor_differs_from_raw_pinocchio_regressor_called_with_vr(panda, rng):
    # The common mistake Y_P(q, vr, ar) gives C(q, vr) vr, not C(q, v) vr: it must differ.
    q, v, vr, ar = _state(panda, rng)
    raw = pin.computeJointTorqueRegressor(
        panda.pinocchio_model, panda.pinocchio_model.createData(), q, vr, ar
    )
    diff = np.abs((panda.regressor(q, v, vr, ar) - raw) @ panda.parameters).max()
    assert diff > 1e-2


@pytest.mark.parametrize("fixture", MODEL_FIXTURES)
def test_mass_matrix_is_symmetric_positive_definite(fixture, request, rng):
    model: RobotModel = request.getfixturevalue(fixture)
    for _ in range(5):
        H = model.mass_matrix(model.random_configuration(rng))
        assert np.array_equal(H, H.T)
        assert np.linalg.eigvalsh(H).min() > 0.0


@pytest.mark.parametrize("fixture", MODEL_FIXTURES)
def test_Hdot_minus_2C_is_skew_symmetric_along_a_trajectory(fixture, request, rng):
    # Trajectory q(t) = integrate(q0, v t): constant velocity v in the tangent space.
    # Hdot(0) by central differences D(h) = (H(h) - H(-h)) / 2h with Richardson
    # extrapolation (4 D(h) - D(2h)) / 3: truncation O(h^4) ~ 1e-14 |H| for h = 3e-4 and
    # |v| ~ 1, rounding ~ eps |H| / h ~ 1e-12 |H|. Measured worst over 50 states per model:
    # 4e-12 relative. Tolerance 1e-10 relative to |Hdot| + |H| |v|. (C^T would pass this
    # check too, hence the second assertion: C v is the Coriolis torque of rnea.)
    model: RobotModel = request.getfixturevalue(fixture)
    pm, h = model.pinocchio_model, 3e-4
    for _ in range(3):
        q0, v, _, _ = _state(model, rng)

        def D(step, q0=q0, v=v):
            return (
                model.mass_matrix(pin.integrate(pm, q0, v * step))
                - model.mass_matrix(pin.integrate(pm, q0, -v * step))
            ) / (2 * step)

        Hdot = (4 * D(h) - D(2 * h)) / 3
        N = Hdot - 2 * model.coriolis_matrix(q0, v)
        scale = np.abs(Hdot).max() + np.abs(model.mass_matrix(q0)).max() * np.abs(v).max()
        assert np.abs(N + N.T).max() / scale < 1e-10
        # and C v is the Coriolis/centrifugal torque of rnea
        nle = pin.nonLinearEffects(pm, pm.createData(), q0, v) - model.gravity(q0)
        assert _close(model.coriolis_matrix(q0, v) @ v, nle, np.abs(nle).max()) < RTOL


@pytest.mark.parametrize("fixture", MODEL_FIXTURES)
def test_forward_dynamics_inverts_inverse_dynamics(fixture, request, rng):
    model: RobotModel = request.getfixturevalue(fixture)
    q, v, _, a = _state(model, rng)
    tau = model.inverse_dynamics(q, v, a)
    a_back = model.forward_dynamics(q, v, tau)
    # cond(H) up to 1e4 on these models (multi_dof_tree): a backward-stable solve errs
    # <= cond(H) eps |a| ~ 2e-12 relative; measured worst over 200 states per model
    # 2.8e-13 (multi_dof_tree), asserted 1e-11
    assert _close(a_back, a, np.abs(a).max()) < 1e-11


@pytest.mark.parametrize("fixture", MODEL_FIXTURES)
def test_unchecked_kernels_are_the_checked_ones(fixture, request, rng):
    # the simulator's inner loop: same Pinocchio calls without validation, bit for bit;
    # crba's binding returns the full matrix, lower triangle copied from the upper one
    # (the regressor kernel of the controllers too, also against SlotineLiRegressor's
    # own evaluation of the same formula)
    model: RobotModel = request.getfixturevalue(fixture)
    pm, pd = model.pinocchio_model, model.pinocchio_model.createData()
    sl = SlotineLiRegressor(pm, pd)
    for _ in range(3):
        q, v, vr, a = _state(model, rng)
        Y = model.regressor(q, v, vr, a)
        assert np.array_equal(model.regressor_unchecked(q, v, vr, a), Y)
        if (
            model.regressor_path == "fast"
            and not model.extra_columns
            and not model.mimic_joints
        ):
            assert np.array_equal(sl.fast(q, v, vr, a), Y)
        tau = model.inverse_dynamics(q, v, a)
        assert np.array_equal(model.forward_dynamics_unchecked(q, v, tau),
                              model.forward_dynamics(q, v, tau))  # fmt: skip
        assert np.array_equal(model.inverse_dynamics_unchecked(q, v, a), tau)
        M = pin.crba(pm, pd, q)
        assert np.array_equal(M, np.triu(M) + np.triu(M, 1).T)
        assert np.array_equal(model.mass_matrix_unchecked(q), model.mass_matrix(q))


def test_parameters_are_the_urdf_inertias_with_readable_names(panda):
    pm = panda.pinocchio_model
    assert panda.nv == 7 and panda.n_params == 70 == len(panda.parameter_names)
    assert panda.joint_names == [f"panda_joint{k}" for k in range(1, 8)]
    assert panda.link_names == [f"panda_link{k}" for k in range(1, 8)]
    i = panda.parameter_names.index("panda_link3.Ixy")
    assert panda.parameters[i] == pm.inertias[3].toDynamicParameters()[5]
    assert panda.parameter_names[20:24] == [
        "panda_link3.m",
        "panda_link3.mcx",
        "panda_link3.mcy",
        "panda_link3.mcz",
    ]
    with pytest.raises(ValueError):
        panda.parameters[0] = 1.0  # read-only


def test_with_parameters_returns_an_independent_model_with_the_new_dynamics(ur5, rng):
    # heavier bodies, same centres of mass and shapes (every body 1.5 times denser: all
    # 10 entries scale; scaling m and h alone would leave I_c = I_O - m S(c)^T S(c)
    # negative, which with_parameters refuses)
    pi = 1.5 * ur5.parameters
    heavy = ur5.with_parameters(pi)
    assert heavy is not ur5 and heavy.pinocchio_model is not ur5.pinocchio_model
    assert np.array_equal(heavy.parameters, pi)
    assert not np.array_equal(ur5.parameters, pi)  # the original is untouched
    q, v, vr, ar = _state(ur5, rng)
    lhs = heavy.regressor(q, v, vr, ar) @ pi
    rhs = heavy.mass_matrix(q) @ ar + heavy.coriolis_matrix(q, v) @ vr + heavy.gravity(q)
    assert _close(lhs, rhs, np.abs(rhs).max()) < RTOL
    # the regressor depends on the kinematics only
    assert np.allclose(heavy.regressor(q, v, vr, ar), ur5.regressor(q, v, vr, ar), atol=1e-12)
    # gravity is linear in the masses here (com unchanged): scaled by 1.5 except rotor terms
    assert _close(heavy.gravity(q), 1.5 * ur5.gravity(q), np.abs(ur5.gravity(q)).max()) < RTOL


def test_frame_kinematics_match_finite_differences(planar_arm, rng):
    # tip = l1 e(q1) + 0.34 e(q1 + q2) in the x-z plane, angles from +x towards +z
    q = np.array([0.3, -0.7])
    tip = planar_arm.frame_position(q, "tip")
    l1, l2 = 0.37, 0.34
    expected = np.array(
        [
            l1 * np.cos(q[0]) + l2 * np.cos(q.sum()),
            0.0,
            l1 * np.sin(q[0]) + l2 * np.sin(q.sum()),
        ]
    )
    assert np.allclose(tip, expected, rtol=0, atol=1e-15)
    J = planar_arm.frame_jacobian(q, "tip")
    J_expected = np.array(
        [
            [-l1 * np.sin(q[0]) - l2 * np.sin(q.sum()), -l2 * np.sin(q.sum())],
            [0.0, 0.0],
            [l1 * np.cos(q[0]) + l2 * np.cos(q.sum()), l2 * np.cos(q.sum())],
        ]
    )
    assert J.shape == (3, 2) and np.allclose(J, J_expected, rtol=0, atol=1e-15)
    # dJ/dt v by central differences of J along q + v t (error ~ h^2 |v|^3 ~ 1e-12)
    v, h = np.array([0.8, -1.3]), 1e-5
    Jd_v = (
        (
            planar_arm.frame_jacobian(q + h * v, "tip")
            - planar_arm.frame_jacobian(q - h * v, "tip")
        )
        @ v
        / (2 * h)
    )
    assert np.allclose(planar_arm.frame_jacobian_dot_v(q, v, "tip"), Jd_v, rtol=0, atol=1e-9)


def test_frame_jacobian_dot_v_on_panda(panda, rng):
    # Richardson-extrapolated central differences (the helper below) at h = 3e-4:
    # truncation O(h^4 |v|^5) and rounding ~ eps |J| / h ~ 3e-13; measured worst over 50
    # states 9.1e-13 relative (plain central differences at h = 1e-6: 2.6e-10), asserted
    # 1e-11.
    for _ in range(5):
        q, v, _, _ = _state(panda, rng)
        jdv = panda.frame_jacobian_dot_v(q, v, "panda_hand")
        fd = _jacobian_rate_by_finite_differences(panda, q, v, "panda_hand", h=3e-4) @ v
        assert _close(jdv, fd, max(1.0, float(np.abs(jdv).max()))) < 1e-11


def _jacobian_rate_by_finite_differences(model, q, v, frame, h=1e-3):
    """d/dt J(q(t)) at t = 0 along q(t) = integrate(q, t v) (constant velocity v).

    Richardson-extrapolated central differences: truncation O(h^4 |v|^5) ~ 1e-12 and
    rounding ~ eps |J| / h ~ 1e-13 for h = 1e-3 (measured <= 2.3e-11 relative on UR5).
    """
    pm = model.pinocchio_model

    def rate(k):
        Jp = model.frame_jacobian(pin.integrate(pm, q, k * v), frame)
        Jm = model.frame_jacobian(pin.integrate(pm, q, -k * v), frame)
        return (Jp - Jm) / (2 * k)

    return (4 * rate(h) - rate(2 * h)) / 3


@pytest.mark.parametrize("fixture", MODEL_FIXTURES)
def test_frame_jacobian_dot_is_the_time_derivative_of_the_frame_jacobian(
    fixture, request, rng
):
    # Pinocchio's LOCAL_WORLD_ALIGNED time variation, linear rows, against (a) finite
    # differences of frame_jacobian along the motion (tolerance 1e-9 relative: 40x the
    # worst FD error measured, see the helper) and (b) the exact identity
    # Jdot v == frame_jacobian_dot_v (rounding only: measured <= 1e-14, asserted 1e-12).
    model = request.getfixturevalue(fixture)
    frame = model.frame_names[-1]
    for _ in range(5):
        q, v, _, _ = _state(model, rng)
        dJ = model.frame_jacobian_dot(q, v, frame)
        assert dJ.shape == (3, model.nv)
        scale = max(1.0, float(np.abs(dJ).max()))
        fd = _jacobian_rate_by_finite_differences(model, q, v, frame)
        assert _close(dJ, fd, scale) < 1e-9
        jdv = model.frame_jacobian_dot_v(q, v, frame)
        assert _close(dJ @ v, jdv, max(1.0, float(np.abs(jdv).max()))) < 1e-12


def test_frame_jacobian_dot_of_the_planar_arm_is_the_closed_form(planar_arm):
    # J columns: d/dq of tip = l1 e(q1) + l2 e(q1 + q2); dJ/dt differentiates once more.
    q, v = np.array([0.3, -0.7]), np.array([0.8, -1.3])
    l1, l2 = 0.37, 0.34
    c1, s1, c12, s12 = np.cos(q[0]), np.sin(q[0]), np.cos(q.sum()), np.sin(q.sum())
    w1, w12 = v[0], v.sum()
    expected = np.array(
        [
            [-l1 * c1 * w1 - l2 * c12 * w12, -l2 * c12 * w12],
            [0.0, 0.0],
            [-l1 * s1 * w1 - l2 * s12 * w12, -l2 * s12 * w12],
        ]
    )
    assert np.allclose(
        planar_arm.frame_jacobian_dot(q, v, "tip"), expected, rtol=0, atol=1e-15
    )


def test_models_keep_the_urdf_they_were_loaded_from(planar_arm_urdf, tmp_path, monkeypatch):
    from pathlib import Path

    from regressor_ctrl.dynamics import add_payload
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

    (tmp_path / "arm.urdf").write_text(planar_arm_urdf, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    from_file = RobotModel.from_urdf("arm.urdf")  # relative path: stored absolute
    assert from_file.urdf_path == tmp_path / "arm.urdf" and from_file.urdf_path.is_absolute()
    assert from_file.urdf_xml == planar_arm_urdf
    from_text = RobotModel.from_urdf(planar_arm_urdf)
    assert from_text.urdf_path is None and from_text.urdf_xml == planar_arm_urdf
    ur5 = RobotModel.from_example_robot_data("ur5")
    assert ur5.urdf_path.name == "ur5_robot.urdf" and ur5.urdf_path.is_file()
    assert ur5.urdf_xml == ur5.urdf_path.read_text(encoding="utf-8")
    # copies keep it (their inertias differ from the file's; kinematics and shapes do not)
    for copy in (
        ur5.with_parameters(1.1 * ur5.parameters),
        add_payload(ur5, "wrist_3_link", 1.0),
    ):
        assert (copy.urdf_path, copy.urdf_xml) == (ur5.urdf_path, ur5.urdf_xml)
    # a closed chain through its tree, also after with_parameters
    mit = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    for tree in (mit.tree, mit.with_parameters(mit.parameters).tree):
        assert tree.urdf_path == Path(MIT_ARM_URDF).resolve()
        assert "<loop_closure" in tree.urdf_xml
    wrapped = RobotModel.from_pinocchio(ur5.pinocchio_model)
    assert wrapped.urdf_path is None and wrapped.urdf_xml is None


def test_random_configuration_respects_joint_limits_and_is_seeded(panda):
    pm = panda.pinocchio_model
    qs = np.array([panda.random_configuration(np.random.default_rng(s)) for s in range(50)])
    assert np.all(qs >= pm.lowerPositionLimit) and np.all(qs <= pm.upperPositionLimit)
    assert np.array_equal(panda.random_configuration(7), panda.random_configuration(7))
    assert panda.neutral_configuration().shape == (7,)


def test_random_configuration_of_a_floating_base_is_normalised(multi_dof_tree):
    pm = multi_dof_tree.pinocchio_model
    for s in range(10):
        q = multi_dof_tree.random_configuration(s)
        assert q.shape == (pm.nq,) and pin.isNormalized(pm, q, 1e-12)


def test_fast_path_is_chosen_for_1dof_trees_and_general_otherwise(
    panda, random_revolute_tree, multi_dof_tree
):
    assert panda.regressor_path == "fast"
    assert random_revolute_tree.regressor_path == "fast"
    assert multi_dof_tree.regressor_path == "general"


def test_floating_base_from_urdf_uses_a_free_flyer_root(planar_arm_urdf, rng):
    with pytest.warns(MissingInertiaWarning, match="1 moving body has no mass.*: base;"):
        model = RobotModel.from_urdf(planar_arm_urdf, floating_base=True)
    assert model.nv == 8 and model.nq == 9 and model.joint_names[0] == "root_joint"
    assert model.regressor_path == "general"
    q, v, vr, ar = _state(model, rng)
    rhs = model.mass_matrix(q) @ ar + model.coriolis_matrix(q, v) @ vr + model.gravity(q)
    assert (
        _close(model.regressor(q, v, vr, ar) @ model.parameters, rhs, np.abs(rhs).max()) < RTOL
    )


def test_locked_joints_freeze_the_named_joints(planar_arm_urdf):
    model = RobotModel.from_urdf(planar_arm_urdf, locked_joints=["elbow"])
    assert model.nv == 1 and model.joint_names == ["shoulder"]
    # link2 is merged into link1: total mass
    assert np.isclose(model.parameters[0], 0.9 + 0.6, rtol=0, atol=1e-15)


def test_gravity_option_sets_the_world_gravity(planar_arm_urdf):
    model = RobotModel.from_urdf(planar_arm_urdf, gravity=[0.0, 0.0, 0.0])
    assert np.array_equal(model.gravity(np.array([0.4, 0.2])), np.zeros(2))


def test_panda_keeps_its_fingers_as_one_coordinate_when_asked():
    # panda_finger_joint2 mimics panda_finger_joint1: one coordinate for both
    model = RobotModel.from_example_robot_data("panda", locked_joints=())
    assert model.nv == 8 and model.joint_names[-1] == "panda_finger_joint1"


# --- bad input ---------------------------------------------------------------------------
STATE_ARGS = ["q", "v", "vr", "ar"]


def _good_state(model):
    return {
        "q": model.neutral_configuration(),
        "v": np.full(model.nv, 0.1),
        "vr": np.full(model.nv, 0.2),
        "ar": np.full(model.nv, 0.3),
    }


@pytest.mark.parametrize("arg", STATE_ARGS)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("fixture", ["panda", "multi_dof_tree"])
def test_nan_or_inf_in_any_regressor_input_raises_non_finite_error(fixture, arg, bad, request):
    from regressor_ctrl.exceptions import NonFiniteError

    model = request.getfixturevalue(fixture)
    state = _good_state(model)
    state[arg] = state[arg].copy()
    state[arg][1] = bad
    with pytest.raises(NonFiniteError) as info:
        model.regressor(**state)
    assert info.value.name == arg and info.value.indices == [1]
    assert str(info.value) == (
        f"{arg} contains NaN or inf at index [1]; check the sensor or the upstream computation"
    )


def test_nan_in_v_with_zero_ar_is_still_caught(panda):
    # the cheap finiteness probe multiplies entries: inf * 0 must not hide anything
    from regressor_ctrl.exceptions import NonFiniteError

    state = {k: np.zeros(7) for k in STATE_ARGS}
    state["q"] = panda.neutral_configuration()
    for arg in ["v", "vr", "ar", "q"]:
        s = {k: x.copy() for k, x in state.items()}
        s[arg][3] = np.inf
        with pytest.raises(NonFiniteError, match=f"^{arg} contains NaN or inf at index"):
            panda.regressor(**s)


def test_huge_but_finite_inputs_are_not_mistaken_for_non_finite(panda):
    # overflow of the finiteness probe (sum = inf) falls back to the exact per-argument
    # check, which passes; the torques then overflow, hence the silenced FP warnings
    q = panda.neutral_configuration()
    v = np.zeros(7)
    v[:2] = 1e308
    with np.errstate(all="ignore"):
        Y = panda.regressor(q, v, np.zeros(7), np.zeros(7))
    assert Y.shape == (7, 70)


@pytest.mark.parametrize("arg", STATE_ARGS)
def test_wrong_shapes_raise_shape_error_with_the_expected_shape(arg, panda):
    from regressor_ctrl.exceptions import ShapeError

    for wrong in (np.zeros(6), np.zeros((7, 1)), np.zeros(8), 0.5):
        state = _good_state(panda)
        state[arg] = wrong
        with pytest.raises(ShapeError) as info:
            panda.regressor(**state)
        got = np.shape(wrong)
        assert str(info.value) == f"{arg} must have shape (7,), got {got}"


@pytest.mark.parametrize(
    "wrong",
    [np.zeros(7, dtype=complex), np.zeros(7, dtype=bool), np.array(["0"] * 7), [None] * 7],
)
def test_non_real_dtypes_raise_dtype_error(wrong, panda):
    from regressor_ctrl.exceptions import DtypeError, ShapeError

    state = _good_state(panda)
    state["vr"] = wrong
    with pytest.raises(DtypeError, match=r"^vr must be a real-valued") as info:
        panda.regressor(**state)
    assert isinstance(info.value, ShapeError)


def test_ragged_input_raises_shape_error(panda):
    from regressor_ctrl.exceptions import ShapeError

    state = _good_state(panda)
    state["v"] = [[0.0, 1.0], [2.0]]
    with pytest.raises(ShapeError, match=r"^v must have shape"):
        panda.regressor(**state)


def test_lists_and_integer_arrays_are_accepted_and_give_the_same_regressor(panda):
    state = _good_state(panda)
    Y = panda.regressor(**state)
    as_lists = {k: x.tolist() for k, x in state.items()}
    assert np.array_equal(panda.regressor(**as_lists), Y)
    ints = dict(state, ar=np.arange(7))
    assert np.array_equal(
        panda.regressor(**ints), panda.regressor(**dict(state, ar=np.arange(7.0)))
    )


def test_every_dynamics_method_validates_its_inputs(panda):
    from regressor_ctrl.exceptions import NonFiniteError, ShapeError

    q, v = panda.neutral_configuration(), np.zeros(7)
    bad_q = q.copy()
    bad_q[0] = np.nan
    calls = {
        "mass_matrix": lambda x: panda.mass_matrix(x),
        "gravity": lambda x: panda.gravity(x),
        "coriolis_matrix": lambda x: panda.coriolis_matrix(x, v),
        "inverse_dynamics": lambda x: panda.inverse_dynamics(x, v, v),
        "forward_dynamics": lambda x: panda.forward_dynamics(x, v, v),
        "frame_position": lambda x: panda.frame_position(x, "panda_hand"),
        "frame_jacobian": lambda x: panda.frame_jacobian(x, "panda_hand"),
        "frame_jacobian_dot_v": lambda x: panda.frame_jacobian_dot_v(x, v, "panda_hand"),
        "frame_jacobian_dot": lambda x: panda.frame_jacobian_dot(x, v, "panda_hand"),
    }
    for name, call in calls.items():
        with pytest.raises(NonFiniteError, match=r"^q contains NaN"):
            call(bad_q)
        with pytest.raises(ShapeError, match=r"^q must have shape \(7,\), got \(9,\)"):
            call(np.zeros(9))
        assert np.all(np.isfinite(call(q))), name
    with pytest.raises(ShapeError, match=r"^tau must have shape \(7,\)"):
        panda.forward_dynamics(q, v, np.zeros(3))
    with pytest.raises(NonFiniteError, match=r"^a contains NaN"):
        panda.inverse_dynamics(q, v, np.full(7, np.nan))


def test_unknown_frame_lists_the_frames(panda):
    from regressor_ctrl.exceptions import UnknownNameError

    with pytest.raises(
        UnknownNameError, match=r"^unknown frame 'gripper'; available frames: "
    ):
        panda.frame_position(panda.neutral_configuration(), "gripper")


def test_frame_ids_resolve_once_and_stay_those_of_pinocchio(panda):
    # frame_id remembers resolved names (the Cartesian controller's hot path asks three
    # times a step); every answer is Pinocchio's BODY frame id, and an unknown name
    # still raises after other names were remembered.
    from regressor_ctrl.exceptions import UnknownNameError

    pm = panda.pinocchio_model
    for _ in range(2):
        for name in ("panda_hand", "panda_link7", "panda_joint4"):
            fid = panda.frame_id(name)
            assert type(fid) is int and pm.frames[fid].name == name
        assert panda.frame_id("panda_hand") == pm.getFrameId("panda_hand", pin.BODY)
    with pytest.raises(UnknownNameError, match="unknown frame 'gripper'"):
        panda.frame_id("gripper")
    with pytest.raises(UnknownNameError):
        panda.frame_id(7)  # type: ignore[arg-type]


def test_non_normalised_quaternion_is_rejected(multi_dof_tree):
    from regressor_ctrl.exceptions import InvalidInputError

    q = multi_dof_tree.neutral_configuration()
    q[3:7] = [0.0, 0.0, 0.0, 2.0]  # free-flyer quaternion of norm 2
    z = np.zeros(multi_dof_tree.nv)
    with pytest.raises(InvalidInputError, match="not normalised"):
        multi_dof_tree.regressor(q, z, z, z)


def test_with_parameters_rejects_bad_vectors(ur5):
    from regressor_ctrl.exceptions import ModelError, NonFiniteError, ShapeError

    with pytest.raises(ShapeError, match=r"^pi must have shape \(60,\), got \(59,\)"):
        ur5.with_parameters(np.ones(59))
    pi = ur5.parameters.copy()
    pi[5] = np.inf
    with pytest.raises(NonFiniteError, match=r"^pi contains NaN or inf at index \[5\]"):
        ur5.with_parameters(pi)
    pi = ur5.parameters.copy()
    pi[10] = 0.0  # mass of body 2
    with pytest.raises(
        ModelError, match=r"would get mass 0\.0; every body needs a positive mass"
    ):
        ur5.with_parameters(pi)


def test_from_pinocchio_rejects_other_objects():
    from regressor_ctrl.exceptions import ModelError

    with pytest.raises(ModelError, match=r"expected a pinocchio\.Model, got str"):
        RobotModel.from_pinocchio("panda")


def test_robot_model_satisfies_the_library_protocols(panda):
    from regressor_ctrl.protocol import DynamicsModel, KinematicModel

    assert isinstance(panda, DynamicsModel) and isinstance(panda, KinematicModel)


CONTINUOUS = [
    "continuous_arm",
    "double_pendulum_continuous",
    "kinova",
    "tiago_no_hand",
    "bravo7_no_ee",
]


@pytest.mark.parametrize("fixture", CONTINUOUS)
def test_continuous_joints_are_one_angle_each_and_match_pinocchios_cos_sin_model(
    fixture, request, rng
):
    """The angle model against Pinocchio's own (cos, sin) model of the same URDF.

    The reference is ``pinocchio.buildModel`` of the file, untouched (continuous joints
    with nq = 2), evaluated at ``(cos theta, sin theta)``: H, rnea, the raw regressor and
    every frame placement agree to rounding (measured <= 4e-16 relative); angles beyond
    pi (here up to 3 pi) are accepted and equal their value minus 2 pi.
    """
    from regressor_ctrl.dynamics.coordinates import pinocchio_configuration

    model: RobotModel = request.getfixturevalue(fixture)
    ref = pin.buildModelFromUrdf(str(model.urdf_path))
    n_cont = sum(ref.joints[j].shortname().startswith("JointModelRUB") or
                 ref.joints[j].shortname() == "JointModelRevoluteUnboundedUnaligned"
                 for j in range(1, ref.njoints))  # fmt: skip
    assert n_cont == len(model.continuous_joints) > 0
    assert model.nq == model.nv == ref.nv == ref.nq - n_cont
    assert model.regressor_path == "fast"
    rd = ref.createData()
    for _ in range(3):
        q, v, vr, ar = _state(model, rng)
        q = q + 2 * np.pi * np.isin(model.dof_names, model.continuous_joints)  # > pi
        qp = pinocchio_configuration(ref, q)
        H = pin.crba(ref, rd, qp)
        H = np.triu(H) + np.triu(H, 1).T
        assert _close(model.mass_matrix(q), H, np.abs(H).max()) < RTOL
        tau = pin.rnea(ref, rd, qp, v, ar)
        assert _close(model.inverse_dynamics(q, v, ar), tau, np.abs(tau).max()) < RTOL
        C = pin.computeCoriolisMatrix(ref, rd, qp, v)
        rhs = H @ ar + C @ vr + pin.computeGeneralizedGravity(ref, rd, qp)
        Y = model.regressor(q, v, vr, ar)
        assert _close(Y @ model.parameters, rhs, np.abs(rhs).max()) < RTOL
        pin.framesForwardKinematics(ref, rd, qp)
        for frame in (model.frame_names[-1], model.link_names[-1]):
            p = rd.oMf[ref.getFrameId(frame)].translation
            assert np.allclose(model.frame_position(q, frame), p, rtol=0, atol=1e-12)


def test_continuous_joint_angles_are_unbounded_and_drawn_in_minus_pi_pi(continuous_arm):
    m = continuous_arm
    assert m.continuous_joints == ("yaw", "wrist_roll")
    assert m.joint_names == ["yaw", "shoulder", "wrist_roll"]
    qs = np.array([m.random_configuration(s) for s in range(200)])
    assert np.all(np.abs(qs) <= np.pi) and qs[:, [0, 2]].min() < -3.0
    assert np.all(np.abs(qs[:, 1]) <= 2.0)  # the revolute joint keeps its URDF limits
    assert np.array_equal(m.neutral_configuration(), np.zeros(3))
    # a continuous joint is a plain angle: 2 pi more is the same pose, same torque
    q = np.array([0.3, -0.4, 1.1])
    shifted = q + np.array([2 * np.pi, 0.0, -4 * np.pi])
    assert np.allclose(m.gravity(shifted), m.gravity(q), rtol=0, atol=1e-13)
    with_payload = m.with_parameters(m.parameters)
    assert with_payload.continuous_joints == m.continuous_joints


def test_frame_kinematics_on_a_floating_base_model(multi_dof_tree, rng):
    # velocity of the frame origin = J v, and dJ/dt v, by central differences along
    # q(t) = integrate(q, v t) with h = 1e-6: truncation h^2 |v|^3 ~ 1e-11, rounding
    # eps |p| / h ~ 1e-9 dominates (measured worst over 50 states: 1.3e-9 and 2.8e-9).
    m, pm = multi_dof_tree, multi_dof_tree.pinocchio_model
    q = m.random_configuration(rng)
    v = rng.normal(size=m.nv)
    h = 1e-6
    p_plus = m.frame_position(pin.integrate(pm, q, v * h), "body7")
    p_minus = m.frame_position(pin.integrate(pm, q, -v * h), "body7")
    J = m.frame_jacobian(q, "body7")
    assert np.allclose(J @ v, (p_plus - p_minus) / (2 * h), rtol=0, atol=1e-8)
    Jd_v = (
        (
            m.frame_jacobian(pin.integrate(pm, q, v * h), "body7")
            - m.frame_jacobian(pin.integrate(pm, q, -v * h), "body7")
        )
        @ v
        / (2 * h)
    )
    assert np.allclose(m.frame_jacobian_dot_v(q, v, "body7"), Jd_v, rtol=0, atol=1e-7)


# what example-robot-data's files are, which the loader rightly says (each warning
# is tested elsewhere): bodies without <inertial>, unit-inertia placeholders, inertias
# that break the triangle inequality, and the 'ur3' name loading ur5_robot.urdf
@pytest.mark.filterwarnings("ignore::regressor_ctrl.exceptions.MissingInertiaWarning")
@pytest.mark.filterwarnings("ignore::regressor_ctrl.exceptions.PlaceholderInertiaWarning")
@pytest.mark.filterwarnings("ignore::regressor_ctrl.exceptions.PhysicalConsistencyWarning")
@pytest.mark.filterwarnings("ignore::regressor_ctrl.exceptions.RobotNameWarning")
def test_identity_holds_on_every_example_robot(rng):
    # 70 URDF robots (arms, hands, quadrupeds, humanoids with free-flyer roots), mimic
    # joints reduced (8 robots: grippers and hands) and continuous joints as angles:
    # measured worst relative error 1.5e-15. Each loads in milliseconds (no meshes).
    from regressor_ctrl.dynamics import example_robot_names
    from regressor_ctrl.exceptions import MimicJointError

    names = example_robot_names()
    assert len(names) >= 60
    with_mimic, broken = [], []
    for name in names:
        try:
            model = RobotModel.from_example_robot_data(name, locked_joints=())
        except MimicJointError as err:  # <mimic> naming no joint of the file
            broken.append(name)
            model = RobotModel.from_example_robot_data(name, locked_joints=err.followers)
        if model.mimic_joints:
            with_mimic.append(name)
        q = model.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, model.nv))
        rhs = model.mass_matrix(q) @ ar + model.coriolis_matrix(q, v) @ vr + model.gravity(q)
        Y = model.regressor(q, v, vr, ar)
        assert _close(Y @ model.parameters, rhs, np.abs(rhs).max()) < RTOL, name
    assert {"panda", "baxter", "pr2", "talos_full", "tiago_pro"} <= set(with_mimic)
    # its <mimic joint="index_q1"> lacks the Left_/Right_ prefix of the joints
    assert broken == ["alex_psyonic_hands"]


def test_a_name_shared_by_a_link_and_its_joint_resolves_to_the_link():
    # mit_arm.urdf names both a joint and a link "coupler" (and "crank"): Pinocchio's
    # getFrameId(name) raises on such names; the link's frame is at its joint's origin.
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

    arm = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    q = np.deg2rad([20.0, 100.0])
    tree, qt = arm.tree, arm.tree_configuration(q)
    pm = tree.pinocchio_model
    fid = tree.frame_id("coupler")
    assert pm.frames[fid].type == pin.FrameType.BODY
    # the coupler pivot is the crank tip, at 0.05 m along q2 + pi (parallelogram)
    tip = 0.05 * np.array([np.cos(q[1] + np.pi), np.sin(q[1] + np.pi), 0.0])
    np.testing.assert_allclose(tree.frame_position(qt, "coupler"), tip, atol=1e-15)
    np.testing.assert_allclose(arm.frame_position(q, "coupler"), tip, atol=1e-15)
    assert arm.frame_jacobian(q, "crank").shape == (3, 2)


def test_bodies_without_mass_keep_their_zero_10_vector_in_with_parameters():
    # a massless body (no <inertial>) is a zero 10-vector: with_parameters stores it as
    # such (the payload of a massless arm's last link went through here and was refused
    # as "body 1 would get mass 0.0"); a mass 0 with a first moment is still refused
    import warnings

    from regressor_ctrl.exceptions import ModelError

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = RobotModel.from_urdf(Path(__file__).parent / "data" / "massless_arm.urdf")
    pi = model.parameters.copy()
    pi[20:30] = [0.5, 0.01, 0.0, 0.0, 1e-3, 0.0, 1e-3, 0.0, 0.0, 1e-3]  # the wrist
    pi[14] = 2e-3  # the forearm: mass 0 and zero first moment, an inertia only
    copy = model.with_parameters(pi)
    np.testing.assert_array_equal(copy.parameters, pi)
    pi[11] = 1e-3  # mass 0 with a first moment: not storable
    with pytest.raises(ModelError, match=r"would get mass 0\.0; every body needs a positive"):
        model.with_parameters(pi)


PLACEHOLDER_URDF = """<?xml version="1.0"?>
<robot name="placeholder">
  <link name="base"><inertial><mass value="4"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="2.0"/>
    <inertia ixx="1.0" ixy="0.0" ixz="0.0" iyy="1.0" iyz="0.0" izz="1.0"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.1 0 0"/><mass value="1.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.015"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
</robot>
"""


def test_unit_inertia_tensors_warn_as_placeholders(tmp_path, capsys):
    # Kawasaki's RS007N description writes ixx = iyy = izz = 1 kg.m^2 on every link:
    # loading warns once, naming the moving ones (l2's tensor is not the unit one; the
    # base's never acts: example-robot-data's double_pendulum_simple has one there)
    from regressor_ctrl.exceptions import PlaceholderInertiaWarning

    with pytest.warns(PlaceholderInertiaWarning) as record:
        model = RobotModel.from_urdf(PLACEHOLDER_URDF)
    assert len(record) == 1 and record[0].message.links == ["l1"]
    assert "unit inertia tensor" in str(record[0].message) and model.nv == 2
    path = tmp_path / "placeholder.urdf"
    path.write_text(PLACEHOLDER_URDF)
    from regressor_ctrl.cli import main

    assert main(["simulate", str(path), "--duration", "0.05", "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert err.startswith(f"regressor-ctrl: warning: {path}: 1 link has the unit inertia")
    assert err.count("\n") == 1


def test_a_urdf_without_masses_loads_with_one_warning_naming_the_bodies():
    from regressor_ctrl.exceptions import MissingInertiaWarning

    path = Path(__file__).parent / "data" / "massless_arm.urdf"
    with pytest.warns(MissingInertiaWarning) as record:
        model = RobotModel.from_urdf(path)
    assert len(record) == 1 and record[0].message.bodies == ["upper", "forearm", "wrist"]
    message = str(record[0].message)
    assert "\n" not in message
    assert message.startswith(f"{path}: 3 moving bodies have no mass (no <inertial>): upper")
    assert model.nv == 3 and not np.any(model.parameters)  # the structure is usable
