"""Input checks at the library's boundary (private helpers)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .exceptions import DtypeError, GainError, NonFiniteError, ShapeError

__all__ = ["as_gain_matrix", "as_real_array", "as_vector", "check_finite"]


def check_finite(name: str, x: np.ndarray) -> np.ndarray:
    """Raise :class:`NonFiniteError` if ``x`` holds NaN or inf; return ``x``."""
    if not np.all(np.isfinite(x)):
        raise NonFiniteError(name, np.flatnonzero(~np.isfinite(x)).tolist())
    return x


def as_real_array(name: str, x: Any, expected: tuple[int, ...]) -> np.ndarray:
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


def as_gain_matrix(name: str, gain: Any, size: int, *, allow_zero: bool = False) -> np.ndarray:
    """Return a gain as a symmetric positive-definite ``(size, size)`` matrix.

    A scalar means ``gain * I``, a vector a diagonal matrix, a matrix is taken as is.
    With ``allow_zero`` the matrix need only be positive semi-definite.

    Raises
    ------
    DtypeError, ShapeError
        Not real-valued, or wrong shape.
    GainError
        Non-finite entries, not symmetric, or not positive (semi-)definite.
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
    if not np.all(np.isfinite(arr)):
        raise GainError(name, arr, "must be finite (it holds NaN or inf)")
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(arr).max())):
        raise GainError(name, arr, "must be symmetric")
    eig_min = float(np.linalg.eigvalsh(arr).min()) if size else 1.0
    if eig_min < 0 or (eig_min == 0 and not allow_zero):
        need = "positive semi-definite" if allow_zero else "positive definite"
        raise GainError(name, arr, f"must be {need} (smallest eigenvalue {eig_min:.3g})")
    return arr
