import numpy as np
import pytest

from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.exceptions import (
    InvalidInputError,
    ModelError,
    NonFiniteError,
    ShapeError,
    SimulationDivergedError,
)
from regressor_ctrl.models import PaperArmModel
from regressor_ctrl.simulation import Imperfections, simulate
from regressor_ctrl.simulation.plant import default_plant_rate
from regressor_ctrl.trajectories import (
    CartesianCircle,
    QuinticTrajectory,
    SinusoidTrajectory,
)
from simulation_support import (
    PD,
    ComputedTorque,
    Constant,
    PlanarTwoLink,
    ToyAdaptive,
    UnitInertia,
)

Q_S, Q_E = np.deg2rad([20.0, 100.0]), np.deg2rad([70.0, 160.0])


def test_zero_order_hold_matches_the_exact_sampled_system():
    # unit inertias under PD with a held torque: the exact discretisation is
    # q+ = q + dt v + dt^2/2 tau, v+ = v + dt tau (RK4 is exact for constant acceleration)
    traj = SinusoidTrajectory([[0.3], [0.2]], [1.0], offset=[0.1, -0.2])
    kp, kd, dt = np.array([40.0, 30.0]), np.array([2.0, 3.0]), 1 / 200
    log = simulate(UnitInertia(2), PD(kp, kd), traj, 0.5, q0=[0.0, 0.0], v0=[0.5, 0.0])
    q, v = np.array([0.0, 0.0]), np.array([0.5, 0.0])
    for k in range(log.n_samples):
        np.testing.assert_allclose(log.q[k], q, rtol=0, atol=1e-13)
        np.testing.assert_allclose(log.v[k], v, rtol=0, atol=1e-13)
        qd, vd, _ = traj(k * dt)
        tau = -kd * (v - vd) - kp * (q - qd)
        np.testing.assert_allclose(log.tau_cmd[k], tau, rtol=0, atol=1e-12)
        q, v = q + dt * v + 0.5 * dt**2 * tau, v + dt * tau


def test_log_rows_are_the_control_instants():
    traj = QuinticTrajectory(Q_S, Q_E, 0.5)
    log = simulate(PaperArmModel(), PD([40, 30], [2, 2]), traj, 1.0, control_rate=200.0)
    assert log.n_samples == 201
    np.testing.assert_allclose(log.t, np.arange(201) / 200.0, rtol=0, atol=1e-15)
    # the default plant rate is the accuracy rule's (measured: 5 RK4 steps per period)
    assert log.control_rate == 200.0 and log.plant_rate == 1000.0
    assert log.plant_rate == default_plant_rate(PaperArmModel(), 200.0, traj, 1.0)
    # starts on the trajectory by default
    np.testing.assert_array_equal(log.q[0], Q_S)
    np.testing.assert_array_equal(log.v[0], 0.0)
    np.testing.assert_array_equal(log.q_d[-1], Q_E)
    assert log.joint_names == ["shoulder", "crank"]
    log.check()
    # a duration that is not a multiple of the period ends at the last instant before it
    short = simulate(PaperArmModel(), PD([40, 30], [2, 2]), traj, 0.0123)
    assert short.t[-1] == pytest.approx(0.010)


def test_plant_integration_converges_at_fourth_order_in_the_plant_step():
    # same controller samples, plant steps halved: max |q_h - q_ref| (ref: 8 kHz) measured
    # 2.09e-9, 1.30e-10, 8.1e-12 rad at 200, 400, 800 Hz: ratios 16.1, 16.06 = 2^4 (RK4)
    traj = QuinticTrajectory(Q_S, Q_E, 0.5)
    plant, ctrl = PaperArmModel(), PD([40, 30], [2, 2])
    ref = simulate(plant, ctrl, traj, 0.4, plant_rate=8000.0).q
    errors = [
        np.abs(simulate(plant, ctrl, traj, 0.4, plant_rate=rate).q - ref).max()
        for rate in (200.0, 400.0, 800.0)
    ]
    for coarse, fine in ((errors[0], errors[1]), (errors[1], errors[2])):
        assert 14.0 < coarse / fine < 18.0, errors


