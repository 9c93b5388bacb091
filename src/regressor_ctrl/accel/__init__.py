"""The optional compiled regressor kernel: the same numbers, one Python call.

:meth:`RobotModel.regressor <regressor_ctrl.dynamics.RobotModel.regressor>` on a tree of
1-DoF joints is two Pinocchio calls glued by NumPy, and the glue (four vector operations,
the type, shape and NaN/inf checks, one matrix subtraction) costs about as much as a
third Pinocchio call. ``kernel.cpp`` does the same arithmetic in C++ in one call, with
the checks, and returns the same numbers bit for bit (``tests/test_accel.py``); see
``docs/accel.md`` for the measurements.

It is compiled on request, never at import::

    python -m regressor_ctrl.accel build     # about a minute; needs a C++ compiler
    python -m regressor_ctrl.accel status

against the installed Pinocchio (see :mod:`.build` for what it needs), into a cache
keyed by the Pinocchio, NumPy and Python versions. Once built, every
:class:`~regressor_ctrl.dynamics.RobotModel` created afterwards uses it. Without it the
library runs the pure-Python path: the core needs only Pinocchio and NumPy.

``REGRESSOR_CTRL_ACCEL`` selects the policy: ``auto`` (default: use the kernel when it
is built), ``off`` (never), ``require`` (raise
:class:`~regressor_ctrl.exceptions.AccelUnavailableError` when it is not built).
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Protocol

import numpy as np

from ..exceptions import AccelBuildError, AccelUnavailableError, InvalidInputError

__all__ = [
    "ENV_VAR",
    "AccelStatus",
    "AdaptiveStep",
    "SlotineLiKernel",
    "adaptive_step",
    "build",
    "disabled",
    "policy",
    "slotine_li_kernel",
    "status",
]

#: Environment variable of the policy: ``auto`` (default), ``off`` or ``require``.
ENV_VAR = "REGRESSOR_CTRL_ACCEL"
_POLICIES = ("auto", "off", "require")


class SlotineLiKernel(Protocol):
    """The compiled kernel of one model (``kernel.cpp``)."""

    nq: int
    nv: int
    model: object
    model_no_gravity: object

    def regressor(self, q: object, v: object, vr: object, ar: object) -> np.ndarray | None:
        """``Y`` (a new ``(nv, 10 N)`` array), or None for inputs it does not take."""
        ...


class AdaptiveStep(Protocol):
    """The compiled step of one :class:`~regressor_ctrl.control.AdaptiveController`."""

    n_coordinates: int

    def step(
        self,
        q: object,
        v: object,
        q_d: object,
        v_d: object,
        a_d: object,
        a_hat: np.ndarray,
        rate: np.ndarray,
        frozen: np.ndarray | None,
        dead_zone: float,
        dt: float,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool] | None:
        """``(tau, s, Y, a_hat, rate, adapting)``, or None for inputs it does not take."""
        ...


@dataclass(frozen=True)
class AccelStatus:
    """Where the compiled kernel stands in this process.

    Attributes
    ----------
    policy : str
        ``auto``, ``off`` or ``require`` (:data:`ENV_VAR`, or :func:`disabled`).
    available : bool
        Whether new models use the kernel.
    path : pathlib.Path or None
        The kernel's file for the installed Pinocchio/NumPy/Python (it may not exist).
    reason : str
        Why it is not available ("" when it is).
    """

    policy: str
    available: bool
    path: Path | None
    reason: str

    def __post_init__(self) -> None:
        if self.policy not in _POLICIES:
            raise ValueError(f"policy must be one of {_POLICIES}, got {self.policy!r}")
        if self.available == bool(self.reason):
            raise ValueError("an available kernel has no reason, an unavailable one has one")


_state: dict[str, object] = {"module": None, "reason": "", "loaded": False, "override": None}


def policy() -> str:
    """Return the policy in force: ``off`` inside :func:`disabled`, else :data:`ENV_VAR`'s.

    Raises
    ------
    InvalidInputError
        The variable holds something else than ``auto``, ``off`` or ``require``.
    """
    override = _state["override"]
    if isinstance(override, str):
        return override
    value = os.environ.get(ENV_VAR, "auto").strip().lower() or "auto"
    if value not in _POLICIES:
        raise InvalidInputError(
            f"{ENV_VAR} must be one of {', '.join(_POLICIES)}, got {value!r}"
        )
    return value


def _load() -> ModuleType | None:
    """Import the built kernel once per process (None, with the reason, if it is not)."""
    if _state["loaded"]:
        return _state["module"]  # type: ignore[return-value]
    _state["loaded"] = True
    try:
        import pinocchio as pin

        from .build import MODULE_NAME, kernel_path

        path = kernel_path()
        if not path.is_file():
            _state["reason"] = f"not built for this Pinocchio {pin.__version__} ({path})"
            return None
        spec = importlib.util.spec_from_file_location(MODULE_NAME, path)
        if spec is None or spec.loader is None:
            _state["reason"] = f"{path} is not an extension module"
            return None
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    except (OSError, ImportError, AccelBuildError) as err:
        _state["reason"] = f"cannot load it: {err}"
        return None
    if pin.__version__ != module.PINOCCHIO_VERSION:  # the key holds it: a second guard
        _state["reason"] = (
            f"built for Pinocchio {module.PINOCCHIO_VERSION}, running {pin.__version__}"
        )
        return None
    _state["module"] = module
    return module


def slotine_li_kernel(model: object, model_no_gravity: object) -> SlotineLiKernel | None:
    """Return the compiled kernel for a Pinocchio model and its zero-gravity copy, or None.

    None under policy ``off``, or when the kernel is not built (policy ``auto``).

    Raises
    ------
    AccelUnavailableError
        Policy ``require`` and no kernel.
    """
    mode = policy()
    if mode == "off":
        return None
    module = _load()
    if module is None:
        if mode == "require":
            raise AccelUnavailableError(str(_state["reason"]))
        return None
    kernel: SlotineLiKernel = module.SlotineLiKernel(model, model_no_gravity)
    return kernel


def adaptive_step(
    kernel: SlotineLiKernel,
    *,
    lambda_diag: np.ndarray | None,
    lambda_full: np.ndarray | None,
    kd_diag: np.ndarray | None,
    kd_full: np.ndarray | None,
    lam: float,
    columns: np.ndarray | None,
    block: np.ndarray | None,
    offset: np.ndarray | None,
    Gamma: np.ndarray,
    discrete: bool,
) -> AdaptiveStep | None:
    """Return the compiled step of an adaptive controller on ``kernel``'s model, or None.

    Parameters
    ----------
    kernel : SlotineLiKernel
        The model's kernel (:attr:`RobotModel.compiled_kernel`).
    lambda_diag, lambda_full : numpy.ndarray or None
        ``Lambda`` as its diagonal ``(nv,)`` or as a matrix ``(nv, nv)`` (the other None).
    kd_diag, kd_full : numpy.ndarray or None
        ``K_D`` likewise; both None for Remark 3 (``K_D = lam H_hat``).
    lam : float
        Remark 3's scalar (1/s); 0 for the joint law.
    columns : numpy.ndarray or None
        Indices of the full regressor's adapted columns (None: all ``p``).
    block : numpy.ndarray or None
        ``S``'s non-zero rows, shape ``(len(columns), m)`` (None: a plain selection).
    offset : numpy.ndarray or None
        Known parameters ``pi_0`` (shape ``(p,)``) whose torque ``Y_full pi_0`` is added.
    Gamma : numpy.ndarray, shape (m, m)
        Adaptation gain (diagonal: the rate is ``-Gamma_ii (Y^T s)_i``, bit for bit).
    discrete : bool
        Explicit Euler (the paper's one-sample lag), else the trapezoid.
    """
    module = _load()
    if module is None or policy() == "off":
        return None
    G = np.asarray(Gamma, dtype=np.float64)
    diagonal = not np.count_nonzero(G - np.diag(np.diag(G)))
    step: AdaptiveStep = module.AdaptiveStep(
        kernel.model,
        kernel.model_no_gravity,
        lambda_diag,
        lambda_full,
        kd_diag,
        kd_full,
        float(lam),
        None if columns is None else [int(c) for c in columns],
        block,
        offset,
        -np.diag(G) if diagonal else None,
        None if diagonal else G,
        bool(discrete),
    )
    return step


def status() -> AccelStatus:
    """Whether models created now use the compiled kernel, and why not."""
    from .build import kernel_path

    mode = policy()
    try:
        path: Path | None = kernel_path()
    except AccelBuildError as err:
        path = None
        _state["reason"] = str(err)
    if mode == "off":
        return AccelStatus(mode, False, path, f"{ENV_VAR}=off")
    module = _load()
    return AccelStatus(mode, module is not None, path, "" if module else str(_state["reason"]))


def build(*, force: bool = False, verbose: bool = False) -> Path:
    """Compile the kernel for the installed Pinocchio (if not built) and return its path.

    Models created afterwards in this process use it (unless the policy is ``off``).

    Raises
    ------
    AccelBuildError
        A missing compiler or header, or a failed compile; the message says what to do.
    """
    from .build import build_kernel

    path = build_kernel(force=force, verbose=verbose)
    if not _state["module"]:
        _state["loaded"] = False  # look again: the file is there now
    return path


@contextlib.contextmanager
def disabled() -> Iterator[None]:
    """Within the block, new models and controllers use the Python paths (policy ``off``).

    A controller created in the block on a model that has the kernel keeps the Python
    step (its regressor calls still run the model's kernel: the same numbers).
    """
    previous = _state["override"]
    _state["override"] = "off"
    try:
        yield
    finally:
        _state["override"] = previous
