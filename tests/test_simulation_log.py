import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, SaturationWarning
from regressor_ctrl.simulation import Imperfections, SimulationLog, simulate
from regressor_ctrl.trajectories import QuinticTrajectory, TimeScaledTrajectory
from simulation_support import PlanarTwoLink, ToyAdaptive


def hand_log(errors_rad, t=None):
    """A joint-space log with q_d = 0 and q = the given errors (N, nv)."""
    e = np.asarray(errors_rad, float)
    n, nv = e.shape
    t = np.arange(n) * 0.1 if t is None else np.asarray(t, float)
    z = np.zeros((n, nv))
    return SimulationLog(t=t, q=e, v=z, q_d=z, v_d=z, a_d=z, tau_cmd=z, tau_applied=z)


def test_error_metrics_in_degrees_over_windows():
    e = np.deg2rad([[0.0, 1.0], [-3.0, 2.0], [1.0, -4.0], [0.5, 0.0]])  # t = 0, .1, .2, .3
    log = hand_log(e)
    np.testing.assert_allclose(log.max_error_deg(), [3.0, 4.0], rtol=1e-14)
    np.testing.assert_allclose(log.max_error_deg(0.15), [1.0, 4.0], rtol=1e-14)
    np.testing.assert_allclose(log.max_error_deg(0.0, 0.1), [3.0, 2.0], rtol=1e-14)
    np.testing.assert_allclose(
        log.rms_error_deg(), np.sqrt([(9 + 1 + 0.25) / 4, (1 + 4 + 16) / 4]), rtol=1e-14
    )
    np.testing.assert_allclose(log.final_error_deg(), [0.5, 0.0], rtol=1e-14)
    with pytest.raises(InvalidInputError, match=r"no sample in the window \[5, 6\] s"):
        log.max_error_deg(5.0, 6.0)
    with pytest.raises(InvalidInputError, match="joint space; use max_error_deg"):
        log.max_error_mm()


def test_units_per_joint_prismatic_in_mm_and_no_deg_metric_holds_mm(tmp_path):
    # joint 1 revolute (rad), joint 2 prismatic (m): 2 deg and 3 mm at the second row
    e = np.array([[0.0, 0.0], [np.deg2rad(2.0), 0.003], [0.0, -0.001]])
    log = hand_log(e)
    assert log.error_units == ["deg", "deg"]
    log.linear_joints = np.array([False, True])
    assert log.error_units == ["deg", "mm"]
    np.testing.assert_allclose(log.max_error(), [2.0, 3.0], rtol=1e-14)
    np.testing.assert_allclose(log.final_error(), [0.0, 1.0], rtol=1e-14)
    np.testing.assert_allclose(
        log.rms_error(), [np.sqrt(4 / 3), np.sqrt((9 + 1) / 3)], rtol=1e-14
    )
    with pytest.raises(
        InvalidInputError, match=r"joint\(s\) \[1\] .* prismatic.*max_error\(\)"
    ):
        log.max_error_deg()
    with pytest.raises(InvalidInputError, match="prismatic"):
        log.final_error_deg()
    log.save(tmp_path / "log.npz")
    back = SimulationLog.load(tmp_path / "log.npz")
    assert back.error_units == ["deg", "mm"]
    np.testing.assert_array_equal(back.linear_joints, [False, True])
    assert "deg; mm for prismatic joints" in back.summary()
    log.linear_joints = np.array([True])
    with pytest.raises(InvalidInputError, match=r"linear_joints must have shape \(2,\)"):
        log.check()


def test_windows_include_a_sample_within_1e_9_s_of_their_ends():
    # sample times k / rate are rounded: 3 * 0.1 = 0.30000000000000004 > 0.3
    e = np.deg2rad([[0.0], [1.0], [2.0], [5.0]])
    log = hand_log(e)
    assert log.t[3] > 0.3
    np.testing.assert_allclose(log.max_error(0.3), [5.0], rtol=1e-14)
    np.testing.assert_allclose(log.max_error(0.0, 0.1), [1.0], rtol=1e-14)


