"""Each imperfection's effect, through the simulator (one test each) and unit checks."""

import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, SaturationWarning, ShapeError
from regressor_ctrl.simulation import MIT_ARM_ENCODER_RESOLUTION, Imperfections, simulate
from regressor_ctrl.trajectories import QuinticTrajectory, SinusoidTrajectory
from simulation_support import PD, Constant, UnitInertia


def hold(n, q=0.0):
    return QuinticTrajectory(np.full(n, q), np.full(n, q), 1.0)


def test_saturation_clips_the_applied_torque():
    plant = UnitInertia(2)
    with pytest.warns(SaturationWarning, match=r"100\.0 % of the samples .*joint 1, joint 2"):
        log = simulate(
            plant, Constant([20.0, -3.0]), hold(2), 0.5,
            imperfections=Imperfections(torque_limit=[9.0, 2.0]),
        )  # fmt: skip
    np.testing.assert_array_equal(log.tau_cmd[:, 0], 20.0)
    np.testing.assert_array_equal(log.tau_applied, np.tile([9.0, -2.0], (log.n_samples, 1)))
    # the plant felt the clipped torque: v = tau_applied t for a unit inertia
    np.testing.assert_allclose(log.v[-1], [9.0 * 0.5, -2.0 * 0.5], rtol=1e-12)


def test_gain_error_scales_the_applied_torque():
    log = simulate(
        UnitInertia(2), Constant([1.0, 1.0]), hold(2), 0.2,
        imperfections=Imperfections(gain_error=[0.1, -0.2]),
    )  # fmt: skip
    np.testing.assert_allclose(log.tau_applied, np.tile([1.1, 0.8], (log.n_samples, 1)))
    np.testing.assert_allclose(log.v[-1], [1.1 * 0.2, 0.8 * 0.2], rtol=1e-12)


def test_saturation_applies_after_the_gain_error():
    with pytest.warns(SaturationWarning, match=r"100\.0 % of the samples .*joint 1\)"):
        log = simulate(
            UnitInertia(1), Constant([8.8]), hold(1), 0.05,
            imperfections=Imperfections(torque_limit=9.0, gain_error=0.1),
        )  # fmt: skip
    np.testing.assert_allclose(log.tau_applied, 9.0)  # 1.1 * 8.8 = 9.68 -> 9


def test_viscous_friction_dissipates_exponentially():
    b, inertia, v0 = 0.5, 2.0, 3.0
    log = simulate(
        UnitInertia(1, inertia), Constant([0.0]), hold(1), 1.0, v0=[v0],
        imperfections=Imperfections(viscous=b),
    )  # fmt: skip
    # I v' = -b v  =>  v = v0 exp(-b t / I); RK4 at 2 kHz is accurate to ~1e-13
    np.testing.assert_allclose(log.v[:, 0], v0 * np.exp(-b * log.t / inertia), rtol=1e-10)
    energy = 0.5 * inertia * log.v[:, 0] ** 2
    assert np.all(np.diff(energy) < 0)
    # without friction nothing is lost
    free = simulate(UnitInertia(1, inertia), Constant([0.0]), hold(1), 1.0, v0=[v0])
    np.testing.assert_allclose(free.v[:, 0], v0, rtol=1e-15)


def test_coulomb_friction_decelerates_at_constant_rate_then_stops():
    c, v0 = 0.6, 0.3
    log = simulate(
        UnitInertia(1), Constant([0.0]), hold(1), 1.0, v0=[v0],
        imperfections=Imperfections(coulomb=c),
    )  # fmt: skip
    # while v >> coulomb_velocity (0.01 rad/s): v = v0 - c t (tanh(10) = 1 - 4e-9)
    moving = log.t < 0.3
    np.testing.assert_allclose(log.v[moving, 0], v0 - c * log.t[moving], atol=1e-5)
    # it stops near t = v0 / c = 0.5 s and stays (almost) at rest
    assert abs(log.v[-1, 0]) < 1e-3
    assert np.all(np.diff(log.v[:, 0] ** 2) <= 1e-15)


def test_encoder_quantization_to_0045_deg_steps():
    traj = SinusoidTrajectory([[0.5], [0.3]], [1.0], offset=[0.2, 1.0])
    log = simulate(
        UnitInertia(2), PD([50.0, 50.0], [5.0, 5.0]), traj, 1.0,
        imperfections=Imperfections(encoder_resolution=MIT_ARM_ENCODER_RESOLUTION),
    )  # fmt: skip
    assert np.rad2deg(MIT_ARM_ENCODER_RESOLUTION) == pytest.approx(0.045, rel=1e-15)
    counts = log.q_meas / MIT_ARM_ENCODER_RESOLUTION
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)  # whole counts
    err = np.abs(log.q_meas - log.q)
    assert err.max() <= 0.5 * MIT_ARM_ENCODER_RESOLUTION * (1 + 1e-12)
    assert err.max() > 0.4 * MIT_ARM_ENCODER_RESOLUTION  # it does quantize
    np.testing.assert_array_equal(log.v_meas, log.v)  # velocities untouched