def test_true_plant_differs_from_the_controllers_model():
    # computed torque with the drawing parameters on a plant with a heavier link 2:
    # the mismatch shows as tracking error; with matched parameters the error is ~zero
    traj = QuinticTrajectory(Q_S, Q_E, 0.5)
    model = PaperArmModel()
    heavy = model.with_parameters(model.parameters * [1.0, 1.8, 1.5, 1.0])
    ct = ComputedTorque(model, 2 * 20.0, 20.0**2)
    matched = simulate(model, ct, traj, 1.0)
    mismatched = simulate(heavy, ct, traj, 1.0)
    # matched: only the 200 Hz sampling (ZOH) error, measured 0.077 deg (0.016 at 1 kHz);
    # mismatched: measured 2.79 deg on joint 2, whose inertia is the most wrong
    assert matched.max_error_deg().max() < 0.1
    assert mismatched.max_error_deg()[1] > 10 * matched.max_error_deg().max()


def test_adaptive_controller_state_is_logged_with_true_parameters():
    plant = PlanarTwoLink()
    traj = SinusoidTrajectory([[0.6, 0.2], [0.5, 0.3]], [0.4, 1.1], offset=[0.3, 1.2])
    ctrl = ToyAdaptive(plant, lam=10.0, kd=5.0, gamma=0.5, dt=1 / 200)
    log = simulate(plant, ctrl, traj, 8.0)
    assert log.a_hat.shape == (log.n_samples, 3) and log.s.shape == (log.n_samples, 2)
    assert log.parameter_names == ["a1", "a2", "a3"]
    # each row is the controller's estimate after that step: at t = 0 the run starts on
    # the trajectory (s = 0), so the first update leaves a_hat(0) = 0; the last row is
    # the controller's final state
    np.testing.assert_array_equal(log.s[0], np.zeros(2))
    np.testing.assert_array_equal(log.a_hat[0], np.zeros(3))
    assert np.all(log.a_hat[1] != 0.0)
    np.testing.assert_array_equal(log.a_hat[-1], ctrl.a_hat)
    np.testing.assert_allclose(log.a_true, plant.parameters)  # a_true="auto"
    # s is e_dot + lambda e of the measured (here exact) state
    e, ed = log.q - log.q_d, log.v - log.v_d
    np.testing.assert_allclose(log.s, ed + 10.0 * e, atol=1e-15)
    # adaptation from a_hat = 0 reduces the tracking error: measured max error 0.80 deg in
    # the first second, 0.065 deg in the last; the estimates end within 0.3, 2.1, 0.5 %
    assert log.max_error_deg(7.0).max() < 0.2 * log.max_error_deg(0.0, 1.0).max()
    rel = np.abs(log.parameter_error()[-1]) / plant.parameters
    assert rel.max() < 0.05
    assert simulate(plant, ctrl, traj, 0.1, a_true=None).a_true is None


def test_controller_and_trajectory_are_reset_first():
    ctrl = PD([1.0], [1.0])
    ctrl.calls = 99
    simulate(UnitInertia(1), ctrl, QuinticTrajectory([0.0], [1.0], 1.0), 0.1)
    assert ctrl.calls == 21  # reset to 0, then 21 steps


def test_callback_sees_each_control_step():
    seen = []

    def callback(t, q, v, *, q_d, tau):
        seen.append((t, q.copy(), q_d.copy(), tau.copy()))

    log = simulate(UnitInertia(1), PD([5.0], [1.0]), QuinticTrajectory([0.0], [1.0], 1.0),
                   0.1, callback=callback)  # fmt: skip
    assert [s[0] for s in seen] == pytest.approx(log.t.tolist())
    np.testing.assert_array_equal(np.array([s[1] for s in seen]), log.q)
    np.testing.assert_array_equal(np.array([s[2] for s in seen]), log.q_d)


def test_progress_is_printed(capsys):
    simulate(UnitInertia(1), PD([5.0], [1.0]), QuinticTrajectory([0.0], [1.0], 1.0), 0.2,
             progress=True)  # fmt: skip
    err = capsys.readouterr().err
    assert "simulate:" in err and "100%" in err


class _Unstable:
    """Positive position feedback on joint 1 only: e grows like exp(30 t)."""

    def reset(self):
        pass

    def __call__(self, t, q, v, q_d, v_d, a_d):
        return np.array([900.0 * (q[0] - q_d[0]), -5.0 * (q[1] - q_d[1]) - v[1]])


