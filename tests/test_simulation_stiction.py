"""Stick-slip friction (regressor_ctrl.simulation.stiction) against closed-form physics.

Each test drives the built-in RK4 plant with a :class:`StickSlipFriction` and compares it
with an analytic solution: a block held below its break-away torque, a block pushed above
it, a block sliding to a stop, a pendulum swinging down to rest, a two-link arm with one
joint held while the other moves. The measured errors are quoted next to each bound.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, ShapeError
from regressor_ctrl.simulation import (
    MIT_ARM_STATIC_FRICTION,
    MIT_ARM_STRIBECK_VELOCITY,
    Friction,
    Imperfections,
    RK4Plant,
    StickSlipFriction,
    simulate,
)
from regressor_ctrl.simulation.plant import default_plant_rate
from regressor_ctrl.trajectories import QuinticTrajectory
from simulation_support import Constant, Pendulum, PlanarTwoLink, UnitInertia


def run(plant, tau, periods, dt=0.01):
    """Step ``plant`` under a constant torque; return the (q, v) after each period."""
    tau = np.asarray(tau, dtype=float)
    out = [plant.step(tau, dt) for _ in range(periods)]
    return np.array([q for q, _ in out]), np.array([v for _, v in out])


def bisect(f, a, b, n=200):
    """The root of ``f`` in [a, b] (a sign change), to round-off."""
    fa = f(a)
    for _ in range(n):
        m = 0.5 * (a + b)
        if (f(m) < 0) == (fa < 0):
            a, fa = m, f(m)
        else:
            b = m
    return 0.5 * (a + b)


# --- a block (unit-free inertia J, no gravity) ------------------------------------------
J = 2.0


def test_a_block_below_its_break_away_torque_stays_exactly_still():
    # 0.49 N.m against a break-away of 0.5 N.m for 1 s: not one bit moves, and the friction
    # balances the torque exactly
    plant = RK4Plant(UnitInertia(1, J), 1000.0, friction=StickSlipFriction(0.5, 0.3, 0.1))
    plant.reset([0.2], [0.0])
    q, v = run(plant, [0.49], 100)
    assert np.all(q == 0.2) and np.all(v == 0.0)
    assert plant.stuck.tolist() == [True] and plant.stick_slip.events == 0
    assert plant.friction_torque([0.49]).tolist() == [0.49]
    assert plant.friction_torque([-0.3]).tolist() == [-0.3]


def test_a_block_above_break_away_accelerates_as_the_closed_form():
    # J v' = tau - F_c - b v from rest: v = w (1 - exp(-b t / J)), w = (tau - F_c) / b,
    # q = q0 + w (t - J / b (1 - exp(-b t / J))). RK4 at 500 Hz: measured 3e-14 relative
    Fc, b, tau = 0.3, 0.1, 0.6
    plant = RK4Plant(UnitInertia(1, J), 500.0, friction=StickSlipFriction(0.5, Fc, b))
    plant.reset([0.2], [0.0])
    q, v = run(plant, [tau], 25, dt=0.02)
    t = 0.02 * np.arange(1, 26)
    w, decay = (tau - Fc) / b, 1.0 - np.exp(-b * t / J)
    np.testing.assert_allclose(v[:, 0], w * decay, rtol=1e-12, atol=0)
    np.testing.assert_allclose(q[:, 0], 0.2 + w * (t - J / b * decay), rtol=1e-12, atol=0)
    assert plant.stuck.tolist() == [False]
    # just past the break-away (0.5 N.m + 1e-6): released, and sliding against F_c + b v
    # at once (no Stribeck term), the same closed form with tau = 0.500001
    plant.reset([0.0], [0.0])
    q, v = run(plant, [0.500001], 1, dt=2e-3)
    expected = (0.500001 - Fc) / b * (1.0 - np.exp(-b * 2e-3 / J))
    assert v[0, 0] == pytest.approx(expected, rel=1e-12)


def test_a_block_with_a_stribeck_term_follows_an_independent_integration():
    # J v' = tau - (F_c + (F_s - F_c) exp(-(v / v_s)^2)) - b v from rest: at release the
    # friction equals the break-away torque (no jump); scipy's DOP853 at rtol 1e-13 is the
    # reference. Measured: 2.1e-13 rad/s, 1.1e-13 rad over 0.3 s
    solve_ivp = pytest.importorskip("scipy.integrate").solve_ivp
    Fs, Fc, b, vs, tau = 0.5, 0.3, 0.1, 0.05, 0.55
    fr = StickSlipFriction(Fs, Fc, b, vs)
    plant = RK4Plant(UnitInertia(1, J), 1000.0, friction=fr)
    plant.reset([0.0], [0.0])
    q, v = run(plant, [tau], 30)

    def rhs(t, y):
        return [y[1], (tau - Fc - (Fs - Fc) * np.exp(-((y[1] / vs) ** 2)) - b * y[1]) / J]

    t = 0.01 * np.arange(1, 31)
    ref = solve_ivp(rhs, (0, 0.3), [0.0, 0.0], method="DOP853", t_eval=t, rtol=1e-13,
                    atol=1e-15)  # fmt: skip
    np.testing.assert_allclose(v[:, 0], ref.y[1], rtol=0, atol=1e-11)
    np.testing.assert_allclose(q[:, 0], ref.y[0], rtol=0, atol=1e-11)
    assert fr.sliding(np.array([0.0]), np.array([1.0]))[0] == Fs  # continuous at release


@pytest.mark.parametrize("b", [0.0, 0.1])
def test_a_sliding_block_stops_where_the_closed_form_says_and_stays(b):
    # tau = 0, v0 = 0.41: J v' = -F_c - b v stops at t* = J / b ln(1 + b v0 / F_c) (J v0 / F_c
    # = 0.41 s for b = 0) at q* = J v0 / b - F_c J / b^2 ln(1 + b v0 / F_c) (J v0^2 / (2 F_c));
    # then it sticks (0 < F_s). One stop event; measured |q - q*| 4e-16 / 1.5e-14 rad
    Fc, v0 = 2.0, 0.41
    plant = RK4Plant(UnitInertia(1, J), 500.0, friction=StickSlipFriction(2.5, Fc, b))
    plant.reset([0.0], [v0])
    q, v = run(plant, [0.0], 30, dt=0.02)
    if b == 0.0:
        t_stop, q_stop = J * v0 / Fc, J * v0**2 / (2 * Fc)
    else:
        t_stop = J / b * np.log(1 + b * v0 / Fc)
        q_stop = J * v0 / b - Fc * J / b**2 * np.log(1 + b * v0 / Fc)
    after = 0.02 * np.arange(1, 31) > t_stop
    assert np.all(v[after] == 0.0) and np.all(v[~after] > 0.0)
    assert abs(q[-1, 0] - q_stop) < 1e-12
    assert np.all(q[after] == q[-1])  # at rest: the same bits from the stop on
    assert plant.stick_slip.events == 1 and plant.stuck.tolist() == [True]


# --- a pendulum --------------------------------------------------------------------------
MGL = 9.81


def test_pendulum_turning_points_and_rest_angle_follow_the_energy_balance():
    # Coulomb friction only: between two turning points the energy falls by F_c |dq|, so
    # mgl (cos q_{k+1} - cos q_k) = F_c |q_{k+1} - q_k|; the pendulum sticks at the first
    # turning point where gravity's torque |mgl sin q| is within F_s. From q0 = 1 rad:
    # turning at -0.5447, then 0.1262 rad, where |mgl sin q| = 1.24 < 3 N.m: it stays.
    # Measured: rest angle within 1.1e-12 rad of that root at 500 Hz (7e-14 at 1 kHz:
    # RK4's error on the swings), energy never rising
    # (largest increase between periods: 0.0), friction work = energy lost to 1e-13.
    Fc, Fs = 2.0, 3.0
    plant = RK4Plant(Pendulum(1.0, MGL), 500.0, friction=StickSlipFriction(Fs, Fc))
    plant.reset([1.0], [0.0])
    q, v = run(plant, [0.0], 230)
    points = [1.0]
    while abs(MGL * np.sin(points[-1])) > Fs:
        qk = points[-1]
        lo, hi = sorted((-qk, 0.0))
        points.append(
            bisect(lambda x, qk=qk: MGL * (np.cos(x) - np.cos(qk)) - Fc * abs(qk - x), lo, hi)
        )
    assert len(points) == 3
    assert abs(q[-1, 0] - points[-1]) < 1e-11 and v[-1, 0] == 0.0
    assert plant.stuck.tolist() == [True] and plant.stick_slip.events == 2
    energy = 0.5 * v[:, 0] ** 2 + MGL * (1.0 - np.cos(q[:, 0]))
    assert np.diff(energy).max() <= 1e-13
    lost = MGL * (1.0 - np.cos(1.0)) - energy[-1]
    assert lost == pytest.approx(Fc * np.abs(np.diff(points)).sum(), rel=1e-12)
    # what the smooth tanh model cannot do: hold the pendulum off its lowest point. It
    # creeps down at the speed where F_c tanh(v / 0.01) balances gravity (6.9 mrad/s)
    smooth = RK4Plant(Pendulum(1.0, MGL), 500.0, friction=Friction(None, np.array([Fc])))
    smooth.reset([points[-1]], [0.0])
    qs, vs = run(smooth, [0.0], 50)
    creep = 0.01 * np.arctanh(MGL * np.sin(qs[-1, 0]) / Fc)
    assert vs[-1, 0] == pytest.approx(-creep, rel=2e-3) and creep > 6.5e-3  # 6e-4 off


def test_a_stuck_pendulum_is_held_by_exactly_the_gravity_torque():
    # at 0.2 rad with 0.5 N.m applied: the friction holds tau - mgl sin(q) = -1.449 N.m,
    # within F_s = 2: the joint does not move at all
    plant = RK4Plant(Pendulum(1.0, MGL), 1000.0, friction=StickSlipFriction(2.0, 1.0))
    plant.reset([0.2], [0.0])
    q, v = run(plant, [0.5], 20)
    assert np.all(q == 0.2) and np.all(v == 0.0)
    assert plant.friction_torque([0.5])[0] == pytest.approx(0.5 - MGL * np.sin(0.2), rel=1e-14)


def test_integration_across_the_switches_converges_at_fourth_order():
    # pendulum with Stribeck, viscous and 0.3 N.m held, from 1 rad: two stop-and-reverse
    # events by 2.3 s. Differences between successive halvings of the plant step
    # (100 -> 800 Hz: 6.1e-7, 4.2e-8, 2.7e-9) fall by 14.4 and 15.8 (RK4: 16): the events are
    # located without losing the order
    fr = StickSlipFriction(2.0, 1.2, 0.3, 0.05)
    finals = []
    for rate in (100.0, 200.0, 400.0, 800.0):
        plant = RK4Plant(Pendulum(1.0, MGL), rate, friction=fr)
        plant.reset([1.0], [0.0])
        q, v = run(plant, [0.3], 230)
        assert plant.stick_slip.events == 2
        finals.append(np.array([q[-1, 0], 0.01 * v[-1, 0]]))
    diffs = [np.abs(a - b).max() for a, b in itertools.pairwise(finals)]
    assert diffs[0] / diffs[1] > 12 and diffs[1] / diffs[2] > 12
    assert diffs[2] < 1e-8


# --- two joints --------------------------------------------------------------------------
def test_a_joint_held_while_the_other_moves_breaks_away_when_the_coupling_exceeds_it():
    # planar two-link arm, joint 2 frictionless and driven by 0.2 N.m, joint 1 free of
    # torque with F_s = 0.5 N.m. While joint 1 is held, joint 2 turns at
    # alpha = tau2 / a2 (the locked-arm inertia of joint 2), and the torque holding joint
    # 1 is the inverse dynamics of that motion, f1 = -(a2 + a3 cos q2) alpha
    # + a3 sin(q2) v2^2 (from the model's regressor here): -0.455 N.m at first, rising as
    # the centrifugal term grows. Joint 1 breaks away when f1 reaches +0.5 N.m
    # (t_b = 0.765 s): the plant holds it bit for bit until the last period before t_b and
    # lets it go in the period containing t_b.
    model = PlanarTwoLink()
    a2 = model.parameters[1]
    fr = StickSlipFriction([0.5, 0.0], [0.4, 0.0])
    plant = RK4Plant(model, 500.0, friction=fr)
    q0 = np.array([0.4, 0.3])
    plant.reset(q0, [0.0, 0.0])
    tau = np.array([0.0, 0.2])
    alpha = tau[1] / a2

    def holding(t):
        q2, v2 = q0[1] + 0.5 * alpha * t**2, alpha * t
        y = model.regressor(np.array([q0[0], q2]), np.array([0.0, v2]),
                            np.array([0.0, v2]), np.array([0.0, alpha]))  # fmt: skip
        return tau[0] - (y @ model.parameters)[0]

    t_b = bisect(lambda t: holding(t) - 0.5, 0.5, 1.0)
    assert t_b == pytest.approx(0.765, abs=1e-3)
    dt = 0.02
    held = []
    for k in range(1, 41):
        q, v = plant.step(tau, dt)
        t = k * dt
        if t < t_b:
            held.append(k)
            assert q[0] == q0[0] and v[0] == 0.0, t
            assert q[1] == pytest.approx(q0[1] + 0.5 * alpha * t**2, abs=1e-13)
            assert plant.friction_torque(tau)[0] == pytest.approx(holding(t), abs=1e-13)
        elif t - dt < t_b:
            assert q[0] != q0[0] and not plant.stuck[0]
    assert held[-1] == 38 and plant.stick_slip.events == 1


def test_a_two_link_arm_coasting_to_rest_never_gains_energy():
    # no gravity, no torque, v0 = [1, -2] rad/s, dry friction on both joints: the kinetic
    # energy 1/2 v' H v must fall at every period (stuck joints do no work, sliding ones
    # dissipate), across every stop of one joint while the other moves. Measured: 2 events,
    # at rest for good after 0.63 s, largest rise 0.0 (bound: 1e-12 of E0 for round-off)
    model = PlanarTwoLink()
    fr = StickSlipFriction([0.4, 0.15], [0.3, 0.1], [0.01, 0.01], [0.05, 0.05])
    plant = RK4Plant(model, 500.0, friction=fr)
    plant.reset([0.0, 1.0], [1.0, -2.0])
    q, v = run(plant, [0.0, 0.0], 80)
    energy = np.array([0.5 * x @ model.mass_matrix(p) @ x for p, x in zip(q, v, strict=True)])
    e0 = 0.5 * np.array([1.0, -2.0]) @ model.mass_matrix([0.0, 1.0]) @ np.array([1.0, -2.0])
    assert np.diff(np.r_[e0, energy]).max() <= 1e-12 * e0
    assert plant.stick_slip.events >= 2 and plant.stuck.all()
    assert energy[-1] == 0.0 and np.all(q[-1] == q[-2])


# --- the settings ------------------------------------------------------------------------
def test_settings_are_validated_per_joint():
    with pytest.raises(
        InvalidInputError, match=r"static_friction must be >= .*joint 1: 0.04 < 0.05"
    ):
        Imperfections(coulomb=0.05, static_friction=[0.075, 0.04]).resolve(2)
    with pytest.raises(InvalidInputError, match="give static_friction too"):
        Imperfections(stribeck_velocity=0.01)
    with pytest.raises(InvalidInputError, match="stribeck_velocity must be positive"):
        Imperfections(static_friction=0.1, stribeck_velocity=0.0)
    with pytest.raises(InvalidInputError, match="static_friction must be non-negative"):
        Imperfections(static_friction=-0.1)
    with pytest.raises(ShapeError):
        Imperfections(static_friction=[0.1, 0.2]).resolve(3)
    with pytest.raises(
        InvalidInputError, match=r"static must be >= StickSlipFriction\.coulomb"
    ):
        StickSlipFriction(0.1, 0.2)
    with pytest.raises(ShapeError, match="different lengths"):
        StickSlipFriction([0.1, 0.2], [0.1, 0.1, 0.1])
    with pytest.raises(InvalidInputError, match="stiction must be True or False"):
        Imperfections.mit_arm(stiction="yes")
    with pytest.raises(ShapeError):
        RK4Plant(UnitInertia(3), 1000.0, friction=StickSlipFriction([0.1, 0.2]))


def test_the_mit_arm_preset_and_what_the_simulator_builds_from_it():
    imp = Imperfections.mit_arm(stiction=True)
    assert (imp.static_friction, imp.stribeck_velocity) == (0.075, 0.01)
    assert (MIT_ARM_STATIC_FRICTION, MIT_ARM_STRIBECK_VELOCITY) == (0.075, 0.01)
    assert Imperfections.mit_arm().static_friction is None
    fr = Friction.from_imperfections(imp, 2)
    assert isinstance(fr, StickSlipFriction)
    np.testing.assert_array_equal(fr.static, [0.075, 0.075])
    np.testing.assert_array_equal(fr.coulomb, [0.05, 0.05])
    np.testing.assert_array_equal(fr.viscous, [0.02, 0.02])
    # kinetic law: Stribeck fall from 0.075 to 0.05 N.m, sign(v), + viscous
    np.testing.assert_allclose(
        fr(np.array([0.01, -1.0])),
        [0.05 + 0.025 * np.exp(-1.0) + 0.02 * 0.01, -(0.05 + 0.025 * np.exp(-1e4)) - 0.02],
        rtol=1e-15,
    )
    assert fr(np.zeros(2)).tolist() == [0.0, 0.0]  # at rest the plant solves the torque


def test_simulate_holds_a_joint_whose_controller_torque_is_below_break_away():
    # a unit inertia pushed by 0.07 N.m (< 0.075) and another by 0.08 N.m (> 0.075) under
    # the preset's friction: the first stays at exactly 0, the second moves
    log = simulate(
        UnitInertia(2), Constant([0.07, 0.08]), QuinticTrajectory([0, 0], [0, 0], 1.0),
        0.5, imperfections=Imperfections(coulomb=0.05, static_friction=0.075),
    )  # fmt: skip
    assert np.all(log.q[:, 0] == 0.0) and np.all(log.v[:, 0] == 0.0)
    np.testing.assert_allclose(log.v[-1, 1], 0.03 * 0.5, rtol=1e-12)  # (0.08 - 0.05) t


def test_plant_rate_rule_measures_the_smooth_flow_between_events():
    # the MIT arm's case-study motion: with the stick-slip preset the rule picks what it
    # picks with the smooth friction (1 kHz), instead of its 16x cap (a probe at rest with
    # a sign(v) friction would chatter)
    from regressor_ctrl.models.mit_arm import PaperArmModel

    traj = QuinticTrajectory(np.deg2rad([20.0, 100.0]), np.deg2rad([70.0, 160.0]), 0.5)
    rates = [
        default_plant_rate(PaperArmModel(), 200.0, traj, 1.0,
                           friction=Friction.from_imperfections(imp, 2))
        for imp in (Imperfections.mit_arm(), Imperfections.mit_arm(stiction=True))
    ]  # fmt: skip
    assert rates == [1000.0, 1000.0]


def test_a_failing_plant_with_stick_slip_friction_ends_as_a_divergence():
    # the dynamics' own error inside an RK4 stage (here a ModelError past q = 0.1) ends the
    # period as SimulationDivergedError(cause="plant") with the time of the failing step,
    # as on the smooth plant; a speed above max_velocity as cause="speed"
    from regressor_ctrl.exceptions import ModelError, SimulationDivergedError

    class Breaks(UnitInertia):
        def forward_dynamics(self, q, v, tau):
            if q[0] > 0.1:
                raise ModelError("out of range")
            return super().forward_dynamics(q, v, tau)

    plant = RK4Plant(Breaks(1), 1000.0, friction=StickSlipFriction(0.5, 0.3))
    plant.reset([0.0], [0.0])
    with pytest.raises(SimulationDivergedError, match="out of range") as info:
        run(plant, [2.0], 100)  # a = 1.7: q = 0.1 at t = 0.343 s
    assert info.value.cause == "plant" and info.value.time == pytest.approx(0.342, abs=2e-3)
    fast = RK4Plant(UnitInertia(1), 1000.0, friction=StickSlipFriction(0.5, 0.3),
                    max_velocity=1.0)  # fmt: skip
    fast.reset([0.0], [0.0])
    with pytest.raises(SimulationDivergedError, match="max_velocity") as info:
        run(fast, [2.0], 100)  # v = 1.7 t reaches 1 at 0.588 s
    assert info.value.cause == "speed" and info.value.time == pytest.approx(0.589, abs=2e-3)
