"""Input checks at the library's boundary (private helpers)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Literal, overload

import numpy as np

from .exceptions import (
    MAX_LISTED,
    DtypeError,
    GainError,
    InvalidInputError,
    NonFiniteError,
    ShapeError,
    format_names,
    format_value,
)

__all__ = [
    "LIMIT_SENTINEL",
    "MAX_JOINTS",
    "MODEL_ATTRS",
    "MODEL_KIND",
    "as_box",
    "as_broadcast",
    "as_choice",
    "as_flag",
    "as_fraction",
    "as_gain_matrix",
    "as_gain_vector",
    "as_int",
    "as_mask",
    "as_names",
    "as_path",
    "as_positive_gain",
    "as_real_array",
    "as_scalar",
    "as_seed",
    "as_text",
    "as_vector",
    "bounded_limits",
    "check_callable",
    "check_finite",
    "check_model",
    "check_not_below",
    "check_time",
    "ndim_of",
    "reason_of",
]

#: Joint limits at or beyond this magnitude mean "no limit" (Pinocchio stores a missing
#: limit as +-inf or as the largest float).
LIMIT_SENTINEL = 1e10

_NDARRAY, _F64 = np.ndarray, np.dtype(np.float64)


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


def as_vector(
    name: str,
    x: Any,
    size: int,
    *,
    finite: bool = True,
    positive: bool = False,
    non_negative: bool = False,
) -> np.ndarray:
    """Return ``x`` as a float64 vector of shape ``(size,)`` (a scalar only if ``size == 1``).

    Sign rules as for :func:`as_scalar` (checked after the shape and finiteness).

    Raises
    ------
    DtypeError
        If ``x`` is not real-valued (bool, complex, string, object).
    ShapeError
        If ``x`` has another shape.
    NonFiniteError
        If ``finite`` and ``x`` holds NaN or inf.
    InvalidInputError
        An entry of the wrong sign (the message lists the values).
    """
    if positive or non_negative:
        arr = as_vector(name, x, size, finite=finite)
        return _check_sign(
            name, arr, positive=positive, non_negative=non_negative, finite=finite
        )
    if type(x) is _NDARRAY and x.dtype is _F64 and x.shape == (size,):
        # hot path (every control step): a float64 vector of the right shape comes back
        # as it is; the finiteness probe is the sum (NaN/inf propagate, and a finite
        # overflow falls through to the exact check)
        if not finite or math.isfinite(sum(x.tolist())):
            return x
        return check_finite(name, x)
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
        arr = np.diag(np.full(size, arr))  # (not arr * I: inf * 0 would be NaN)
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
    name: str, x: Any, *, positive: bool = False, non_negative: bool = False, unit: str = ""
) -> float:
    """Return ``x`` as a finite float (``> 0`` if ``positive``, ``>= 0`` if ``non_negative``).

    ``unit`` (e.g. ``"s"``, ``"rad/s"``) is named in the message.

    Raises
    ------
    InvalidInputError
        ``"<name> must be a [positive |non-negative ]finite number[ (<unit>)], got <x>"``:
        not a real number (bool, complex, string, array), NaN/inf, or of the wrong sign.
    """
    if type(x) is float and math.isfinite(x):  # the common case, without numpy
        if (positive and not x > 0) or (non_negative and not x >= 0):
            raise InvalidInputError(_scalar_message(name, x, positive, non_negative, unit))
        return x
    message = _scalar_message(name, x, positive, non_negative, unit)
    if isinstance(x, (bool, np.bool_, str, bytes)):
        raise InvalidInputError(message)
    try:
        if np.ndim(x) != 0:  # (a ragged list raises here)
            raise InvalidInputError(message)
        kind = np.asarray(x).dtype.kind
        val = float(x)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInputError(message) from None
    if kind not in "fiu" or not np.isfinite(val):
        raise InvalidInputError(message)
    if (positive and not val > 0) or (non_negative and not val >= 0):
        raise InvalidInputError(message)
    return val


def _scalar_message(name: str, x: Any, positive: bool, non_negative: bool, unit: str) -> str:
    rule = _sign_rule(positive, non_negative)
    return f"{name} must be a {rule}finite number{f' ({unit})' if unit else ''}, got {x!r}"


def as_fraction(name: str, x: Any, *, include_one: bool = False) -> float:
    """Return ``x`` as a float in ``(0, 1)`` (``(0, 1]`` with ``include_one``).

    Raises
    ------
    InvalidInputError
        ``"<name> must be a number in (0, 1), got <x>"``: not a real number (bool,
        string, array), NaN/inf, or outside the interval.
    """
    message = f"{name} must be a number in {'(0, 1]' if include_one else '(0, 1)'}, got {x!r}"
    try:
        val = as_scalar(name, x, positive=True)
    except InvalidInputError:
        raise InvalidInputError(message) from None
    if val > 1.0 or (val == 1.0 and not include_one):
        raise InvalidInputError(message)
    return val


def as_int(name: str, x: Any, *, minimum: int = 0, maximum: int | None = None) -> int:
    """Return ``x`` as an int ``>= minimum`` (a count, an index, a number of steps).

    Python and NumPy integers are accepted; booleans, floats (even ``2.0``) and strings
    are not. ``maximum`` (inclusive) bounds counts that size an allocation or a loop.

    Raises
    ------
    InvalidInputError
        ``"<name> must be a positive integer, got <x>"`` (``minimum=1``), ``"... a
        non-negative integer ..."`` (``minimum=0``), else ``"... an integer >= <minimum>
        ..."``; ``"... at most <maximum> ..."`` above ``maximum``.
    """
    is_int = isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))
    if is_int and x >= minimum:
        if maximum is not None and x > maximum:
            raise InvalidInputError(f"{name} must be at most {maximum}, got {x!r}")
        return int(x)
    rule = {0: "a non-negative integer", 1: "a positive integer"}.get(
        minimum, f"an integer >= {minimum}"
    )
    raise InvalidInputError(f"{name} must be {rule}, got {_short(x)}")


def _short(x: Any) -> str:
    text = repr(x)
    return text if len(text) <= 60 else text[:57] + "..."


@overload
def as_seed(name: str, x: Any, *, allow_none: Literal[False] = False) -> int: ...
@overload
def as_seed(name: str, x: Any, *, allow_none: bool) -> int | None: ...
def as_seed(name: str, x: Any, *, allow_none: bool = False) -> int | None:
    """Return a random seed: a non-negative integer (NumPy's ``default_rng`` rule).

    Raises
    ------
    InvalidInputError
        ``"<name> must be a non-negative integer (a random seed), got <x>"``: negative,
        a float (even ``1.0``), a boolean, a string, or ``None`` unless ``allow_none``.
    """
    if x is None and allow_none:
        return None
    is_int = isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))
    if is_int and x >= 0:
        return int(x)
    none = " or None" if allow_none else ""
    raise InvalidInputError(
        f"{name} must be a non-negative integer (a random seed){none}, got {_short(x)}"
    )


def as_flag(name: str, x: Any, *, strict: bool = False) -> bool:
    """Return a yes/no option as a bool (``True``/``False``, NumPy booleans, 0 or 1).

    ``strict``: booleans only, not 0 or 1 (a file format with a boolean type, TOML).

    Raises
    ------
    InvalidInputError
        Anything else (an array, a string, ``None``, 2.5): it is refused rather than read
        as true.
    """
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if not strict and isinstance(x, (int, np.integer)) and x in (0, 1):
        return bool(x)
    raise InvalidInputError(f"{name} must be True or False, got {_short(x)}")


def as_names(name: str, x: Any, what: str = "name") -> tuple[str, ...]:
    """Return a sequence of names (joints, links, columns) as a tuple of str.

    A single string is one name. ``None`` is refused (callers map their own ``None``
    default before calling).

    Raises
    ------
    InvalidInputError
        Not an iterable of strings (a number, a mapping, entries that are not str).
    """
    if isinstance(x, str):
        return (x,)
    hint = f"{name} must be a list of {what}s (strings), got {_short(x)}"
    if isinstance(x, (bytes, dict)) or x is None:
        raise InvalidInputError(hint)
    try:
        items = tuple(x)
    except (TypeError, ValueError):
        raise InvalidInputError(hint) from None
    if not all(isinstance(item, str) for item in items):
        raise InvalidInputError(hint)
    return items


def ndim_of(x: Any) -> int:
    """``np.ndim(x)``, or -1 for what is no array at all (a ragged list, an object).

    For dispatching on the kind of an argument before it is validated.
    """
    try:
        return int(np.ndim(x))
    except (TypeError, ValueError):
        return -1


def as_choice(name: str, x: Any, choices: Sequence[str]) -> str:
    """Return ``x`` if it is one of the strings ``choices``, else raise.

    Raises
    ------
    InvalidInputError
        ``"<name> must be one of 'a', 'b', got <x>"``.
    """
    if isinstance(x, str) and x in choices:
        return x
    allowed = ", ".join(repr(c) for c in choices)
    raise InvalidInputError(f"{name} must be one of {allowed}, got {_short(x)}")


def as_text(name: str, x: Any) -> str:
    """Return ``x`` if it is a non-empty string (a label, a name, a file name).

    Raises
    ------
    InvalidInputError
        ``"<name> must be a non-empty string, got <x>"``: not a str (bytes, a number,
        None), or ``""``.
    """
    if isinstance(x, str) and x:
        return x
    raise InvalidInputError(f"{name} must be a non-empty string, got {_short(x)}")


def reason_of(err: InvalidInputError, name: str) -> str:
    """Return the message of ``err`` (raised for the argument ``name``) without the name.

    For front ends that put their own label before the rule: a sweep spec's key path
    (``"sweep spec: runs[2].gamma0: must be ..."``), argparse's ``"argument --x: ..."``.
    The validators here begin their messages with ``"<name> "`` (``"gain <name> "``
    for gains, ``"time <name> "`` for times); any other message comes back whole.
    """
    text = str(err)
    for prefix in (f"{name}: ", f"{name} ", f"gain {name} ", f"time {name} "):
        if text.startswith(prefix):
            return text[len(prefix) :]
    return text


def check_callable(name: str, x: Any, how: str) -> Any:
    """Return ``x`` if it is callable, else raise (``how``: the call it must support).

    Raises
    ------
    InvalidInputError
        ``"<name> must be callable as <how>, got <type>"``.
    """
    if not callable(x):
        raise InvalidInputError(f"{name} must be callable as {how}, got {type(x).__name__}")
    return x


def as_path(name: str, x: Any) -> str:
    """Return a file-system path (str or os.PathLike) as a non-empty str.

    Raises
    ------
    InvalidInputError
        Not a str/PathLike (numbers, bytes, None), empty, or holding a NUL character.
    """
    import os

    if not isinstance(x, (str, os.PathLike)):
        raise InvalidInputError(
            f"{name} must be a path (str or pathlib.Path), got {_short(x)}"
        )
    path = os.fspath(x)
    if not isinstance(path, str) or not path or "\0" in path:
        raise InvalidInputError(f"{name} must be a non-empty path, got {_short(x)}")
    return path


#: Most degrees of freedom a number of joints given as an integer may state (``nv=``):
#: far beyond any robot, it stops a mistyped count from sizing huge arrays.
MAX_JOINTS = 10_000

#: What the parameterisations need of a model (regressor_ctrl.protocol.DynamicsModel).
MODEL_ATTRS = ("nv", "n_params", "parameter_names", "regressor")
MODEL_KIND = "a robot model (RobotModel, ClosedChainModel or any DynamicsModel)"


def check_model(name: str, x: Any, attrs: Sequence[str], what: str) -> Any:
    """Return ``x`` if it has every attribute in ``attrs``, else raise.

    ``what`` says what the argument must be (e.g. "a RobotModel or ClosedChainModel").

    Raises
    ------
    InvalidInputError
        ``"<name> must be <what>; got <type> (no attribute <attr>)"``.
    """
    for attr in attrs:
        if not hasattr(x, attr):
            raise InvalidInputError(
                f"{name} must be {what}; got {type(x).__name__} (no attribute {attr!r})"
            )
    return x


def check_time(t: Any, name: str = "t", *, unbounded: bool = False) -> float:
    """Return a time ``t`` (s) as a finite float (cheap: called at every step).

    With ``unbounded``, ``-inf`` and ``inf`` are accepted too (a window without a start
    or an end); NaN never is.

    Raises
    ------
    InvalidInputError
        ``t`` is not a real number.
    NonFiniteError
        ``t`` is NaN, or inf without ``unbounded``.
    """
    if type(t) is float:  # the common case
        tf = t
    else:
        try:
            arr = np.asarray(t)  # (a ragged list raises here)
            if arr.ndim != 0 or arr.dtype.kind not in "fiu":  # no bool, complex, str
                raise TypeError
            tf = float(arr)
        except (TypeError, ValueError, OverflowError):
            note = " (-inf/inf for no bound)" if unbounded else ""
            raise InvalidInputError(
                f"time {name} must be a real number of seconds{note}, got {_short(t)}"
            ) from None
    if not math.isfinite(tf) and not (unbounded and tf == tf):
        rule = (
            "a number of seconds (-inf/inf for no bound)"
            if unbounded
            else ("a finite number of seconds")
        )
        raise NonFiniteError(name, [0], message=f"time {name} must be {rule}, got {t!r}")
    return tf


def as_broadcast(
    name: str,
    x: Any,
    size: int | tuple[int, ...] | None,
    *,
    positive: bool = False,
    non_negative: bool = False,
    above: float | None = None,
    finite: bool = True,
    min_size: int = 0,
    note: str = "",
    hint: str = "give a scalar or one value each",
) -> np.ndarray:
    """Return a scalar or an array broadcast to shape ``(size,)`` (or ``size``), float64.

    A scalar (or a single-entry vector) is repeated ``size`` times (one value per joint,
    per coordinate, per parameter ...); with ``size=None`` any 1-D length from
    ``min_size`` on is accepted (a scalar gives shape ``(1,)``); with a shape tuple,
    anything that broadcasts to it by NumPy's rules (e.g. a ``(K,)`` row for a
    ``(dim, K)`` matrix). Sign rules as for :func:`as_scalar`; ``above``: every entry
    ``> above`` (e.g. ``-1`` for a relative error ``g`` with ``1 + g > 0``);
    ``finite=False`` accepts ``-inf``/``inf`` (not NaN), e.g. for "no limit". ``note``
    is named in the value message (a unit, or what inf means), ``hint`` in the shape
    message.

    Raises
    ------
    DtypeError, ShapeError
        Not real-valued, or neither a scalar nor a vector of ``size`` entries (of at
        least ``min_size`` with ``size=None``).
    InvalidInputError
        NaN (or inf with ``finite``) or an entry of the wrong sign (the message lists the
        values).
    """
    expected: tuple[Any, ...] = (
        ("n",) if size is None else (size,) if isinstance(size, int) else tuple(size)
    )
    arr = as_real_array(name, x, expected)
    if size is None:
        if arr.ndim == 0:
            arr = arr.reshape(1)
        if arr.ndim != 1:
            raise ShapeError(name, expected, arr.shape, hint=hint)
        if arr.size < min_size:
            raise ShapeError(
                name, expected, arr.shape,
                hint=f"give at least {min_size} value{'s' if min_size > 1 else ''}",
            )  # fmt: skip
        arr = arr.copy()
    else:
        try:
            arr = np.broadcast_to(arr, expected).copy()
        except ValueError:
            raise ShapeError(name, expected, arr.shape, hint=hint) from None
    bad = ~np.isfinite(arr) if finite else np.isnan(arr)
    if np.any(bad) or positive or non_negative or above is not None:
        return _check_sign(
            name,
            arr,
            positive=positive,
            non_negative=non_negative,
            above=above,
            finite=finite,
            note=note,
        )
    return arr


def _check_sign(
    name: str,
    arr: np.ndarray,
    *,
    positive: bool,
    non_negative: bool,
    finite: bool,
    above: float | None = None,
    note: str = "",
) -> np.ndarray:
    """Return ``arr`` if it has no NaN (nor inf if ``finite``) and the sign asked, else raise.

    ``positive``: every entry ``> 0``; else ``non_negative``: ``>= 0``; and with
    ``above``, every entry ``> above``.
    """
    bad = ~np.isfinite(arr) if finite else np.isnan(arr)
    if positive:
        bad |= ~(arr > 0)
    elif non_negative:
        bad |= ~(arr >= 0)
    if above is not None:
        bad |= ~(arr > above)
    if np.any(bad):
        rule = _sign_rule(positive, non_negative)
        bound = f" > {above:g}" if above is not None else ""
        numbers = (
            f"{rule}{'finite ' if finite else ''}numbers{bound}{f' ({note})' if note else ''}"
        )
        got = arr.tolist() if arr.size <= MAX_LISTED else format_value(arr)
        raise InvalidInputError(f"{name} must be {numbers}, got {got}")
    return arr


def as_box(name: str, bounds: Any, size: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Return a box ``(lower, upper)`` as two float64 vectors of shape ``(size,)``.

    Each side is a scalar or one value per entry (:func:`as_broadcast`; ``-inf``/``inf``
    for an unbounded entry, NaN refused); with ``size=None`` both sides must have the
    same length. ``lower <= upper`` entry by entry.

    Raises
    ------
    InvalidInputError
        Not a pair, NaN, sides of different lengths, or ``lower > upper`` (the message
        names the entries).
    DtypeError, ShapeError
        A side not real-valued, or of the wrong shape.
    """
    try:
        lower, upper = bounds
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a pair (lower, upper)") from None
    note = "-inf/inf for no bound"
    lo = as_broadcast(f"{name}[0]", lower, size, finite=False, note=note)
    hi = as_broadcast(f"{name}[1]", upper, size, finite=False, note=note)
    if lo.shape != hi.shape:
        raise ShapeError(f"{name}[1]", lo.shape, hi.shape, hint="one upper per lower bound")
    crossed = np.flatnonzero(lo > hi)
    if crossed.size:
        raise InvalidInputError(
            f"{name}: lower must be <= upper, got lower > upper at index "
            f"[{format_names(crossed.tolist())}] ({format_value(lo[crossed])} > "
            f"{format_value(hi[crossed])})"
        )
    return lo, hi