def test_divergence_stops_with_time_and_joint():
    traj = QuinticTrajectory([0.0, 0.0], [0.0, 0.0], 1.0)
    with pytest.raises(SimulationDivergedError) as info:
        simulate(UnitInertia(2), _Unstable(), traj, 2.0, q0=[1e-3, 0.0])
    err = info.value
    assert err.joints == [0] and err.cause == "speed"
    # e = 1e-3 cosh(30 t): |v| ~ 0.015 e^{30 t} reaches 1e3 at ln(1e3 / 0.015) / 30 =
    # 0.370 s; the zero-order hold lags a little (measured 0.384 s)
    assert 0.36 < err.time < 0.40
    assert "joint(s) [0]" in str(err) and "max_velocity" in str(err)
    # the log up to the last control instant before it is attached, finite
    log = err.log.check()
    # (unit inertias under a held torque: the rule takes one RK4 step per period, so the
    # failing step ends at the next control instant)
    assert log.t[-1] < err.time <= log.t[-1] + 1 / 200
    assert np.abs(log.v[-1, 0]) < 1e3


class _NaNPlant(UnitInertia):
    def forward_dynamics(self, q, v, tau):
        a = super().forward_dynamics(q, v, tau)
        if q[0] > 0.5:
            a = a.copy()
            a[1] = np.nan
        return a


def test_non_finite_state_is_reported_not_logged():
    with pytest.raises(SimulationDivergedError, match=r"joint\(s\) \[1\].*non-finite") as info:
        simulate(_NaNPlant(2), Constant([1.0, 0.0]), QuinticTrajectory([0, 0], [0, 0], 1), 2.0)
    # q0 = 1/2 t^2 passes 0.5 at t = 1 s
    assert 0.99 < info.value.time < 1.01


def test_non_finite_controller_output_raises():
    with pytest.raises(SimulationDivergedError, match="controller returned a non-finite") as e:
        simulate(UnitInertia(2), Constant([np.nan, 0.0]), _args()[2], 1.0)
    assert e.value.log is None  # it failed at the first step
    assert e.value.cause == "controller" and e.value.joints == [0]


def test_cartesian_trajectory_logs_frame_error_in_mm():
    plant = PlanarTwoLink()

    class ResolvedAcceleration:
        """tau = H J^-1 (x_dd - Jdot v - kd (J v - x_d_dot) - kp (x - x_d)) + C v."""

        def reset(self):
            pass

        def __call__(self, t, q, v, x_d, xd_dot, xd_ddot):
            J = plant.frame_jacobian(q)[:2]
            x = plant.frame_position(q)[:2]
            acc = (xd_ddot[:2] - plant.frame_jacobian_dot_v(q, v)[:2]
                   - 40 * (J @ v - xd_dot[:2]) - 400 * (x - x_d[:2]))  # fmt: skip
            a = np.linalg.solve(J, acc)
            return plant.mass_matrix(q) @ a + plant.coriolis_matrix(q, v) @ v

    q0 = np.array([0.3, 1.2])
    center = plant.frame_position(q0) - np.array([0.05, 0.0, 0.0])
    traj = CartesianCircle(center, 0.05, 1.0, "tip")
    log = simulate(plant, ResolvedAcceleration(), traj, 1.2, q0=q0)
    assert log.space == "cartesian" and log.frame == "tip"
    np.testing.assert_allclose(log.x[0], traj(0.0)[0], atol=1e-15)
    np.testing.assert_allclose(log.x[7], plant.frame_position(log.q[7]), atol=1e-15)
    # exact model: only the sampling error, first order in the period: measured 0.35 mm at
    # 200 Hz and 0.072 mm at 1 kHz
    assert log.max_error_mm()[:2].max() < 0.5
    fast = simulate(plant, ResolvedAcceleration(), traj, 1.2, q0=q0, control_rate=1000.0)
    assert fast.max_error_mm().max() < log.max_error_mm().max() / 3
    with pytest.raises(InvalidInputError, match="max_error_mm"):
        log.max_error_deg()
    with pytest.raises(InvalidInputError, match="pass q0"):
        simulate(plant, ResolvedAcceleration(), traj, 0.1)


# --- bad input ------------------------------------------------------------------------


def _args(n=2):
    return UnitInertia(n), PD([1.0] * n, [1.0] * n), QuinticTrajectory([0.0] * n, [1.0] * n, 1)


