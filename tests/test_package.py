"""The package as a whole: supported versions, the top-level namespace, py.typed."""

from __future__ import annotations

import re
import sys
import warnings
from pathlib import Path

import pinocchio as pin
import pytest

import regressor_ctrl as rc

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = (ROOT / "pyproject.toml").read_text(encoding="utf-8")


def _version(text: str) -> tuple[int, ...]:
    return tuple(int(x) for x in re.findall(r"\d+", text)[:3])


def test_this_interpreter_and_pinocchio_are_in_the_declared_range():
    # pyproject.toml says what is supported; a test run on anything else fails here, so
    # `make test` (and each leg of `.ci/run --matrix`) tests what the package declares.
    python_min = re.search(r'requires-python = ">=([\d.]+)"', PYPROJECT).group(1)
    assert sys.version_info[:2] >= _version(python_min)[:2]
    assert sys.version_info[:2] <= (3, 13)  # the newest leg of the matrix
    low, high = re.search(r'"pin>=([\d.]+),<([\d.]+)"', PYPROJECT).groups()
    installed = _version(pin.__version__)
    assert _version(low) <= installed < _version(high), pin.__version__


def test_the_package_ships_py_typed_and_make_lint_type_checks_it():
    assert (ROOT / "src" / "regressor_ctrl" / "py.typed").is_file()
    assert "py.typed" in PYPROJECT
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    assert re.search(r"^lint:.*\n\t.*\$\(BIN\)/mypy", makefile, flags=re.M)


def test_top_level_namespace_holds_the_generic_api_and_moved_names_warn():
    for name in ("RobotModel", "AdaptiveController", "simulate", "rate_limited_gamma"):
        assert name in rc.__all__
    for name in ("DRAWING_PARAMETERS", "MIT_ARM_URDF", "PaperArmModel", "paper_parameters"):
        assert name not in rc.__all__
        with pytest.warns(DeprecationWarning, match=f"regressor_ctrl.models.mit_arm.{name}"):
            value = getattr(rc, name)
        from regressor_ctrl.models import mit_arm

        assert value is getattr(mit_arm, name)
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        rc.nothing  # noqa: B018
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from regressor_ctrl import AdaptiveController, RobotModel  # noqa: F401
