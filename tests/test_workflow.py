"""The simulate workflow's library calls (regressor_ctrl.workflow)."""

from __future__ import annotations

import io

import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError
from regressor_ctrl.workflow import (
    ProgressBar,
    chain_callbacks,
    demo_trajectory,
    load_robot,
    prepare_output_folder,
    start_configuration,
    viewer_session,
)


class FakeClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_progress_bar_waits_for_its_delay_then_redraws_at_most_every_0_2_s():
    clock, out = FakeClock(), io.StringIO()
    bar = ProgressBar(2.0, delay=1.0, stream=out, clock=clock)
    clock.now += 0.99
    bar.update(0.5)
    assert out.getvalue() == ""  # before the delay: nothing
    clock.now += 0.02
    bar.update(1.0)
    assert out.getvalue().endswith(" 50.0%  t = 1.00 / 2.00 s")
    drawn = out.getvalue()
    clock.now += 0.1
    bar.update(1.5)
    assert out.getvalue() == drawn  # within 0.2 s of the last draw: not redrawn
    clock.now += 0.15
    bar.update(1.5)
    assert out.getvalue().endswith(" 75.0%  t = 1.50 / 2.00 s")
    bar.finish()
    assert out.getvalue().endswith("100.0%  t = 2.00 / 2.00 s\n")


def test_progress_bar_of_a_quick_run_or_disabled_prints_nothing():
    clock, out = FakeClock(), io.StringIO()
    quick = ProgressBar(2.0, delay=60.0, stream=out, clock=clock)
    clock.now += 59.0
    quick.update(2.0)
    quick.finish()
    off = ProgressBar(2.0, delay=0.0, enabled=False, stream=out, clock=clock)
    off.update(1.0)
    off.finish()
    assert out.getvalue() == ""


def test_chain_callbacks_calls_each_in_order_and_none_for_none():
    assert chain_callbacks(None, None) is None
    seen = []
    cb = chain_callbacks(
        lambda t, q: seen.append(("a", t)), None, lambda t, q: seen.append(("b", t))
    )
    cb(0.5, np.zeros(2))
    assert seen == [("a", 0.5), ("b", 0.5)]


def test_prepare_output_folder_creates_it_and_rejects_a_file(tmp_path):
    assert prepare_output_folder(None) is None
    assert prepare_output_folder(tmp_path / "a" / "b") == tmp_path / "a" / "b"
    assert (tmp_path / "a" / "b").is_dir()
    (tmp_path / "f").write_text("x")
    with pytest.raises(OSError, match="it is a file, not a folder"):
        prepare_output_folder(tmp_path / "f")


def test_load_robot_rejects_a_folder(tmp_path):
    with pytest.raises(InvalidInputError, match="is a folder"):
        load_robot(str(tmp_path))


def test_start_configuration_is_the_middle_of_the_joint_limits(planar_arm_urdf, tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(planar_arm_urdf)
    model, urdf = load_robot(str(path))
    assert urdf == str(path)
    pm = model.pinocchio_model
    np.testing.assert_allclose(
        start_configuration(model), 0.5 * (pm.lowerPositionLimit + pm.upperPositionLimit)
    )


def test_demo_trajectories_move_by_the_amplitude_in_degrees(planar_arm):
    q0 = np.array([0.1, -0.2])
    quintic = demo_trajectory(planar_arm, "quintic", 20.0, 2.0, q0)
    np.testing.assert_allclose(quintic(1.0)[0] - q0, np.deg2rad([20.0, -20.0]), atol=1e-15)
    sinusoid = demo_trajectory(planar_arm, "sinusoid", 20.0, 2.0, q0)
    t = np.linspace(0.0, 10.0, 2001)
    excursion = np.array([np.abs(sinusoid(ti)[0] - q0) for ti in t]).max(axis=0)
    assert np.all(excursion <= np.deg2rad(20.0) + 1e-12)
    assert np.all(excursion > 0.9 * np.deg2rad(20.0))
    with pytest.raises(InvalidInputError, match="quintic' or 'sinusoid"):
        demo_trajectory(planar_arm, "circle", 20.0, 2.0, q0)


def test_a_viewer_session_on_a_network_interface_warns_and_is_closed(planar_arm, capsys):
    pytest.importorskip("meshcat")
    with viewer_session(True, lambda: (planar_arm, None), "0.0.0.0") as viewer:
        assert viewer.host == "0.0.0.0" and viewer.is_running
    assert not viewer.is_running
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("Meshcat viewer: http://")
    assert err[1].startswith("warning: the viewer listens on 0.0.0.0: anyone who can reach")
    # no warning for the loopback addresses (the default viewer is tested in test_viz)
    from regressor_ctrl.viz._meshcat_server import is_loopback

    assert all(map(is_loopback, ["127.0.0.1", "127.0.1.1", "::1", "[::1]", "localhost"]))
    assert not any(map(is_loopback, ["0.0.0.0", "::", "192.0.2.2", "vm", ""]))


def test_option_types_apply_the_library_rule_and_raise_what_argparse_needs():
    import argparse
    import functools

    from regressor_ctrl._validation import as_int, as_scalar
    from regressor_ctrl.workflow import option_type

    positive = option_type(functools.partial(as_scalar, positive=True))
    assert positive("2.5") == 2.5 and type(positive("3")) is float
    for text, message in [
        ("0", "must be a positive finite number, got 0.0"),
        ("nan", "must be a positive finite number, got nan"),
        ("fast", "'fast' is not a number"),
    ]:
        with pytest.raises(argparse.ArgumentTypeError) as info:
            positive(text)
        assert str(info.value) == message
    count = option_type(functools.partial(as_int, minimum=1), int, "an integer")
    assert count("4") == 4
    with pytest.raises(
        argparse.ArgumentTypeError, match=r"^must be a positive integer, got 0$"
    ):
        count("0")
    with pytest.raises(argparse.ArgumentTypeError, match=r"^'1\.5' is not an integer$"):
        count("1.5")
