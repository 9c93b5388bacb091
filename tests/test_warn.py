"""regressor_ctrl._warn: every warning of the package points at the caller's line."""

from __future__ import annotations

import inspect
import warnings

import pytest

from regressor_ctrl import load_model
from regressor_ctrl._warn import warn_user
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.exceptions import (
    MissingInertiaWarning,
    PhysicalConsistencyWarning,
    RegressorCtrlWarning,
)


def _caught(call):
    """Run ``call()``, return the warnings it issued (all recorded)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call()
    return caught


def test_a_load_time_warning_names_the_users_line_whatever_the_entry_point(
    planar_arm_urdf,
):
    # RobotModel.from_urdf and load_model reach the massless-body warning through call
    # chains of different depths inside the package (a fixed stacklevel cannot serve
    # both): each warning is reported at this file's line that made the call.
    line = {}

    def via_from_urdf():
        line["from_urdf"] = inspect.currentframe().f_lineno + 1
        RobotModel.from_urdf(planar_arm_urdf, floating_base=True)

    def via_load_model():
        line["load_model"] = inspect.currentframe().f_lineno + 1
        load_model(planar_arm_urdf, floating_base=True)

    for name, call in (("from_urdf", via_from_urdf), ("load_model", via_load_model)):
        (w,) = [w for w in _caught(call) if issubclass(w.category, MissingInertiaWarning)]
        assert (w.filename, w.lineno) == (__file__, line[name]), name


def test_the_physics_check_of_an_example_robot_names_the_users_line():
    # hyq's welded links are impossible bodies (warned, not refused); with a fixed
    # stacklevel this warning pointed at a line of robot_model.py (measured)
    def load():
        line["hyq"] = inspect.currentframe().f_lineno + 1
        RobotModel.from_example_robot_data("hyq")

    line: dict[str, int] = {}
    (w,) = [w for w in _caught(load) if issubclass(w.category, PhysicalConsistencyWarning)]
    assert (w.filename, w.lineno) == (__file__, line["hyq"])


def test_warn_user_issues_the_instance_it_is_given_at_the_first_frame_outside():
    warning = RegressorCtrlWarning("a message")
    (w,) = _caught(lambda: warn_user(warning))
    assert w.message is warning and w.filename == __file__
    with pytest.warns(RegressorCtrlWarning, match="a message"):
        warn_user(RegressorCtrlWarning("a message"))