def test_plant_rate_not_a_multiple_of_control_rate():
    with pytest.raises(
        InvalidInputError,
        match=r"plant_rate \(1000 Hz\) must be an integer "
        r"multiple of control_rate \(300 Hz\).*try plant_rate=900 or 1200",
    ):
        simulate(*_args(), 1.0, control_rate=300.0, plant_rate=1000.0)
    with pytest.raises(InvalidInputError, match="integer multiple"):
        simulate(*_args(), 1.0, control_rate=200.0, plant_rate=100.0)


def test_trajectory_of_wrong_dimension():
    plant, ctrl, _ = _args(2)
    with pytest.raises(ShapeError, match=r"trajectory.dim must have shape \(2,\), got \(3,\)"):
        simulate(plant, ctrl, QuinticTrajectory([0.0] * 3, [1.0] * 3, 1), 1.0)


@pytest.mark.parametrize("duration", [-1.0, 0.0, np.nan, np.inf])
def test_bad_duration(duration):
    with pytest.raises(InvalidInputError, match="duration must be a positive finite number"):
        simulate(*_args(), duration)


def test_duration_shorter_than_a_control_period():
    with pytest.raises(InvalidInputError, match="shorter than one control period"):
        simulate(*_args(), 0.001)


def test_wrong_shapes_of_state_and_torque():
    plant, ctrl, traj = _args(2)
    with pytest.raises(ShapeError, match=r"q0 must have shape \(2,\)"):
        simulate(plant, ctrl, traj, 1.0, q0=[0.0])
    with pytest.raises(ShapeError, match=r"v0 must have shape \(2,\)"):
        simulate(plant, ctrl, traj, 1.0, v0=np.zeros(3))
    with pytest.raises(ShapeError, match=r"Constant\(...\) torque must have shape \(2,\)"):
        simulate(plant, Constant([1.0, 2.0, 3.0]), traj, 1.0)


def test_other_bad_arguments():
    plant, ctrl, traj = _args(2)
    with pytest.raises(ModelError, match="DynamicsModel"):
        simulate(object(), ctrl, traj, 1.0)
    with pytest.raises(InvalidInputError, match="controller must be callable"):
        simulate(plant, "pd", traj, 1.0)
    with pytest.raises(InvalidInputError, match="trajectory must have a dim"):
        simulate(plant, ctrl, lambda t: t, 1.0)
    with pytest.raises(InvalidInputError, match="dynamics must be"):
        simulate(plant, ctrl, traj, 1.0, dynamics="exact")
    with pytest.raises(ModelError, match="no constraint-dynamics path"):
        simulate(PaperArmModel(), PD([1, 1], [1, 1]), traj, 1.0, dynamics="constraint")
    with pytest.raises(InvalidInputError, match="imperfections must be an Imperfections"):
        simulate(plant, ctrl, traj, 1.0, imperfections={"torque_limit": 9})
    with pytest.raises(InvalidInputError, match="control_rate must be a positive"):
        simulate(plant, ctrl, traj, 1.0, control_rate=0.0)


def test_closed_chain_plant_on_constraint_dynamics_matches_the_reduced_model():
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

    arm = ClosedChainModel.from_urdf(MIT_ARM_URDF)  # closed four-bar, reduced to 2 coordinates
    traj = QuinticTrajectory(Q_S, Q_E, 0.5)
    kw = dict(duration=0.2, plant_rate=1000.0)
    reduced = simulate(arm, PD([40, 30], [2, 2]), traj, **kw)
    constraint = simulate(arm, PD([40, 30], [2, 2]), traj, dynamics="constraint", **kw)
    assert constraint.metadata["dynamics"] == "constraint"
    assert "ConstraintDynamicsPlant" in constraint.metadata["plant"]
    # two computations of the same motion (reduced H, C vs Pinocchio's constraintDynamics
    # with proximal mu = 1e-8): measured max |dq| ~ 1e-16 rad over 0.2 s
    np.testing.assert_allclose(constraint.q, reduced.q, rtol=0, atol=1e-9)
    assert np.abs(reduced.q[-1] - reduced.q[0]).max() > 0.1  # and the arm did move


