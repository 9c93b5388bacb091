"""The size of a run is checked before it starts (regressor_ctrl.simulation.limits)."""

import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, RunTooLargeError, SaturationWarning
from regressor_ctrl.simulation import RK4Plant, simulate
from regressor_ctrl.simulation.limits import (
    DEFAULT_MAX_LOG_BYTES,
    MAX_STEPS_PER_PERIOD,
    RAISE_WITH,
    RunLimits,
)
from regressor_ctrl.trajectories import QuinticTrajectory
from simulation_support import PD, ToyAdaptive, UnitInertia

TRAJ = QuinticTrajectory([0.0, 0.0], [0.2, 0.1], 0.5)


def _log_bytes(log):
    """Bytes of every array the log holds (what the estimate must predict)."""
    arrays = [
        log.t,
        log.q,
        log.v,
        log.q_meas,
        log.v_meas,
        log.q_d,
        log.v_d,
        log.a_d,
        log.tau_cmd,
        log.tau_applied,
        log.a_hat,
        log.s,
        log.x,
        *log.extras.values(),
    ]
    return sum(a.nbytes for a in arrays if a is not None)  # fmt: skip


@pytest.mark.parametrize("adaptive", [False, True], ids=["pd", "adaptive"])
def test_the_memory_estimate_is_the_log_the_run_allocates(adaptive):
    plant = UnitInertia(2)
    controller = ToyAdaptive(plant) if adaptive else PD([4.0, 4.0], [2.0, 2.0])
    log = simulate(plant, controller, TRAJ, 1.0)  # 201 rows
    need = _log_bytes(log)
    # rows x (t, 6 nv joint columns, 3 dim desired columns) x 8 bytes: 201 x 19 x 8 =
    # 30552 (PD); the toy adaptive law adds a_hat (2), its growth flag (1) and s (2):
    # 201 x 24 x 8 = 38592
    assert need == 201 * 8 * (19 + (5 if adaptive else 0))
    with pytest.raises(RunTooLargeError, match=r"would take (30\.6|38\.6) kB") as info:
        simulate(plant, controller, TRAJ, 1.0, limits=RunLimits(max_log_bytes=need - 1))
    assert info.value.estimate == need and info.value.limit == need - 1
    assert info.value.option == "max_log_bytes"  # the RunLimits field that raises it
    assert "201 control instants" in str(info.value) and "RunLimits(max_log_bytes" in str(
        info.value
    )
    # at the limit the run goes ahead
    simulate(plant, controller, TRAJ, 1.0, limits=RunLimits(max_log_bytes=need))


def test_a_duration_of_1e12_s_is_refused_up_front_with_its_size():
    with pytest.raises(RunTooLargeError) as info:  # was a MemoryError (or swapping)
        simulate(UnitInertia(2), PD([4.0, 4.0], [2.0, 2.0]), TRAJ, 1e12)
    # 2e14 rows x 19 columns x 8 bytes = 3.04e16 bytes against the 2 GiB default
    assert info.value.estimate == pytest.approx(8 * 19 * (2e14 + 1))
    assert info.value.limit == DEFAULT_MAX_LOG_BYTES == 2 * 1024**3
    assert "3e+04 TB" in str(info.value) or "3.04e+04 TB" in str(info.value)


def test_absurd_step_counts_are_refused_up_front_with_the_count():
    plant, ctrl = UnitInertia(2), PD([4.0, 4.0], [2.0, 2.0])
    # 5e9 Hz against a 200 Hz control rate: 2.5e7 RK4 steps per period (was a hang)
    with pytest.raises(RunTooLargeError, match=r"2.5e\+07 RK4 steps per control period"):
        simulate(plant, ctrl, TRAJ, 1.0, plant_rate=5e9)
    # the run's total: 200 periods x 50 steps = 1e4 > 5000
    with pytest.raises(RunTooLargeError, match=r"1e\+04 RK4 steps of the plant") as info:
        simulate(plant, ctrl, TRAJ, 1.0, plant_rate=1e4, limits=RunLimits(max_plant_steps=5e3))
    assert info.value.estimate == 1e4 and info.value.option == "max_plant_steps"
    assert str(info.value).endswith(RAISE_WITH.format(option="max_plant_steps"))
    # RK4Plant.step on its own: at most MAX_STEPS_PER_PERIOD steps in one call
    rk4 = RK4Plant(plant, 1000.0)
    rk4.reset(np.zeros(2), np.zeros(2))
    with pytest.raises(RunTooLargeError, match="above the limit of 1e") as info:
        rk4.step(np.zeros(2), 10.0 * MAX_STEPS_PER_PERIOD / 1000.0)
    assert info.value.option is None  # a fixed cap: no RunLimits field raises it


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "2GB", None])
def test_limits_must_be_positive_numbers(bad):
    with pytest.raises(InvalidInputError, match=r"RunLimits\.max_log_bytes"):
        RunLimits(max_log_bytes=bad)
    with pytest.raises(InvalidInputError, match=r"RunLimits\.max_plant_steps"):
        RunLimits(max_plant_steps=bad)
    with pytest.raises(InvalidInputError, match="limits must be a RunLimits"):
        simulate(UnitInertia(2), PD([4.0, 4.0], [2.0, 2.0]), TRAJ, 0.1, limits=1e9)


def test_the_estimate_counts_the_saturation_flags_of_a_torque_limit():
    from regressor_ctrl.simulation import Imperfections

    with pytest.warns(SaturationWarning, match="torque limit was active"):
        log = simulate(UnitInertia(2), PD([4.0, 4.0], [2.0, 2.0]), TRAJ, 1.0,
                       imperfections=Imperfections(torque_limit=0.5))  # fmt: skip
    # the (201, 2) bool flags add 2 bytes a row: 201 x (19 x 8 + 2) = 30954
    assert _log_bytes(log) == 201 * (19 * 8 + 2) == 30954
    with pytest.raises(RunTooLargeError, match="201 control instants of 154 bytes"):
        simulate(UnitInertia(2), PD([4.0, 4.0], [2.0, 2.0]), TRAJ, 1.0,
                 imperfections=Imperfections(torque_limit=0.5),
                 limits=RunLimits(max_log_bytes=30953))  # fmt: skip