def test_velocity_noise_has_the_requested_std_and_is_seeded():
    std = np.array([0.01, 0.05])
    imp = Imperfections(velocity_noise_std=std)
    kw = dict(imperfections=imp, control_rate=1000.0, plant_rate=1000.0)
    log = simulate(UnitInertia(2), Constant([0.0, 0.0]), hold(2), 4.0, **kw)
    noise = log.v_meas - log.v
    n = log.n_samples  # 4001 samples: the sample std has relative std 1/sqrt(2n) = 1.1 %
    np.testing.assert_allclose(noise.std(axis=0), std, rtol=0.05)
    assert np.all(np.abs(noise.mean(axis=0)) < 4 * std / np.sqrt(n))  # 4-sigma bound
    np.testing.assert_array_equal(log.q_meas, log.q)  # positions untouched
    again = simulate(UnitInertia(2), Constant([0.0, 0.0]), hold(2), 4.0, **kw)
    np.testing.assert_array_equal(again.v_meas, log.v_meas)  # same seed, same noise
    other = simulate(UnitInertia(2), Constant([0.0, 0.0]), hold(2), 4.0, seed=1, **kw)
    assert not np.array_equal(other.v_meas, log.v_meas)
    fixed = imp.replace(seed=7)
    a = simulate(UnitInertia(2), Constant([0.0, 0.0]), hold(2), 0.1, imperfections=fixed)
    b = simulate(
        UnitInertia(2), Constant([0.0, 0.0]), hold(2), 0.1, imperfections=fixed, seed=3
    )
    np.testing.assert_array_equal(a.v_meas, b.v_meas)  # Imperfections.seed wins


def test_one_sample_delay_shifts_the_applied_torque_by_one_step():
    traj = SinusoidTrajectory([[0.5]], [2.0])
    ctrl = PD([30.0], [3.0])
    log = simulate(UnitInertia(1), ctrl, traj, 0.5, imperfections=Imperfections(delay_steps=1))
    np.testing.assert_array_equal(log.tau_applied[0], 0.0)
    np.testing.assert_array_equal(log.tau_applied[1:], log.tau_cmd[:-1])
    undelayed = simulate(UnitInertia(1), ctrl, traj, 0.5)
    np.testing.assert_array_equal(undelayed.tau_applied, undelayed.tau_cmd)
    assert np.abs(log.q - undelayed.q).max() > 1e-4  # the delay changes the motion


def test_mit_arm_preset_has_the_papers_values():
    imp = Imperfections.mit_arm()
    res = imp.resolve(2)
    np.testing.assert_array_equal(res.torque_limit, [9.0, 9.0])
    np.testing.assert_allclose(np.rad2deg(res.encoder_resolution), 0.045, rtol=1e-15)
    assert imp.mit_arm(delay_steps=1).delay_steps == 1


def test_ideal_is_identity():
    res = Imperfections.ideal().resolve(3)
    tau = np.array([1.0, -50.0, 3.0])
    np.testing.assert_array_equal(res.actuate(tau), tau)
    assert not res.has_friction


def test_bad_values_raise_clear_errors():
    with pytest.raises(InvalidInputError, match="torque_limit must be positive"):
        Imperfections(torque_limit=0.0)
    with pytest.raises(InvalidInputError, match="delay_steps must be a non-negative integer"):
        Imperfections(delay_steps=-1)
    for bad in (-1.5, -1.0, np.inf, np.nan, [0.05, -1.0]):
        with pytest.raises(
            InvalidInputError,
            match=r"^Imperfections.gain_error must be finite numbers > -1 \(the motor "
            r"delivers \(1 \+ gain_error\) tau_cmd\), got \[",
        ):
            Imperfections(gain_error=bad)
    with pytest.raises(InvalidInputError, match="viscous must be non-negative"):
        Imperfections(viscous=-0.1)
    with pytest.raises(ShapeError, match=r"Imperfections.torque_limit must have shape \(3,\)"):
        Imperfections(torque_limit=[1.0, 2.0]).resolve(3)
    with pytest.raises(ShapeError, match="gain_error"):
        simulate(UnitInertia(3), Constant([0.0] * 3), hold(3), 0.1,
                 imperfections=Imperfections.mit_arm())  # fmt: skip


def test_equality_compares_values_including_arrays():
    assert Imperfections.mit_arm() == Imperfections.mit_arm()
    assert Imperfections.mit_arm() != Imperfections.mit_arm(delay_steps=1)
    assert Imperfections() == Imperfections.ideal()


@pytest.mark.parametrize(
    ("field", "bad"),
    [("seed", -1), ("seed", 1.5), ("seed", "abc"), ("gain_error", "abc"), ("gain_error", 1j),
     ("coulomb_velocity", "abc"), ("viscous", [[1.0, 2.0], [3.0]]), ("torque_limit", 1j)],
)  # fmt: skip
def test_strings_complex_and_bad_seeds_are_project_errors(field, bad):
    # (were TypeError / ValueError from float() and numpy)
    with pytest.raises(InvalidInputError, match=f"Imperfections.{field}"):
        Imperfections(**{field: bad})