def test_closed_chain_driven_out_of_its_range_stops_with_time():
    from regressor_ctrl.exceptions import ConfigurationOutOfRangeError
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

    arm = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    traj = QuinticTrajectory(Q_S, Q_S, 0.5)  # hold q_s = [20, 100] deg: elbow at 80 deg
    with pytest.raises(SimulationDivergedError, match="outside the linkage's range") as info:
        # 2 N.m open loop on the crank opens the elbow beyond its 139 deg stop
        simulate(arm, Constant([0.0, 2.0]), traj, 1.0, plant_rate=1000.0)
    assert isinstance(info.value.__cause__, ConfigurationOutOfRangeError)
    assert info.value.log.t[-1] <= info.value.time
    assert 0.1 < info.value.time < 0.3  # measured 0.177 s


class _SingularPlant(UnitInertia):
    def forward_dynamics(self, q, v, tau):
        if q[0] > 0.1:
            return np.linalg.solve(np.zeros((2, 2)), tau)
        return super().forward_dynamics(q, v, tau)


def test_plant_failure_is_reported_with_its_time():
    with pytest.raises(SimulationDivergedError, match="LinAlgError") as info:
        simulate(_SingularPlant(2), Constant([1.0, 0.0]), _args()[2], 1.0)
    assert 0.44 < info.value.time < 0.46  # q = t^2 / 2 passes 0.1 at t = 0.447 s


def test_a_continuous_joint_is_tracked_through_three_turns_without_a_2pi_jump(
    continuous_arm,
):
    # tests/data/continuous_arm.urdf: the yaw and wrist joints are continuous, one angle
    # each. A quintic of 3 turns on the yaw (and -1 turn on the wrist) under computed
    # torque with the exact model: only the 1 kHz zero-order hold disturbs the error
    # dynamics e'' + k1 e' + k2 e = 0 (peak yaw acceleration 109 rad/s^2; measured max
    # |e| 0.028 rad), and the logged angle reaches 6 pi: nothing wraps q or q - q_d to
    # (-pi, pi] (a wrap would show as an error or a step of about 2 pi).
    from regressor_ctrl.control import ComputedTorqueController

    q_s = np.array([0.0, 0.3, 0.5])
    q_e = q_s + np.array([6 * np.pi, 0.0, -2 * np.pi])
    traj = QuinticTrajectory(q_s, q_e, 1.0)
    ct = ComputedTorqueController(continuous_arm, k1=40.0, k2=400.0)
    log = simulate(continuous_arm, ct, traj, 1.2, control_rate=1000.0, plant_rate=4000.0)
    assert log.q.shape[1] == 3
    assert log.q[-1, 0] == pytest.approx(6 * np.pi, abs=1e-3)
    assert log.q[-1, 2] == pytest.approx(0.5 - 2 * np.pi, abs=1e-3)
    assert np.abs(log.q - log.q_d).max() < 0.05
    assert np.abs(np.diff(log.q[:, 0])).max() < 0.1  # no jump of 2 pi


def test_a_plant_without_masses_is_refused_at_the_start_naming_the_bodies(massless_arm):
    from regressor_ctrl.control import PDController
    from regressor_ctrl.exceptions import SingularMassMatrixError
    from regressor_ctrl.trajectories import QuinticTrajectory

    traj = QuinticTrajectory(np.zeros(3), np.full(3, 0.1), 0.5)
    with pytest.raises(SingularMassMatrixError) as info:
        simulate(massless_arm, PDController(Kp=1.0, Kd=1.0, nv=3), traj, 0.1)
    message = str(info.value)
    assert "\n" not in message and "sensor" not in message
    assert message.startswith(
        "plant 'massless_arm': its mass matrix is singular (bodies without mass or "
        "inertial data: upper, forearm, wrist)"
    )


# --- every fault inside the loop ends as SimulationDivergedError (issue 9, item 3) -----
class _CheckedUnitInertia(UnitInertia):
    """Unit inertias whose forward dynamics validate their input, as RobotModel's do."""

    def forward_dynamics(self, q, v, tau):
        from regressor_ctrl._validation import as_vector

        q, v = as_vector("q", q, self.nv), as_vector("v", v, self.nv)
        return self.accel(q, v, as_vector("tau", tau, self.nv))

    def accel(self, q, v, tau):
        return super().forward_dynamics(q, v, tau)