def as_mask(name: str, x: Any, size: int) -> np.ndarray:
    """Return a boolean scalar or vector as a bool vector of shape ``(size,)``.

    A scalar is repeated ``size`` times (a single-entry vector is not a scalar here).
    Booleans, and integers or floats equal to 0 or 1, are accepted; other values are
    refused rather than read as true.

    Raises
    ------
    ShapeError
        Neither a scalar nor a vector of ``size`` entries.
    InvalidInputError
        An entry that is not a boolean (nor 0 or 1).
    """
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as exc:
        raise ShapeError(name, (size,), (), hint=f"not an array ({exc})") from None
    if arr.dtype.kind != "b":
        if arr.dtype.kind not in "fiu" or not np.all((arr == 0) | (arr == 1)):
            raise InvalidInputError(
                f"{name} must be booleans (True/False, or 0/1), got {format_value(x)}"
            )
        arr = arr != 0
    if arr.ndim == 0:
        return np.full(size, bool(arr))
    if arr.shape != (size,):
        raise ShapeError(name, (size,), arr.shape, hint="give a scalar or one value each")
    return arr.copy()


def check_not_below(
    name: str, x: np.ndarray, lower: np.ndarray, lower_name: str
) -> np.ndarray:
    """Raise unless ``x[i] >= lower[i]`` for every entry (two ``(n,)`` arrays); return ``x``.

    For per-joint settings bounded by another setting (e.g. a break-away torque that must
    reach the Coulomb level); the message names the joints (0-based) and both values.

    Raises
    ------
    InvalidInputError
        ``"<name> must be >= <lower_name> on every joint; joint i: <x_i> < <lower_i>"``.
    """
    bad = np.flatnonzero(~(x >= lower))
    if bad.size:
        pairs = "; ".join(f"joint {i}: {x[i]:g} < {lower[i]:g}" for i in bad[:8])
        raise InvalidInputError(
            f"{name} must be >= {lower_name} on every joint ({pairs}): raise {name} or "
            f"lower {lower_name}"
        )
    return x


