"""Every deliberate error of the package is defined in regressor_ctrl.exceptions."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import numpy as np

import regressor_ctrl
from regressor_ctrl import exceptions
from regressor_ctrl.exceptions import (
    ConfigurationOutOfRangeError,
    GainError,
    NonFiniteError,
    format_names,
    format_value,
)

OPTIONAL = ("regressor_ctrl.viz.meshcat_viewer", "regressor_ctrl.plotting")


def _modules():
    for info in pkgutil.walk_packages(regressor_ctrl.__path__, "regressor_ctrl."):
        try:
            yield importlib.import_module(info.name)
        except ImportError:  # an optional extra that is not installed
            assert info.name.startswith(OPTIONAL) or "mujoco" in info.name, info.name


def test_every_exception_class_lives_in_exceptions_py():
    defined_elsewhere = [
        f"{module.__name__}.{name}"
        for module in _modules()
        for name, obj in vars(module).items()
        if inspect.isclass(obj)
        and issubclass(obj, BaseException)
        and obj.__module__ == module.__name__
        and module is not exceptions
    ]
    assert defined_elsewhere == []


def test_every_exception_derives_from_the_package_base_and_is_exported():
    classes = [
        obj
        for obj in vars(exceptions).values()
        if inspect.isclass(obj)
        and issubclass(obj, BaseException)
        and obj.__module__ == exceptions.__name__
    ]
    assert len(classes) >= 20
    for cls in classes:
        bases = (exceptions.RegressorCtrlError, exceptions.RegressorCtrlWarning)
        assert issubclass(cls, bases), cls
        assert cls.__name__ in exceptions.__all__, cls


# --- one readable line (issue 16 item 3) ----------------------------------------------
def test_format_names_lists_at_most_eight_then_counts():
    assert format_names(["a", "b"]) == "a, b"
    names = [f"j{i}" for i in range(20)]
    assert format_names(names) == "j0, j1, j2, j3, j4, j5, j6, j7, ... (20 in all)"


def test_format_value_is_one_short_line():
    assert format_value(0.5) == "0.5"
    assert format_value(np.array([1.0, -2.5])) == "[ 1. , -2.5]"
    assert format_value(np.zeros((7, 7))) == "array of shape (7, 7)"
    assert "\n" not in format_value(np.eye(2))


def test_errors_carrying_arrays_keep_the_array_and_a_short_message():
    K = np.zeros((7, 7))
    err = GainError("Kd", K, "must be positive definite", concerned=["j1", "j2"])
    assert str(err) == "gain Kd must be positive definite at j1, j2"
    assert err.value is K and err.concerned == ["j1", "j2"]
    q = np.linspace(0.0, 1.0, 50)
    err = ConfigurationOutOfRangeError(q, "the loop\n cannot close")
    assert str(err) == (
        "configuration array of shape (50,) is outside the linkage's range: the loop "
        "cannot close"
    )
    assert err.q is q
    err = NonFiniteError("v", list(range(100)))
    assert len(str(err)) < 120 and err.indices == list(range(100))


def test_a_divergence_carries_time_joints_cause_and_log_and_pickles_with_them():
    import pickle

    err = exceptions.SimulationDivergedError(0.25, [1], "the measurement is not finite",
                                             cause="measurement")  # fmt: skip
    assert str(err) == (
        "simulation diverged at t = 0.2500 s on joint(s) [1]: the measurement is not finite"
    )
    assert (err.time, err.joints, err.cause, err.log) == (0.25, [1], "measurement", None)
    err.log = {"rows": 3}  # stands for the SimulationLog simulate attaches
    back = pickle.loads(pickle.dumps(err))
    assert (str(back), back.time, back.joints, back.cause, back.log) == (
        str(err), 0.25, [1], "measurement", {"rows": 3},
    )  # fmt: skip
    # no joint to name (a non-finite estimate): no empty list in the message
    assert "joint" not in str(
        exceptions.SimulationDivergedError(1.0, [], "a_hat", cause="controller")
    )
    assert exceptions.SimulationDivergedError(0.0, [0], "x").cause == "plant"  # the default