class _NaNAcceleration(_CheckedUnitInertia):
    def accel(self, q, v, tau):
        a = super().accel(q, v, tau).copy()
        if q[0] > 0.2:
            a[1] = np.nan  # the dynamics return NaN on joint 1
        return a


class _OverflowingAcceleration(_CheckedUnitInertia):
    def accel(self, q, v, tau):
        a = super().accel(q, v, tau).copy()
        if q[0] > 0.2:
            a[0] *= 1e200 * (1.0 + v @ v)  # overflows at the next stage (v ~ 1e197)
        return a


class _UncheckedOverflow(UnitInertia):
    def forward_dynamics(self, q, v, tau):
        a = super().forward_dynamics(q, v, tau).copy()
        if q[0] > 0.2:
            a[0] *= 1e200 * (1.0 + v @ v)
        return a


class _MathOverflow(UnitInertia):
    def forward_dynamics(self, q, v, tau):
        import math

        a = super().forward_dynamics(q, v, tau).copy()
        a[0] += math.exp(1e4 * (q[0] - 0.2)) * 1e-300  # OverflowError from q = 0.271 rad
        return a


# Open loop, 1 N.m on joint 0 of unit inertias: q0 = t^2 / 2 passes 0.2 rad at
# t = sqrt(0.4) = 0.6325 s, inside the period [0.630, 0.635] (one RK4 step per period):
# the step from 0.630 s meets the fault at its midpoint stage. The log then holds the 127
# control instants 0 ... 0.630 s, all finite.
_PUSH = (Constant([1.0, 0.0]), QuinticTrajectory([0.0, 0.0], [0.0, 0.0], 1.0), 1.0)


def _assert_finite_log_until(err, t_last):
    log = err.log.check()  # check() refuses a non-finite log
    assert log.t[-1] == pytest.approx(t_last, abs=1e-12)
    for name in ("q", "v", "q_meas", "v_meas", "tau_cmd", "tau_applied"):
        assert np.all(np.isfinite(getattr(log, name))), name


@pytest.mark.parametrize(
    ("plant", "joints", "origin"),
    [
        (_NaNAcceleration(2), [1], NonFiniteError),  # the checked fd meets the NaN
        (_OverflowingAcceleration(2), [0], NonFiniteError),  # meets inf from an overflow
        (_UncheckedOverflow(2), [0], None),  # the state check after the RK4 step sees it
    ],
    ids=["nan-from-dynamics", "overflow-checked", "overflow-unchecked"],
)
def test_a_fault_of_the_plant_dynamics_is_a_divergence_with_the_log_before_it(
    plant, joints, origin
):
    with pytest.raises(SimulationDivergedError) as info:
        simulate(plant, *_PUSH)
    err = info.value
    assert err.cause == "plant" and err.joints == joints
    # the failing RK4 step starts at 0.630 s (checked) and ends at 0.635 s (unchecked)
    assert err.time == pytest.approx(0.630 if origin else 0.635, abs=1e-12)
    assert (type(err.__cause__) if origin else None) is origin
    _assert_finite_log_until(err, 0.630)
    assert (
        "non-finite value inside the plant's dynamics" if origin else "non-finite state"
    ) in str(err)


def test_an_arithmetic_error_of_the_plant_dynamics_is_a_divergence():
    with pytest.raises(SimulationDivergedError, match="OverflowError") as info:
        simulate(_MathOverflow(2), *_PUSH)
    err = info.value
    # math.exp overflows above 709.78: q0 > 0.27098 rad, t > 0.7362 s (period from 0.735)
    assert err.cause == "plant" and err.joints == [0, 1]
    assert err.time == pytest.approx(0.735, abs=1e-12)
    assert isinstance(err.__cause__, OverflowError)
    _assert_finite_log_until(err, 0.735)


class _NaNSensor(Imperfections):
    """A sensor model whose joint-1 position reading is NaN from t = 0.1 s (20 samples)."""

    def resolve(self, nv):
        resolved = super().resolve(nv)
        count = {"k": 0}

        class Faulty:
            def __getattr__(self, name):
                return getattr(resolved, name)

            def measure(self, q, v, rng):
                qm, vm = resolved.measure(q, v, rng)
                count["k"] += 1
                if count["k"] > 20:
                    qm = qm.copy()
                    qm[1] = np.nan
                return qm, vm

        return Faulty()


