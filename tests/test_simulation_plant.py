"""The Plant protocol, the built-in RK4 plant and simulate() driving a Plant object."""

import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, ModelError, SimulationDivergedError
from regressor_ctrl.simulation import (
    Friction,
    Imperfections,
    Plant,
    RK4Plant,
    rk4_step,
    simulate,
)
from regressor_ctrl.trajectories import QuinticTrajectory
from simulation_support import PD, Constant, Pendulum, UnitInertia


class ExactDoubleIntegrator:
    """A hand-written Plant: unit inertias under a held torque, integrated exactly."""

    def __init__(self, n):
        self._n = n
        self.model = UnitInertia(n)

    @property
    def nv(self):
        return self._n

    def reset(self, q, v):
        self.q, self.v = np.array(q, dtype=float), np.array(v, dtype=float)

    def step(self, tau, dt):
        self.q = self.q + self.v * dt + 0.5 * tau * dt**2
        self.v = self.v + tau * dt
        return self.q.copy(), self.v.copy()


class NaNAfter(ExactDoubleIntegrator):
    def __init__(self, n, periods):
        super().__init__(n)
        self.left = periods

    def step(self, tau, dt):
        self.left -= 1
        q, v = super().step(tau, dt)
        return (q * np.nan, v) if self.left < 0 else (q, v)


def test_protocol_membership():
    assert isinstance(RK4Plant(UnitInertia(2), 1000.0), Plant)
    assert isinstance(ExactDoubleIntegrator(2), Plant)
    assert not isinstance(UnitInertia(2), Plant)  # a model, wrapped by simulate


def test_rk4_plant_is_exact_for_a_held_torque_on_a_double_integrator():
    # constant acceleration: RK4 integrates the quadratic exactly; 100 steps of round-off
    # (measured 5.6e-15 on q) stay below 1e-13
    plant = RK4Plant(UnitInertia(2, [1.0, 2.0]), 2000.0)
    plant.reset([0.1, -0.2], [0.5, 0.0])
    tau = np.array([1.0, -3.0])
    for _ in range(10):
        q, v = plant.step(tau, 0.005)
    t = 0.05
    acc = tau / [1.0, 2.0]
    np.testing.assert_allclose(q, [0.1, -0.2] + np.array([0.5, 0.0]) * t + 0.5 * acc * t**2,
                               rtol=0, atol=1e-13)  # fmt: skip
    np.testing.assert_allclose(v, [0.5, 0.0] + acc * t, rtol=0, atol=1e-13)
    assert plant.substeps(0.005) == 10 and plant.time == pytest.approx(0.05, abs=1e-15)


def test_rk4_plant_step_is_the_plain_rk4_loop():
    model = Pendulum()
    plant = RK4Plant(model, 1000.0)
    plant.reset([0.3], [0.0])
    q, v = np.array([0.3]), np.array([0.0])
    tau = np.array([0.2])
    for _ in range(5):
        q, v = rk4_step(lambda a, b: model.forward_dynamics(a, b, tau), q, v, 1e-3)
    qp, vp = plant.step(tau, 5e-3)
    assert np.array_equal(qp, q) and np.array_equal(vp, v)  # bit for bit
    qp[0] = 99.0  # a copy: the plant's state is untouched
    assert plant.q[0] == q[0]


def test_plant_friction_viscous_decay():
    # v' = -c v: v(t) = v0 exp(-c t); RK4 at 1 kHz, c = 2/s: local error (c h)^5/120 ~ 3e-16
    fr = Friction.from_imperfections(Imperfections(viscous=2.0), 1)
    assert fr is not None and Friction.from_imperfections(Imperfections(), 1) is None
    plant = RK4Plant(UnitInertia(1), 1000.0, friction=fr)
    plant.reset([0.0], [1.0])
    for _ in range(100):
        q, v = plant.step(np.zeros(1), 0.01)
    assert abs(v[0] - np.exp(-2.0)) < 1e-12
    assert abs(q[0] - (1 - np.exp(-2.0)) / 2.0) < 1e-12
    np.testing.assert_allclose(Friction(None, np.array([0.5]), 0.01)(np.array([1.0])),
                               [0.5 * np.tanh(100.0)])  # fmt: skip


