"""Cartesian adaptive controller: exact reference derivative, tracking, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from _control_helpers import TwoLinkGravityArm, run_sampled
from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.control import AdaptiveController, CartesianAdaptiveController
from regressor_ctrl.exceptions import (
    GainError,
    InvalidInputError,
    ModelError,
    NonFiniteError,
    ShapeError,
    SingularJacobianError,
    UnknownNameError,
)
from regressor_ctrl.models.mit_arm import PaperArmModel

D = np.deg2rad
A_TRUE = np.array([0.12, 0.03, 0.035, 0.006])
PANDA_Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def circle(center, radius, omega, axes=(0, 1)):
    """Desired position on a circle in the plane of ``axes``; f(t) -> (x, xd, xdd)."""
    center = np.asarray(center, dtype=float)
    i, j = axes

    def f(t):
        c, s = np.cos(omega * t), np.sin(omega * t)
        x, xd, xdd = center.copy(), np.zeros_like(center), np.zeros_like(center)
        x[i] += radius * c
        x[j] += radius * s
        xd[i], xd[j] = -radius * omega * s, radius * omega * c
        xdd[i], xdd[j] = -radius * omega**2 * c, -radius * omega**2 * s
        return x, xd, xdd

    return f


def assert_reference_is_exact_derivative(ctrl, q0, rng, desired):
    """qr_ddot == d/dt qr_dot along q(t) = q0 + v0 t + a0 t^2 / 2 (central differences)."""
    n = q0.size
    v0, a0 = rng.normal(0, 0.8, n), rng.normal(0, 2.0, n)

    def qr_dot(t):
        q, v = q0 + v0 * t + 0.5 * a0 * t**2, v0 + a0 * t
        return ctrl.reference(q, v, *desired(t))

    t, h = 0.3, 1e-5
    numeric = (qr_dot(t + h)[0] - qr_dot(t - h)[0]) / (2 * h)
    analytic = qr_dot(t)[1]
    # Central differences: truncation ~h^2 |d3 qr/dt3| ~ 1e-9, rounding ~1e-16 |qr|/h ~ 1e-11.
    # A missing Jdot term is an O(|v|^2) = O(1) error.
    np.testing.assert_allclose(analytic, numeric, atol=1e-6 * max(1.0, np.abs(analytic).max()))


@pytest.mark.parametrize("model_cls", [PaperArmModel, TwoLinkGravityArm])
def test_square_jacobian_reference_acceleration_is_exact(model_cls):
    model = model_cls()
    frame = "end_effector" if model_cls is PaperArmModel else "tip"
    ctrl = CartesianAdaptiveController(model, frame, 12.0, 2.0, 1.0, axes=(0, 1))
    rng = np.random.default_rng(2)
    q0 = np.array([D(45.0), D(134.0)]) if model_cls is PaperArmModel else np.array([0.3, 1.2])
    x0 = ctrl.task_position(q0)
    for _ in range(3):
        assert_reference_is_exact_derivative(ctrl, q0, rng, circle(x0 + 0.01, 0.05, 3.0))


@pytest.mark.parametrize("null_space_gain", [None, 3.0])
def test_redundant_jacobian_reference_acceleration_is_exact_on_panda(
    panda_with_payload, null_space_gain
):
    nominal, _ = panda_with_payload
    ctrl = CartesianAdaptiveController(
        nominal, "panda_hand", 10.0, 5.0, 1.0, null_space_gain=null_space_gain, q_null=PANDA_Q0
    )
    rng = np.random.default_rng(4)
    x0 = ctrl.task_position(PANDA_Q0)
    for _ in range(2):
        assert_reference_is_exact_derivative(
            ctrl, PANDA_Q0 + rng.normal(0, 0.2, 7), rng, circle(x0, 0.1, 2.0, axes=(1, 2))
        )


class _WithoutJdotMatrix:
    """A model seen without its ``frame_jacobian_dot`` (everything else forwarded)."""

    def __init__(self, model):
        self._m = model

    def __getattr__(self, name):
        if name == "frame_jacobian_dot":
            raise AttributeError(name)
        return getattr(self._m, name)


def test_jdot_matrix_of_the_model_gives_the_same_reference_as_polarisation(panda_with_payload):
    # RobotModel / ClosedChainModel.frame_jacobian_dot (one call) against the fallback
    # that builds Jdot from frame_jacobian_dot_v by polarisation (2 nv calls): the same
    # qr_ddot up to rounding (measured <= 1e-14 relative; asserted 1e-11).
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

    nominal, _ = panda_with_payload
    mit = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    rng = np.random.default_rng(9)
    cases = [
        (nominal, "panda_hand", {"null_space_gain": 3.0, "q_null": PANDA_Q0}, PANDA_Q0),
        (mit, "end_effector", {"axes": (0, 1)}, np.array([D(45.0), D(134.0)])),
    ]
    for model, frame, kwargs, q0 in cases:
        assert callable(model.frame_jacobian_dot)  # the model's own Jdot is used
        ctrl = CartesianAdaptiveController(model, frame, 10.0, 5.0, 1.0, **kwargs)
        # the same model without frame_jacobian_dot: the polarisation fallback
        fallback = CartesianAdaptiveController(
            _WithoutJdotMatrix(model), frame, 10.0, 5.0, 1.0, **kwargs
        )
        q, v = q0 + rng.normal(0, 0.05, q0.size), rng.normal(0, 1.0, q0.size)
        desired = (ctrl.task_position(q) + 0.01, np.full(ctrl.r, 0.1), np.full(ctrl.r, -0.2))
        qr_dot, qr_ddot = ctrl.reference(q, v, *desired)
        qr_dot_p, qr_ddot_p = fallback.reference(q, v, *desired)
        np.testing.assert_array_equal(qr_dot, qr_dot_p)
        np.testing.assert_allclose(
            qr_ddot, qr_ddot_p, rtol=0, atol=1e-11 * np.abs(qr_ddot).max()
        )


def test_reference_velocity_maps_to_the_desired_task_velocity(panda_with_payload):
    nominal, _ = panda_with_payload
    ctrl = CartesianAdaptiveController(
        nominal, "panda_hand", 10.0, 5.0, 1.0, null_space_gain=2.0, q_null=PANDA_Q0
    )
    rng = np.random.default_rng(7)
    q = PANDA_Q0 + rng.normal(0, 0.2, 7)
    x_d, xd_dot = np.array([0.4, 0.1, 0.5]), np.array([0.1, -0.2, 0.05])
    qr_dot, _ = ctrl.reference(q, rng.normal(0, 1, 7), x_d, xd_dot, np.zeros(3))
    J = nominal.frame_jacobian(q, "panda_hand")
    x = nominal.frame_position(q, "panda_hand")
    # J qr_dot = xd_dot - Lambda_x (x - x_d): the null-space term adds nothing in task space
    np.testing.assert_allclose(J @ qr_dot, xd_dot - 10.0 * (x - x_d), atol=1e-12)


def cartesian_errors(ctrl, plant, desired, q0, duration, rate, substeps):
    def joint_reference(t):  # run_sampled passes these three through to the controller
        return desired(t)

    log = run_sampled(
        plant,
        ctrl,
        joint_reference,
        duration,
        control_rate=rate,
        substeps=substeps,
        q0=q0,
        v0=np.zeros(q0.size),
    )
    x = np.array([ctrl.task_position(q) for q in log["q"]])
    x_d = np.array([desired(t)[0] for t in log["t"]])
    return log, np.linalg.norm(x - x_d, axis=1)


def test_mit_arm_tracks_a_cartesian_circle_with_unknown_parameters():
    # Closed-form MIT arm, a_hat(0) = 0, end point on a 5 cm circle at 0.5 Hz, 200 Hz control.
    plant = PaperArmModel(A_TRUE)
    ctrl = CartesianAdaptiveController(
        PaperArmModel(), "end_effector", Lambda_x=20.0, Kd=2.0, Gamma=0.5, axes=(0, 1)
    )
    q0 = np.array([D(45.0), D(134.0)])
    center = ctrl.task_position(q0) - np.array([0.05, 0.0])
    desired = circle(center, 0.05, np.pi)
    log, err = cartesian_errors(ctrl, plant, desired, q0, 6.0, 200.0, 5)
    rel = log["q"][:, 1] - log["q"][:, 0]
    assert np.all((rel > D(39.0)) & (rel < D(139.0)))  # stays inside the linkage's range
    # Measured: max position error 0.39 mm over the last 2 s (3.5 mm peak in the first
    # second); q2 - q1 stays in 77..100 deg. Bound 1 mm.
    assert err[log["t"] >= 4.0].max() < 1e-3
    assert err[log["t"] >= 4.0].max() < 0.5 * err[log["t"] < 1.0].max()


def test_panda_tracks_a_cartesian_circle_while_adapting_its_payload(panda_with_payload):
    from regressor_ctrl.parameterization import payload_parameters

    nominal, plant = panda_with_payload
    param = payload_parameters(nominal, "panda_link7")
    ctrl = CartesianAdaptiveController(
        param,
        "panda_hand",
        Lambda_x=10.0,
        Kd=20.0,
        Gamma=[20, 2, 2, 2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2],
        null_space_gain=2.0,
        q_null=PANDA_Q0,
    )
    x0 = ctrl.task_position(PANDA_Q0)
    desired = circle(x0 - np.array([0.0, 0.1, 0.0]), 0.1, np.pi, axes=(1, 2))
    log, err = cartesian_errors(ctrl, plant, desired, PANDA_Q0, 4.0, 1000.0, 2)
    # Measured: max position error over the last second 0.39 mm (first second 9.2 mm);
    # with the payload ignored (adaptation frozen at 0) it stays at 35 mm. Bound 1 mm.
    assert err[log["t"] >= 3.0].max() < 1e-3
    # the null-space term keeps the posture near q_null (measured max deviation 0.3 rad)
    assert np.abs(log["q"] - PANDA_Q0).max() < 1.0


def test_singular_jacobian_raises():
    ctrl = CartesianAdaptiveController(
        PaperArmModel(), "end_effector", 10.0, 2.0, 1.0, axes=(0, 1)
    )
    q = np.array([0.3, 0.3])  # links aligned: the arm is stretched out
    with pytest.raises(SingularJacobianError, match="singular"):
        ctrl(0.0, q, np.zeros(2), np.array([0.5, 0.2]), np.zeros(2), np.zeros(2))


class _NoKinematics:
    def __init__(self):
        self._m = PaperArmModel()

    def __getattr__(self, name):
        if name.startswith("frame_"):
            raise AttributeError(name)
        return getattr(self._m, name)

    nq = nv = 2
    n_params = 4


@pytest.mark.parametrize(
    ("args", "kwargs", "exc", "match"),
    [
        (("nope", 10.0, 2.0, 1.0), {"axes": (0, 1)}, UnknownNameError, "frame 'nope'"),
        (("end_effector", 10.0, 2.0, 1.0), {}, ShapeError, "axes"),
        (("end_effector", 10.0, 2.0, 1.0), {"axes": (0, 0)}, InvalidInputError, "distinct"),
        (("end_effector", 10.0, 2.0, 1.0), {"axes": (0, 5)}, InvalidInputError, "axes"),
        (
            ("end_effector", [[1, 2], [3, 4]], 2.0, 1.0),
            {"axes": (0, 1)},
            GainError,
            "Lambda_x",
        ),
        (
            ("end_effector", 10.0, 2.0, 1.0),
            {"axes": (0, 1), "null_space_gain": 1.0},
            InvalidInputError,
            "redundant",
        ),
    ],
)
def test_bad_arguments_raise(args, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        CartesianAdaptiveController(PaperArmModel(), *args, **kwargs)


def test_model_without_kinematics_is_rejected():
    with pytest.raises(ModelError, match="no frame kinematics"):
        CartesianAdaptiveController(_NoKinematics(), "end_effector", 10.0, 2.0, 1.0)


def test_desired_of_wrong_size_or_nan_raises():
    ctrl = CartesianAdaptiveController(
        PaperArmModel(), "end_effector", 10.0, 2.0, 1.0, axes=(0, 1)
    )
    q = np.array([D(45.0), D(134.0)])
    with pytest.raises(ShapeError, match=r"x_d must have shape \(2,\)"):
        ctrl(0.0, q, np.zeros(2), np.zeros(3), np.zeros(2), np.zeros(2))
    with pytest.raises(NonFiniteError, match="xd_dot"):
        ctrl(0.0, q, np.zeros(2), np.zeros(2), np.array([np.nan, 0.0]), np.zeros(2))


def test_cartesian_controller_is_an_adaptive_controller_with_the_same_law():
    ctrl = CartesianAdaptiveController(
        PaperArmModel(), "end_effector", 10.0, 2.0, 1.0, axes=(0, 1)
    )
    assert isinstance(ctrl, AdaptiveController)
    q, v = np.array([D(45.0), D(134.0)]), np.array([0.3, -0.2])
    x_d, xd, xdd = ctrl.task_position(q) + 0.01, np.array([0.1, 0.0]), np.zeros(2)
    qr_dot, _ = ctrl.reference(q, v, x_d, xd, xdd)
    tau = ctrl(0.0, q, v, x_d, xd, xdd)
    s = v - qr_dot
    np.testing.assert_allclose(ctrl.s, s, rtol=1e-14)
    np.testing.assert_allclose(tau, -2.0 * s, rtol=1e-13)  # a_hat(0) = 0: only -K_D s


def test_runs_in_the_simulator_with_a_3d_cartesian_trajectory():
    # The simulator's Cartesian trajectories are 3-D; a planar task uses their x, y.
    from regressor_ctrl import simulate
    from regressor_ctrl.trajectories import CartesianCircle

    plant = PaperArmModel(A_TRUE)
    q0 = np.array([D(45.0), D(134.0)])
    x0 = plant.frame_position(q0, "end_effector")
    circ = CartesianCircle(x0 - [0.05, 0.0, 0.0], 0.05, 6.0, "end_effector", turns=3)
    ctrl = CartesianAdaptiveController(
        PaperArmModel(), "end_effector", 20.0, 2.0, 0.5, axes=(0, 1)
    )
    log = simulate(plant, ctrl, circ, 6.0, control_rate=200.0, q0=q0)
    err = np.linalg.norm(log.x - np.array([circ(t)[0] for t in log.t]), axis=1)
    # Measured: 0.17 mm over the last 2 s (1.9 mm peak); plant at 2 kHz RK4.
    assert err[log.t >= 4.0].max() < 1e-3
    np.testing.assert_allclose(log.a_true, A_TRUE)  # the simulator read the parameterisation


def test_simulated_mit_arm_urdf_tracks_a_3d_circle_with_a_planar_controller_unwrapped():
    # The reduced closed-chain MIT arm of mit_arm.urdf as the plant; the simulator
    # hands the planar (axes=(0, 1)) controller the circle's 3-D references directly.
    from regressor_ctrl import AdaptationOptions, simulate
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF
    from regressor_ctrl.trajectories import CartesianCircle

    plant = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    q0 = D(np.array([30.0, 120.0]))
    x0 = plant.frame_position(q0, "end_effector")
    circ = CartesianCircle(x0 - [0.05, 0.0, 0.0], 0.05, 2.0, "end_effector")
    late = {}
    for frozen in (False, True):
        ctrl = CartesianAdaptiveController(
            PaperArmModel(), "end_effector", 15.0, 2.0, 0.2, axes=(0, 1), a_hat0=np.zeros(4),
            options=AdaptationOptions(frozen=frozen),
        )  # fmt: skip
        log = simulate(plant, ctrl, circ, 2.0, control_rate=200.0, plant_rate=1000.0, q0=q0)
        assert log.q_d.shape == (log.t.size, 3)  # 3-D references went in
        err = np.linalg.norm(log.x - log.q_d, axis=1)
        late[frozen] = err[log.t >= 1.5].max()
        if not frozen:
            assert err.max() < 6e-3
    # Measured over the last 0.5 s: 1.40 mm adapting from a_hat = 0 (4.2 mm peak),
    # 3.20 mm with the estimates frozen at 0 (PD-like).
    assert late[False] < 2e-3
    assert late[False] < 0.6 * late[True]


def test_ur5_reference_is_exact_and_tracks_a_circle_with_an_unknown_payload():
    from regressor_ctrl import RobotModel, add_payload, payload_parameters
    from regressor_ctrl.control import AdaptationOptions

    nominal = RobotModel.from_example_robot_data("ur5")
    plant = add_payload(nominal, "wrist_3_link", 3.0, com=(0.0, 0.05, 0.05))
    param = payload_parameters(nominal, "wrist_3_link")
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    worst = {}
    for frozen in (False, True):
        ctrl = CartesianAdaptiveController(
            param,
            "tool0",
            10.0,
            20.0,
            [20, 2, 2, 2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2],
            options=AdaptationOptions(frozen=frozen),
            null_space_gain=2.0,
            q_null=q0,
        )
        x0 = ctrl.task_position(q0)
        desired = circle(x0 - np.array([0.1, 0.0, 0.0]), 0.1, np.pi, axes=(0, 2))
        if not frozen:
            assert_reference_is_exact_derivative(ctrl, q0, np.random.default_rng(1), desired)
        log, err = cartesian_errors(ctrl, plant, desired, q0, 4.0, 1000.0, 2)
        worst[frozen] = err[log["t"] >= 3.0].max()
    # Measured over the last second: 0.25 mm adapting the 3 kg payload, 88 mm ignoring it.
    assert worst[False] < 1e-3
    assert worst[False] < 0.05 * worst[True]