def test_a_non_finite_measurement_is_a_divergence_not_a_sensor_error():
    # (was NonFiniteError "check the sensor" from the controller, the log lost)
    plant, ctrl, traj = _args()
    with pytest.raises(SimulationDivergedError, match="measurement is not finite") as info:
        simulate(plant, ctrl, traj, 1.0, imperfections=_NaNSensor())
    err = info.value
    assert err.cause == "measurement" and err.joints == [1]
    assert err.time == pytest.approx(0.1, abs=1e-12)
    assert err.log.n_samples == 20
    _assert_finite_log_until(err, 0.095)


def test_a_safety_layer_keeps_handling_a_non_finite_measurement_itself():
    from regressor_ctrl.loop import SafetyLimits

    plant, ctrl, traj = _args()
    log = simulate(plant, ctrl, traj, 0.2, imperfections=_NaNSensor(),
                   safety=SafetyLimits(nv=2))  # fmt: skip
    assert log.n_samples == 41  # the watchdog's safe stop, no exception


class _FailingController(PD):
    """A PD law whose own computation meets a NaN from t = 0.2 s (or a NaN estimate)."""

    def __init__(self, estimate=False):
        super().__init__([1.0, 1.0], [1.0, 1.0])
        self.estimate = estimate
        self.a_hat = np.zeros(3) if estimate else None

    def __call__(self, t, q, v, q_d, v_d, a_d):
        if t >= 0.2:
            if self.estimate:
                self.a_hat = np.array([0.0, np.inf, np.nan])
            else:
                from regressor_ctrl._validation import check_finite

                check_finite("the law's internal state", np.array([0.0, np.nan]))
        return super().__call__(t, q, v, q_d, v_d, a_d)


@pytest.mark.parametrize("estimate", [False, True], ids=["raises", "nan-estimate"])
def test_a_controller_failing_on_a_nan_is_a_divergence(estimate):
    plant, _, traj = _args()
    with pytest.raises(SimulationDivergedError) as info:
        simulate(plant, _FailingController(estimate), traj, 1.0)
    err = info.value
    assert err.cause == "controller" and err.time == pytest.approx(0.2, abs=1e-12)
    if estimate:  # the estimate is checked before it is logged
        assert err.joints == [] and "a_hat is not finite at entry [1, 2]" in str(err)
        assert "on joint(s)" not in str(err)
    else:
        assert err.joints == [1] and isinstance(err.__cause__, NonFiniteError)
    _assert_finite_log_until(err, 0.195)


class _StepPlant:
    """A Plant (not a model) whose step fails with a NonFiniteError after 0.1 s."""

    nv = 2

    def reset(self, q, v):
        self.q, self.v, self.t = np.array(q, float), np.array(v, float), 0.0

    def step(self, tau, dt):
        self.t += dt
        if self.t > 0.1 + 1e-9:
            raise NonFiniteError("v", [0])
        return self.q.copy(), self.v.copy()


def test_a_plant_object_failing_on_a_nan_is_a_divergence():
    _, ctrl, traj = _args()
    with pytest.raises(SimulationDivergedError) as info:
        simulate(_StepPlant(), ctrl, traj, 1.0)
    err = info.value
    assert err.cause == "plant" and err.joints == [0]
    assert err.time == pytest.approx(0.1, abs=1e-12)  # the start of the failing period
    _assert_finite_log_until(err, 0.1)


@pytest.mark.parametrize("seed", [-1, "abc", 1.5, True, None])
def test_a_seed_that_is_no_non_negative_integer_is_refused(seed):
    # (-1 was numpy's ValueError, 'abc' and 1.5 its TypeError)
    with pytest.raises(InvalidInputError, match="seed must be a non-negative integer"):
        simulate(*_args(), 0.1, seed=seed)


@pytest.mark.parametrize(
    ("option", "bad", "message"),
    [("progress", np.zeros(3), "progress must be True or False"),
     ("callback", "abc", "callback must be callable"),
     ("dynamics", ["reduced"], "dynamics must be one of"),
     ("a_true", [1j, 0.0], "a_true must be a real-valued")],
)  # fmt: skip
def test_options_of_the_wrong_kind_are_refused_before_the_run(option, bad, message):
    with pytest.raises(InvalidInputError, match=message):
        simulate(*_args(), 0.1, **{option: bad})