def test_error_at_peak_torque_and_settling_time():
    t = np.linspace(0, 1, 11)
    e = np.deg2rad(np.column_stack([np.where(t < 0.45, 2.0, 0.5), np.full(11, 0.5)]))
    log = hand_log(e, t)
    # joint 1 is above 1 deg until t = 0.4, below from t = 0.5 on; joint 2 never above
    np.testing.assert_allclose(log.settling_time(1.0), [0.5, 0.0])
    np.testing.assert_allclose(log.settling_time(0.4), [1.0, 1.0])  # above at the end
    np.testing.assert_allclose(log.error_at(0.42), [2.0, 0.5], rtol=1e-14)  # row t = 0.4
    log.tau_applied = np.column_stack([np.sin(7 * t), -3.0 * t])
    log.tau_cmd = 2.0 * log.tau_applied
    np.testing.assert_allclose(log.peak_torque(), [np.abs(np.sin(7 * t)).max(), 3.0])
    np.testing.assert_allclose(log.peak_torque(0.0, 0.5, applied=False)[1], 3.0)


def run_adaptive_scaled():
    plant = PlanarTwoLink()
    base = QuinticTrajectory([0.2, 1.0], [1.2, 2.0], 0.4)
    traj = TimeScaledTrajectory(base, 1.0)
    ctrl = ToyAdaptive(plant, lam=10.0, kd=2.0, gamma=0.5, a0=0.8 * plant.parameters)
    imp = Imperfections(torque_limit=2.0, velocity_noise_std=0.01)
    with pytest.warns(SaturationWarning, match="torque limit was active"):  # 35.5 %
        return simulate(plant, ctrl, traj, 0.6, imperfections=imp)


def test_save_load_round_trip(tmp_path):
    log = run_adaptive_scaled()
    assert "time_scale_rate" in log.extras and log.a_hat is not None
    path = tmp_path / "run.npz"
    log.save(path)
    back = SimulationLog.load(path)
    for name in ("t", "q", "v", "q_d", "v_d", "a_d", "tau_cmd", "tau_applied", "a_hat", "s",
                 "a_true", "q_meas", "v_meas"):  # fmt: skip
        np.testing.assert_array_equal(getattr(back, name), getattr(log, name), err_msg=name)
    assert back.x is None and back.frame is None
    assert back.parameter_names == log.parameter_names == ["a1", "a2", "a3"]
    assert back.control_rate == 200.0 and back.plant_rate == log.plant_rate  # (the rule's)
    assert back.metadata == log.metadata
    np.testing.assert_array_equal(
        back.extras["time_scale_rate"], log.extras["time_scale_rate"]
    )
    np.testing.assert_array_equal(back.max_error_deg(0.2), log.max_error_deg(0.2))
    back.check()


def test_load_rejects_foreign_files(tmp_path):
    path = tmp_path / "other.npz"
    np.savez(path, t=np.zeros(3))
    with pytest.raises(InvalidInputError, match="not a saved SimulationLog"):
        SimulationLog.load(path)


def test_check_names_the_inconsistent_field():
    log = hand_log(np.zeros((3, 2)))
    assert log.check() is log
    log.tau_cmd = np.zeros((2, 2))
    with pytest.raises(InvalidInputError, match=r"tau_cmd must have shape \(3, ...\)"):
        log.check()
    log = hand_log(np.zeros((3, 2)), t=[0.0, 0.2, 0.1])
    with pytest.raises(InvalidInputError, match="strictly increasing"):
        log.check()
    log = hand_log(np.zeros((3, 2)))
    log.q[1, 0] = np.nan
    with pytest.raises(InvalidInputError, match="q holds NaN"):
        log.check()
    log = hand_log(np.zeros((3, 2)))
    log.a_hat, log.parameter_names = np.zeros((3, 2)), ["a"]
    with pytest.raises(InvalidInputError, match="1 parameter_names for 2 columns"):
        log.check()


def test_summary_reports_errors_torques_and_estimates():
    log = run_adaptive_scaled()
    text = log.summary()
    assert "tracking error (deg)" in text and "peak |tau_cmd|" in text
    assert "final estimates (true)" in text and "a3" in text
    assert f"{log.max_error_deg()[0]:8.4f}" in text


def test_parameter_error_needs_estimates_and_truth():
    log = run_adaptive_scaled()
    np.testing.assert_allclose(log.parameter_error()[0], log.a_hat[0] - log.a_true)
    with pytest.raises(InvalidInputError, match="needs both a_hat"):
        hand_log(np.zeros((2, 2))).parameter_error()


