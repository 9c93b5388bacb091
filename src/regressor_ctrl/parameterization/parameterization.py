"""The affine map from adapted coordinates to a model's full parameter vector.

An adaptive controller estimates a vector ``a`` (shape ``(m,)``) rather than the model's
full parameter vector ``pi`` (shape ``(p,)``): only the payload, or only the identifiable
(base) combinations. A :class:`Parameterization` fixes that choice as the affine map

    pi = pi_known + S a                                   (S: (p, m), pi_known: (p,))

so that the model's regressor becomes ``Y_a = Y S`` and

    Y(q, v, vr, ar) @ (pi_known + S a) == H(q) ar + C(q, v) vr + g(q)

for the robot it stands for. The controller's adaptive law then runs on ``Y_a`` and ``a``
(the known part ``Y @ pi_known`` is a feed-forward torque).

``coordinates_of(pi)`` is the inverse direction, ``a = P (pi - pi_known)`` with ``P S = 1``:
the true value of ``a`` for a plant whose full parameter vector is ``pi`` (what a
simulation compares ``a_hat`` against). Without an explicit ``coordinate_map``, ``P`` is
``pinv(S)``, which is the true ``a`` only when ``d = pi - pi_known`` lies in the range of
``S``; otherwise (a lumped parameterisation such as a textbook arm's
``a1 = I1 + m1 lc1^2 + m2 l1^2 + ...``, whose ``S`` only satisfies ``Y S = Y_book``) it is a
least-squares fit, so :meth:`Parameterization.coordinates_of` refuses it with
:class:`~regressor_ctrl.exceptions.CoordinateMapError` when the residual
``|d - S pinv(S) d|_inf`` exceeds :data:`RANGE_TOL` times ``max(|pi|_inf, |pi_known|_inf)``.
The right map for such an ``S`` goes through the base parameters (see
:func:`regressor_ctrl.parameterization.coordinate_map_from_base`): with ``beta = P_b pi``
(``Y pi = Y S_b beta`` for every state), ``Y S a = Y d`` for every state iff
``P_b S a = P_b d``, so ``P = pinv(P_b S) P_b``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import (
    MODEL_ATTRS,
    MODEL_KIND,
    as_names,
    as_real_array,
    as_vector,
    check_finite,
    check_model,
)
from ..exceptions import CoordinateMapError, InvalidInputError, ShapeError

__all__ = ["RANGE_TOL", "Parameterization"]

#: Relative tolerance of the range test of :meth:`Parameterization.coordinates_of` without
#: an explicit ``coordinate_map``: ``|d - S pinv(S) d|_inf <= RANGE_TOL * max(|pi|_inf,
#: |pi_known|_inf)`` with ``d = pi - pi_known`` (round-off of the pseudo-inverse of an
#: exact ``S`` is ~1e-15 relative; a lumped parameterisation leaves whole masses or
#: inertias, ~1e-1 relative).
RANGE_TOL = 1e-9

# P S must equal the identity to this accuracy (relative to |P| |S|): both come from exact
# constructions (selections, SE3 transforms and their inverses, triangular solves).
_LEFT_INVERSE_TOL = 1e-9


def _frozen_copy(x: np.ndarray) -> np.ndarray:
    y = np.array(x, dtype=np.float64, copy=True)
    y.setflags(write=False)
    return y


@dataclass(frozen=True, eq=False)
class Parameterization:
    """Adapted coordinates ``a`` of a model's parameters: ``pi = pi_known + S a``.

    Parameters
    ----------
    model : DynamicsModel
        The model whose regressor is used (``model.regressor(q, v, vr, ar)`` of shape
        ``(nv, p)``).
    selection : numpy.ndarray, shape (p, m)
        ``S``: full column rank. Most often a column selection (a subset of the identity's
        columns), in which case :meth:`regressor` only slices.
    offset : numpy.ndarray, shape (p,)
        ``pi_known``: the part of the parameters that is known and not adapted (SI).
    names : list[str]
        One readable name per adapted coordinate (length ``m``), unique.
    coordinate_map : numpy.ndarray, shape (m, p), optional
        ``P`` with ``P S = 1``, used by :meth:`coordinates_of`; default the pseudo-inverse
        of ``S``, then :meth:`coordinates_of` checks that ``pi - pi_known`` is in the range
        of ``S`` (see the module docstring).
    kind : str
        "all", "base", "payload" or "custom" (informative).

    Notes
    -----
    Instances are immutable (arrays are read-only copies) and validated on construction
    by :meth:`check`.
    """

    model: Any
    selection: np.ndarray
    offset: np.ndarray
    names: list[str]
    coordinate_map: np.ndarray | None = None
    kind: str = "custom"
    _rows: np.ndarray | slice = field(init=False, repr=False)
    _block: np.ndarray | None = field(init=False, repr=False)
    _identity: bool = field(init=False, repr=False)
    _check_range: bool = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_model("model", self.model, MODEL_ATTRS, MODEL_KIND)
        S = as_real_array("selection", self.selection, ("p", "m"))
        if S.ndim != 2:
            raise ShapeError("selection", ("p", "m"), S.shape, hint="S must be a matrix")
        object.__setattr__(self, "selection", _frozen_copy(S))
        offset = as_real_array("offset", self.offset, ("p",))
        object.__setattr__(self, "offset", _frozen_copy(offset))
        object.__setattr__(
            self, "names", list(as_names("names", self.names, "parameter name"))
        )
        P = self.coordinate_map
        object.__setattr__(self, "_check_range", P is None)
        if P is None:
            check_finite("selection", S)
            P = np.linalg.pinv(S) if S.size else np.zeros((S.shape[1], S.shape[0]))
        P = as_real_array("coordinate_map", P, ("m", "p"))
        object.__setattr__(self, "coordinate_map", _frozen_copy(P))
        self.check()
        # Hot-path layout: only the rows of S that are non-zero matter.
        nonzero = np.flatnonzero(np.any(S != 0.0, axis=1))
        block = S[nonzero]
        p, m = S.shape
        is_selection = block.shape == (m, m) and np.array_equal(block, np.eye(m))
        rows: np.ndarray | slice = nonzero
        if nonzero.size and np.array_equal(nonzero, np.arange(nonzero[0], nonzero[-1] + 1)):
            rows = slice(int(nonzero[0]), int(nonzero[-1]) + 1)  # a view, no gather
        object.__setattr__(self, "_rows", rows)
        object.__setattr__(self, "_block", None if is_selection else _frozen_copy(block))
        object.__setattr__(self, "_identity", is_selection and m == p)

    # ----------------------------------------------------------------------------------
    @property
    def S(self) -> np.ndarray:
        """``S``, shape (p, m) (alias of :attr:`selection`)."""
        return self.selection

    @property
    def pi_known(self) -> np.ndarray:
        """``pi_known``, shape (p,) (alias of :attr:`offset`)."""
        return self.offset

    @property
    def n_coordinates(self) -> int:
        """Number ``m`` of coordinates ``a`` (what is adapted); ``n_full`` is ``p``."""
        return int(self.selection.shape[1])

    @property
    def n_full(self) -> int:
        """Size ``p`` of the model's full parameter vector."""
        return int(self.selection.shape[0])

    @property
    def is_selection(self) -> bool:
        """True when ``S`` is a column selection (the regressor is a column slice)."""
        return self._block is None

    @property
    def column_map(self) -> tuple[np.ndarray | slice, np.ndarray | None] | None:
        """The layout :meth:`project` uses: ``None`` when ``S = 1``, else ``(rows, block)``.

        ``Y_full S == Y_full[:, rows]`` when ``block`` is ``None`` (a column selection;
        ``rows`` is a slice when the columns are contiguous), else
        ``Y_full[:, rows] @ block`` (``block`` the non-zero rows of ``S``, shape
        ``(len(rows), m)``). For inner loops that skip :meth:`project`'s checks.
        """
        if self._identity:
            return None
        return self._rows, self._block

    def check(self) -> None:
        """Validate shapes, finiteness, rank and ``P S = 1``.

        Raises
        ------
        ShapeError
            ``S`` not (p, m) with ``p == model.n_params``, ``pi_known`` not (p,), names
            not of length m, ``P`` not (m, p).
        NonFiniteError
            NaN or inf in ``S``, ``pi_known`` or ``P``.
        InvalidInputError
            Duplicate names, ``S`` not of full column rank, or ``P S != 1``.
        """
        S, pi0, P = self.selection, self.offset, self.coordinate_map
        p_model = int(self.model.n_params)
        if S.ndim != 2 or S.shape[0] != p_model or S.shape[1] > p_model:
            raise ShapeError(
                "selection", (p_model, "m <= p"), S.shape, hint="S maps a to the model's pi"
            )
        p, m = S.shape
        if pi0.shape != (p,):
            raise ShapeError("offset", (p,), pi0.shape, hint="pi_known is a full vector")
        if len(self.names) != m:
            raise ShapeError("names", (m,), (len(self.names),), hint="one name per column")
        if len(set(self.names)) != m:
            dup = sorted({n for n in self.names if self.names.count(n) > 1})
            raise InvalidInputError(f"parameter names must be unique; duplicated: {dup}")
        assert P is not None
        if P.shape != (m, p):
            raise ShapeError("coordinate_map", (m, p), P.shape)
        check_finite("selection", S)
        check_finite("offset", pi0)
        check_finite("coordinate_map", P)
        if m and np.linalg.matrix_rank(S) != m:
            raise InvalidInputError(
                f"selection S ({p}x{m}) must have full column rank {m}; drop dependent columns"
            )
        scale = max(1.0, float(np.abs(P).max(initial=0.0)) * float(np.abs(S).max(initial=0)))
        err = float(np.abs(P @ S - np.eye(m)).max(initial=0.0))
        if err > _LEFT_INVERSE_TOL * scale:
            raise InvalidInputError(
                f"coordinate_map P is not a left inverse of S: max |P S - 1| = {err:.3e}"
            )

    # ----------------------------------------------------------------------------------
    def regressor(self, q: Any, v: Any, vr: Any, ar: Any) -> np.ndarray:
        """Regressor of the adapted coordinates ``Y_a = Y(q, v, vr, ar) S``, shape (nv, m).

        ``Y_a @ a + Y @ pi_known == H(q) ar + C(q, v) vr + g(q)`` with
        ``pi = pi_known + S a``. Inputs are validated by the model.
        """
        return self.project(self.model.regressor(q, v, vr, ar), _checked=True)

    def project(self, Y_full: Any, *, _checked: bool = False) -> np.ndarray:
        """``Y_full @ S`` for a full regressor already computed, shape (nv, m).

        Raises
        ------
        ShapeError
            If ``Y_full`` is not a matrix with ``p`` columns.
        """
        Y = Y_full if _checked else np.asarray(Y_full, dtype=np.float64)
        if not _checked and (Y.ndim != 2 or Y.shape[1] != self.n_full):
            raise ShapeError("Y_full", ("nv", self.n_full), Y.shape)
        if self._identity:
            return Y
        if self._block is None:
            return Y[:, self._rows]
        return Y[:, self._rows] @ self._block

    def full_parameters(self, a: Any) -> np.ndarray:
        """``pi = pi_known + S a``, shape (p,).

        Raises
        ------
        ShapeError, NonFiniteError
            If ``a`` is not a finite vector of shape (m,).
        """
        a = as_vector("a", a, self.n_coordinates)
        pi = np.array(self.offset)
        if self._block is None:
            pi[self._rows] += a
        else:
            pi[self._rows] += self._block @ a
        return pi

    def coordinates_of(self, pi_full: Any) -> np.ndarray:
        """Adapted coordinates ``a = P (pi_full - pi_known)`` of a full vector, shape (m,).

        For a plant whose full parameter vector is ``pi_full`` (e.g.
        ``add_payload(model, ...).parameters``), this is the true value of ``a``.

        Raises
        ------
        ShapeError, NonFiniteError
            If ``pi_full`` is not a finite vector of shape (p,).
        CoordinateMapError
            No ``coordinate_map`` was given and ``pi_full - pi_known`` is not in the range
            of ``S`` (residual above :data:`RANGE_TOL`, relative): ``pinv(S)`` would give
            a least-squares fit, not the true ``a``.
        """
        pi = as_vector("pi_full", pi_full, self.n_full)
        assert self.coordinate_map is not None
        d = pi - self.offset
        a = self.coordinate_map @ d
        if self._check_range:
            residual = d - self.selection @ a
            scale = max(
                float(np.abs(pi).max(initial=0.0)), float(np.abs(self.offset).max(initial=0.0))
            )
            worst = float(np.abs(residual).max(initial=0.0))
            if worst > RANGE_TOL * scale:
                names = list(getattr(self.model, "parameter_names", [])) or [
                    f"pi[{i}]" for i in range(self.n_full)
                ]
                order = np.argsort(-np.abs(residual))
                big = [names[i] for i in order if abs(residual[i]) > RANGE_TOL * scale]
                raise CoordinateMapError(residual, big, RANGE_TOL * scale)
        return a

    def __repr__(self) -> str:
        shown = ", ".join(self.names[:4]) + (", ..." if self.n_coordinates > 4 else "")
        model_name = getattr(self.model, "name", type(self.model).__name__)
        return (
            f"Parameterization(kind={self.kind!r}, model={model_name!r}, "
            f"m={self.n_coordinates}, p={self.n_full}, names=[{shown}])"
        )