def test_rk4_plant_rejects_bad_settings():
    with pytest.raises(ModelError):
        RK4Plant(object(), 1000.0)
    with pytest.raises(InvalidInputError):
        RK4Plant(UnitInertia(1), -1.0)
    with pytest.raises(InvalidInputError):
        RK4Plant(UnitInertia(1), 1000.0, friction="viscous")
    plant = RK4Plant(UnitInertia(1), 1500.0)
    plant.reset([0.0], [0.0])
    with pytest.raises(InvalidInputError, match="integer multiple"):
        plant.step(np.zeros(1), 1 / 200.0)  # 7.5 steps per period


def test_simulate_drives_a_plant_object_like_the_model():
    # RK4 is exact here, so the hand-written exact plant gives the same run (1e-13)
    traj = QuinticTrajectory([0.0, 0.0], [1.0, -0.5], 1.0)
    ref = simulate(UnitInertia(2), PD([20.0, 20.0], [5.0, 5.0]), traj, 1.0)
    log = simulate(ExactDoubleIntegrator(2), PD([20.0, 20.0], [5.0, 5.0]), traj, 1.0)
    assert np.abs(log.q - ref.q).max() < 1e-13
    assert np.isnan(log.plant_rate) and ref.plant_rate == 200.0  # RK4 exact: 1 step


def test_simulate_refuses_what_a_plant_object_owns():
    traj = QuinticTrajectory([0.0], [1.0], 1.0)
    plant = ExactDoubleIntegrator(1)
    with pytest.raises(InvalidInputError, match="plant_rate"):
        simulate(plant, Constant([0.0]), traj, 0.1, plant_rate=4000.0)
    with pytest.raises(InvalidInputError, match="friction"):
        simulate(plant, Constant([0.0]), traj, 0.1, imperfections=Imperfections(viscous=0.1))
    with pytest.raises(InvalidInputError, match="constraint"):
        simulate(plant, Constant([0.0]), traj, 0.1, dynamics="constraint")


def test_a_plant_object_that_diverges_ends_the_run_with_the_log():
    traj = QuinticTrajectory([0.0], [1.0], 1.0)
    with pytest.raises(SimulationDivergedError, match="non-finite") as info:
        simulate(NaNAfter(1, 3), Constant([1.0]), traj, 0.1)
    assert info.value.time == pytest.approx(4 * 0.005)
    assert info.value.log.n_samples == 4  # t = 0 .. 0.015 s, all finite


def test_default_plant_rate_rule():
    from regressor_ctrl.simulation.plant import default_plant_rate
    from regressor_ctrl.trajectories import CartesianCircle, SinusoidTrajectory

    # held torque on unit inertias: RK4 is exact, e(1) = 0, so one step per period
    traj = QuinticTrajectory([0.0, 0.0], [1.0, -0.5], 1.0)
    assert default_plant_rate(UnitInertia(2), 200.0, traj, 1.0) == 200.0
    # a pendulum swinging at 3 Hz: the error constant grows like (omega dt)^4, so the
    # rule asks for more steps, and for more still under a tighter tolerance
    swing = SinusoidTrajectory([[1.0]], [[3.0]], offset=[0.0])
    rates = [default_plant_rate(Pendulum(), 200.0, swing, 2.0, tol=tol)
             for tol in (1e-6, 1e-9, 1e-12)]  # fmt: skip
    assert rates[0] < rates[1] < rates[2] <= 16 * 200.0
    assert all(r % 200.0 == 0 for r in rates)
    # no joint-space desired state: the former default
    circle = CartesianCircle([0.5, 0.0, 0.0], 0.1, 1.0, "tip")
    assert default_plant_rate(Pendulum(), 200.0, circle, 1.0) == 2000.0


def test_simulate_uses_the_rule_by_default():
    from regressor_ctrl.simulation.plant import default_plant_rate
    from regressor_ctrl.trajectories import SinusoidTrajectory

    swing = SinusoidTrajectory([[1.0]], [[3.0]], offset=[0.0])
    log = simulate(Pendulum(), PD([50.0], [5.0]), swing, 0.2)
    assert log.plant_rate == default_plant_rate(Pendulum(), 200.0, swing, 0.2) > 200.0