def test_cartesian_log_round_trip(tmp_path):
    from regressor_ctrl.trajectories import CartesianQuintic
    from simulation_support import PD

    plant = PlanarTwoLink()
    q0 = np.array([0.3, 1.2])
    x0 = plant.frame_position(q0)
    traj = CartesianQuintic(x0, x0 + np.array([0.02, 0.01, 0.0]), 0.3, "tip")

    class JointPD(PD):  # holds q0 (the log records the frame error against x_d anyway)
        def __call__(self, t, q, v, x_d, xd_dot, xd_ddot):
            return -self.kd * v - self.kp * (q - q0)

    log = simulate(plant, JointPD([5.0, 5.0], [1.0, 1.0]), traj, 0.4, q0=q0)
    assert log.a_hat is None and log.s is None
    log.save(tmp_path / "cart.npz")
    back = SimulationLog.load(tmp_path / "cart.npz").check()
    assert back.frame == "tip" and back.space == "cartesian"
    np.testing.assert_array_equal(back.x, log.x)
    # the frame stays at x0 while x_d moves 20 mm in x, 10 mm in y
    np.testing.assert_allclose(back.final_error_mm()[:2], [20.0, 10.0], rtol=1e-6)
    assert back.a_hat is None and back.parameter_names is None
    assert "tip position error (mm)" in back.summary()


# --- save / load round trips and refusals (issue 9, item 5) -----------------------------
def test_save_without_suffix_writes_npz_and_load_finds_it_by_the_same_name(tmp_path):
    log = hand_log(np.deg2rad([[0.0, 1.0], [2.0, -1.0]]))
    log.save(tmp_path / "run")  # NumPy appends .npz
    assert (tmp_path / "run.npz").is_file() and not (tmp_path / "run").exists()
    for name in (tmp_path / "run", str(tmp_path / "run"), tmp_path / "run.npz"):
        back = SimulationLog.load(name)
        np.testing.assert_array_equal(back.q, log.q)  # bit for bit


@pytest.mark.parametrize(
    ("content", "reason"),
    [
        (b"not a zip at all\n", "not a saved SimulationLog"),  # a text file
        (b"PK\x03\x04 truncated zip", "not a saved SimulationLog"),
        (None, "no such file"),
    ],
    ids=["text", "broken-zip", "missing"],
)
def test_a_file_that_is_no_log_is_a_project_error_naming_the_file(tmp_path, content, reason):
    from regressor_ctrl.exceptions import LogFileError

    path = tmp_path / "run.npz"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(LogFileError, match=reason) as info:
        SimulationLog.load(path)
    assert info.value.path == str(path) and isinstance(info.value, OSError)
    assert "\n" not in str(info.value)


def test_a_damaged_header_or_an_npy_file_is_a_project_error(tmp_path):
    from regressor_ctrl.exceptions import LogFileError

    np.savez(tmp_path / "bad.npz", header=np.array("{not json"), t=np.zeros(2))
    with pytest.raises(LogFileError, match="JSONDecodeError"):  # was a raw JSONDecodeError
        SimulationLog.load(tmp_path / "bad.npz")
    np.savez(tmp_path / "list.npz", header=np.array("[1, 2]"))
    with pytest.raises(LogFileError, match="bad header"):
        SimulationLog.load(tmp_path / "list.npz")
    np.save(tmp_path / "array.npy", np.zeros(3))
    with pytest.raises(LogFileError, match="not a saved SimulationLog"):
        SimulationLog.load(tmp_path / "array.npy")


def test_object_extras_are_refused_at_save_not_at_load(tmp_path):
    from regressor_ctrl.exceptions import LogFileError

    log = hand_log(np.zeros((2, 2)))
    log.extras["labels"] = np.array([{"a": 1}, None], dtype=object)
    with pytest.raises(LogFileError, match=r"extras\['labels'\] holds Python objects"):
        log.save(tmp_path / "run.npz")
    assert not (tmp_path / "run.npz").exists()  # nothing half-written
    log.extras["labels"] = np.array(["start", "end"])  # strings save and load
    log.save(tmp_path / "run.npz")
    assert SimulationLog.load(tmp_path / "run.npz").extras["labels"].tolist() == [
        "start", "end",
    ]  # fmt: skip


def test_a_path_that_is_no_path_or_cannot_be_written_is_refused(tmp_path):
    from regressor_ctrl.exceptions import LogFileError

    log = hand_log(np.zeros((2, 2)))
    for bad in (None, 3.5, "", b"run"):
        with pytest.raises(InvalidInputError, match="path"):
            log.save(bad)
    with pytest.raises(LogFileError, match="cannot be written"):
        log.save(tmp_path / "no" / "such" / "folder" / "run.npz")
    with pytest.raises(
        InvalidInputError,
        match=r"^time t_start must be a real number of seconds \(-inf/inf for no bound\)",
    ):
        log.max_error("0.5")
    with pytest.raises(InvalidInputError, match="time t_end must be a number of seconds"):
        log.max_error(0.0, float("nan"))
    np.testing.assert_array_equal(log.max_error(-np.inf, np.inf), log.max_error())