def as_positive_gain(name: str, x: Any) -> float:
    """Return a scalar gain as a positive finite float, else :class:`GainError`."""
    if ndim_of(x) != 0:
        raise GainError(name, x, "must be a positive scalar")
    try:
        return as_scalar(name, x, positive=True)
    except InvalidInputError:
        raise GainError(name, x, "must be a positive finite scalar") from None


def as_gain_vector(name: str, gain: Any, size: int) -> np.ndarray:
    """Return a scalar or ``(size,)`` gain as a vector of positive finite floats.

    One gain per joint, per block, ...: a scalar is repeated ``size`` times.

    Raises
    ------
    GainError
        ``"gain <name> must be a positive scalar or <size> positive values"``: another
        shape, a non-real dtype, NaN/inf, or an entry ``<= 0``; ``.value`` holds the gain.
    """
    try:
        arr = as_real_array(name, gain, (size,))
    except ShapeError:
        arr = None
    if arr is not None and arr.ndim == 0:
        arr = np.full(size, float(arr))
    if arr is None or arr.shape != (size,) or not np.all(np.isfinite(arr) & (arr > 0)):
        raise GainError(name, gain, f"must be a positive scalar or {size} positive values")
    return arr.copy()


def _row_labels(labels: Sequence[str] | None, size: int) -> list[str]:
    """``labels`` as strings (when there is one per row), else ``"index i"``."""
    if labels is not None and len(labels) == size:
        return [str(label) for label in labels]
    return [f"index {i}" for i in range(size)]
