"""Every deliberate error of the package is defined in regressor_ctrl.exceptions."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import regressor_ctrl
from regressor_ctrl import exceptions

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
        assert issubclass(cls, exceptions.RegressorCtrlError), cls
        assert cls.__name__ in exceptions.__all__, cls
