"""Input checks at the library's boundary (private helpers)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .exceptions import DtypeError, GainError, InvalidInputError, NonFiniteError, ShapeError

__all__ = [
    "LIMIT_SENTINEL",
    "as_broadcast",
    "as_gain_matrix",
    "as_positive_gain",
    "as_real_array",
    "as_scalar",
    "as_vector",
    "bounded_limits",
    "check_finite",
]

#: Joint limits at or beyond this magnitude mean "no limit" (Pinocchio stores a missing
#: limit as +-inf or as the largest float).
LIMIT_SENTINEL = 1e10


def bounded_limits(lower: Any, upper: Any) -> np.ndarray:
    """Return the mask of coordinates with usable limits (the package's one limit test).

    True where both limits are finite, below :data:`LIMIT_SENTINEL` in magnitude, and
    ``lower < upper``; same shape as the inputs.
    """
    lo, hi = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
    return (np.abs(lo) < LIMIT_SENTINEL) & (np.abs(hi) < LIMIT_SENTINEL) & (lo < hi)


def check_finite(name: str, x: np.ndarray) -> np.ndarray:
    """Raise :class:`NonFiniteError` if ``x`` holds NaN or inf; return ``x``."""
    if not np.all(np.isfinite(x)):
        raise NonFiniteError(name, np.flatnonzero(~np.isfinite(x)).tolist())
    return x


def as_real_array(name: str, x: Any, expected: tuple[Any, ...]) -> np.ndarray:
    """Return ``x`` as a float64 array; only real (float or integer) data is accepted.

    Booleans, complex numbers, strings and objects are refused rather than cast: a complex
    velocity would silently lose its imaginary part, a boolean become 0/1.

    Raises
    ------
    DtypeError
        Non-real dtype.
    ShapeError
        Ragged nested sequences (no array shape at all).
    """
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as exc:
        raise ShapeError(name, expected, (), hint=f"not an array ({exc})") from None
    if arr.dtype.kind not in "fiu":
        raise DtypeError(name, arr.dtype, expected)
    return arr.astype(np.float64, copy=False)


def as_vector(name: str, x: Any, size: int, *, finite: bool = True) -> np.ndarray:
    """Return ``x`` as a float64 vector of shape ``(size,)``.

    Raises
    ------
    DtypeError
        If ``x`` is not real-valued (bool, complex, string, object).
    ShapeError
        If ``x`` has another shape.
    NonFiniteError
        If ``finite`` and ``x`` holds NaN or inf.
    """
    arr = as_real_array(name, x, (size,))
    if arr.ndim == 0 and size == 1:
        arr = arr.reshape(1)
    if arr.shape != (size,):
        raise ShapeError(name, (size,), arr.shape)
    return check_finite(name, arr) if finite else arr


def as_gain_matrix(
    name: str,
    gain: Any,
    size: int,
    *,
    allow_zero: bool = False,
    labels: Sequence[str] | None = None,
) -> np.ndarray:
    """Return a gain as a symmetric positive-definite ``(size, size)`` matrix.

    A scalar means ``gain * I``, a vector a diagonal matrix, a matrix is taken as is.
    With ``allow_zero`` the matrix need only be positive semi-definite. ``labels`` (one
    per row, e.g. the joint names) name the rows a :class:`GainError` is about; without
    them the message gives 0-based indices.

    Raises
    ------
    DtypeError, ShapeError
        Not real-valued, or wrong shape.
    GainError
        Non-finite entries, not symmetric, or not positive (semi-)definite; the one-line
        message names the rows concerned and the failing value, ``.value`` holds the
        matrix.
    """
    arr = as_real_array(name, gain, (size, size))
    if arr.ndim == 0:
        arr = arr * np.eye(size)
    elif arr.ndim == 1:
        if arr.shape != (size,):
            raise ShapeError(name, (size,), arr.shape, hint="a gain vector is a diagonal")
        arr = np.diag(arr)
    elif arr.shape != (size, size):
        raise ShapeError(name, (size, size), arr.shape)
    rows = _row_labels(labels, size)
    if not np.all(np.isfinite(arr)):
        bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
        raise GainError(
            name, arr, "must be finite (it holds NaN or inf)", concerned=[rows[i] for i in bad]
        )
    scale = max(1.0, float(np.abs(arr).max(initial=0.0)))
    asym = np.abs(arr - arr.T)
    if not np.all(asym <= 1e-12 * (scale + np.abs(arr.T))):
        i, j = np.unravel_index(int(np.argmax(asym)), asym.shape)
        raise GainError(
            name,
            arr,
            f"must be symmetric ({name}[{i}, {j}] = {arr[i, j]:.4g} but "
            f"{name}[{j}, {i}] = {arr[j, i]:.4g})",
            concerned=[rows[i], rows[j]],
        )
    if not size:
        return arr
    eigvals, eigvecs = np.linalg.eigh(arr)
    eig_min = float(eigvals[0])
    if eig_min < 0 or (eig_min == 0 and not allow_zero):
        need = "positive semi-definite" if allow_zero else "positive definite"
        failing = eigvals <= 0.0 if not allow_zero else eigvals < 0.0
        weight = np.abs(eigvecs[:, failing]).max(axis=1)
        where = np.flatnonzero(weight >= 0.3 * weight.max())
        concerned = [rows[i] for i in where]
        diag = np.diag(arr)
        if np.array_equal(arr, np.diag(diag)):  # a diagonal gain: show the bad entries
            concerned = [f"{rows[i]} ({diag[i]:.4g})" for i in where]
        detail = f"smallest eigenvalue {eig_min:.3g}"
        raise GainError(name, arr, f"must be {need} ({detail})", concerned=concerned)
    return arr


def _sign_rule(positive: bool, non_negative: bool) -> str:
    return "positive " if positive else "non-negative " if non_negative else ""


def as_scalar(
    name: str, x: Any, *, positive: bool = False, non_negative: bool = False
) -> float:
    """Return ``x`` as a finite float (``> 0`` if ``positive``, ``>= 0`` if ``non_negative``).

    Raises
    ------
    InvalidInputError
        ``"<name> must be a [positive |non-negative ]finite number, got <x>"``: not a
        real number (bool, complex, string, array), NaN/inf, or of the wrong sign.
    """
    rule = _sign_rule(positive, non_negative)
    message = f"{name} must be a {rule}finite number, got {x!r}"
    if isinstance(x, (bool, np.bool_)) or np.ndim(x) != 0:
        raise InvalidInputError(message)
    try:
        kind = np.asarray(x).dtype.kind
        val = float(x)
    except (TypeError, ValueError):
        raise InvalidInputError(message) from None
    if kind not in "fiu" or not np.isfinite(val):
        raise InvalidInputError(message)
    if (positive and not val > 0) or (non_negative and not val >= 0):
        raise InvalidInputError(message)
    return val


def as_broadcast(
    name: str,
    x: Any,
    size: int | None,
    *,
    positive: bool = False,
    non_negative: bool = False,
) -> np.ndarray:
    """Return a scalar or a vector as a finite float64 vector of shape ``(size,)``.

    A scalar (or a single-entry vector) is repeated ``size`` times (one value per joint,
    per coordinate, ...); with
    ``size=None`` any 1-D length is accepted (a scalar gives shape ``(1,)``). Sign rules as
    for :func:`as_scalar`.

    Raises
    ------
    DtypeError, ShapeError
        Not real-valued, or neither a scalar nor a vector of ``size`` entries.
    InvalidInputError
        NaN/inf or an entry of the wrong sign (the message lists the values).
    """
    expected: tuple[Any, ...] = ("n",) if size is None else (size,)
    arr = as_real_array(name, x, expected)
    if arr.ndim == 0 or (size is not None and arr.shape == (1,)):
        arr = np.full(1 if size is None else size, float(arr.reshape(-1)[0]))
    elif arr.ndim != 1 or (size is not None and arr.shape != (size,)):
        raise ShapeError(name, expected, arr.shape, hint="give a scalar or one value each")
    else:
        arr = arr.copy()
    bad = ~np.isfinite(arr)
    if positive:
        bad |= ~(arr > 0)
    elif non_negative:
        bad |= ~(arr >= 0)
    if np.any(bad):
        rule = _sign_rule(positive, non_negative)
        raise InvalidInputError(f"{name} must be {rule}finite numbers, got {arr.tolist()}")
    return arr


def as_positive_gain(name: str, x: Any) -> float:
    """Return a scalar gain as a positive finite float, else :class:`GainError`."""
    if np.ndim(x) != 0:
        raise GainError(name, x, "must be a positive scalar")
    try:
        return as_scalar(name, x, positive=True)
    except InvalidInputError:
        raise GainError(name, x, "must be a positive finite scalar") from None


def _row_labels(labels: Sequence[str] | None, size: int) -> list[str]:
    """``labels`` as strings (when there is one per row), else ``"index i"``."""
    if labels is not None and len(labels) == size:
        return [str(label) for label in labels]
    return [f"index {i}" for i in range(size)]
