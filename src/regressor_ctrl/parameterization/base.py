"""Base (identifiable) parameters of any model, computed numerically.

Many combinations of a robot's parameters never affect its joint torques (the mass of the
first link of a fixed-base arm, the inertia about axes that never move, ...), and others
only appear together (a link's mass regroups into the previous link's first and second
moments). The base parameters are a minimal set of linear combinations ``beta = P pi``
with

    Y(q, v, vr, ar) @ pi == Y_B(q, v, vr, ar) @ beta     for every state,

where ``Y_B = Y[:, B]`` is the regressor restricted to a set ``B`` of independent columns.
Adapting ``beta`` instead of ``pi`` removes the directions in which the estimate would
drift without affecting the torque.

Method
------
1. Stack the regressor at ``n_samples`` random states (``q`` from the model's
   ``random_configuration``, ``v, vr, ar`` standard normal; seeded, deterministic) into
   ``W`` (``n_samples nv x p``) and scale every column to unit norm (the choice does not
   then depend on units: kg against kg.m^2).
2. Columns whose norm is below ``column_rtol`` times the largest one never act: they are
   dropped. The others are scanned in the model's parameter order; a column is kept in
   ``B`` when the component orthogonal to the columns already kept (modified
   Gram-Schmidt, re-orthogonalised) has norm above ``rtol``. This is QR with column
   pivoting where the pivot is the first column that is independent to ``rtol``: it keeps
   the earliest parameters and regroups the later ones into them, the classic regrouping
   (``link1.Izz + l1^2 * link2.m``).
3. The numerical rank ``r`` is the number of singular values of the scaled ``W`` above
   ``rtol`` times the largest. Where the scan of 2. keeps another number (a cluster of
   weak directions straddles ``rtol``: a column's residual is above it, the cluster's
   singular values below), the ``p - r`` dependent columns are chosen instead from the
   right singular vectors past ``r``, from the last parameter backwards (see
   ``_null_space_scan``): the kept ones are again the earliest, and there are ``r``.
4. The dependent columns ``D`` satisfy ``W_D = W_B K`` (least squares, exact up to
   round-off), hence ``beta = pi_B + K pi_D``: ``P[:, B] = 1``, ``P[:, D] = K``; entries of
   ``K`` whose contribution is below ``1e-11`` of the dependent column are set to zero.

The structural dependencies are exact for every state, so the sampled singular values
show a wide gap: measured with the defaults, the smallest kept one is 0.17 (Panda, 43 of
70), 0.21 (UR5, 36 of 60), 0.43 (double pendulum, 6 of 20), 0.79 (the closed-chain MIT
arm, 4 of 40) and 0.05 (Baxter, 97), the largest dropped one 1e-16 .. 1.5e-14.

Tolerances and rounded geometry. URDF files round their numbers: ``pi/2`` written as
``1.570796325`` tilts an axis by ``delta = 1.8e-9`` rad, which breaks exact dependencies
by amounts of order ``delta``. Two effects follow (measured on kinova, bravo7, so100,
so101 with every ``k pi/2`` of their files written exactly and with ``delta`` = 1.8e-9,
1e-8, 1e-7): columns that are exactly zero (a first link's ``mcx``, ``mcy``: gravity
through a tilt) get norms ``~delta`` times the largest (7.8e-10 .. 1e-9 at 1.8e-9), while
the smallest column that acts in exact geometry is 7.6e-5 (so100) and above; and
near-dependent directions get scaled singular values 2e-8 .. 2e-6 at 1.8e-9 (6e-5 on
kinova at 1e-7), while the smallest genuine one of those arms is 0.05. Hence the
defaults: a column acts above ``column_rtol = 1e-7`` of the largest, and a direction
counts above ``rtol`` in the band ``[1e-4, 1e-3]`` (:data:`RTOL_BAND`), whose lower edge
is a factor >= 50 above the directions rounding lifts (>= 100 for ``delta`` <= 1e-8),
so rounded files give the count of exact ones (tested). A direction below 1e-3 of the
strongest is excited at most 1e-6 times as much (the adaptation rate goes with the
squared singular value: a time constant of hours under the default rate cap), so nothing
identifiable in practice is lost by regrouping it.

Weak genuine directions. Mimic-reduced linkages (parallel grippers whose inner and outer
knuckles move together, a follower with a multiplier of 1e-5) have directions that are
independent in exact geometry but weak: tiago_pro's two grippers 12 between 5.4e-3 and
4.7e-5 (the same values with its ``1.5708`` and ``3.14`` written exactly), the HEBI
A-2085-06G gripper 7 between 6.7e-3 and 4.1e-5 and 4 more at 1.8e-7 .. 4e-8. A fixed
``rtol = 1e-4`` lands in such a cluster: the count then changes with the sampling seed,
and the residual scan (2.) keeps more columns than the singular values count. So
``rtol`` is placed, within the band, where it is farthest in ratio from every sampled
singular value (``_placed_tolerance``): 1e-4 whenever nothing lies near the band (every
robot above, whose counts are unchanged), 1.1e-4 .. 1.5e-4 on tiago_pro (147 for
every seed, rounded or exact), 1.1e-4 .. 1.3e-4 on the HEBI arm (55). The regrouped weak
directions make ``Y_B beta`` reproduce ``Y pi`` to the size of their singular values
instead of round-off: measured 8e-8 (tiago_pro), 2.5e-7 (HEBI) and 1.8e-6
(``tests/data/linkage_gripper_arm.urdf``) relative to the largest torque.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import (
    MODEL_ATTRS,
    MODEL_KIND,
    as_fraction,
    as_int,
    as_real_array,
    as_seed,
    check_model,
)
from ..exceptions import InvalidInputError, ModelError, ShapeError
from .parameterization import Parameterization

__all__ = [
    "RTOL_BAND",
    "BaseParameterization",
    "base_parameters",
    "coordinate_map_from_base",
]

_DROP_COEFFICIENT = 1e-11
#: Most random samples of the regressor base_parameters stacks (each is a regressor call).
MAX_SAMPLES = 100_000
#: Band of the default rank tolerance (relative singular value): above the directions
#: that geometry rounded to ~1e-9 lifts from zero (<= 2e-6, factor >= 50), below 1e-3
#: (directions excited <= 1e-6 as much as the strongest). See the module docstring.
RTOL_BAND = (1e-4, 1e-3)


def _placed_tolerance(sv: np.ndarray, band: tuple[float, float] = RTOL_BAND) -> float:
    """Return the tolerance in ``band`` farthest, in ratio, from every value of ``sv``.

    ``margin(t) = min_k |log(sv_k / t)|`` over the positive ``sv``; its maximum over the
    band is at an edge of the band or at the geometric mean of two consecutive singular
    values; ties go to the lower value. A spectrum with nothing near the band gives
    ``band[0]``.
    """
    lo, hi = band
    positive = np.sort(sv[sv > 0])[::-1]
    logs = np.log(positive)
    candidates = [lo, hi]
    for a, b in itertools.pairwise(positive):
        mid = math.sqrt(float(a) * float(b))
        if lo < mid < hi:
            candidates.append(mid)

    def margin(t: float) -> float:
        return float(np.min(np.abs(logs - math.log(t)))) if logs.size else math.inf

    best = max(sorted(candidates), key=margin)  # max keeps the first (lowest) of ties
    return float(f"{best:.2g}") if best not in band else best


@dataclass(frozen=True, eq=False)
class BaseParameterization(Parameterization):
    """A :class:`Parameterization` onto base parameters, with the diagnostics of its choice.

    Extra attributes
    ----------------
    independent : tuple[int, ...]
        Indices ``B`` of the full parameters kept (``S`` selects them, in this order).
    singular_values : numpy.ndarray
        Singular values of the column-scaled sampled regressor, descending, divided by
        the largest: the gap after entry ``len(B) - 1`` shows how clear the rank is.
    rtol : float
        Rank tolerance used.
    column_rtol : float
        Column-activity tolerance used.
    """

    independent: tuple[int, ...] = ()
    singular_values: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rtol: float = 0.0
    column_rtol: float = 0.0

    @property
    def regrouping(self) -> np.ndarray:
        """``P``: ``beta = P @ pi``, shape (m, p) (alias of ``coordinate_map``)."""
        assert self.coordinate_map is not None
        return self.coordinate_map


def _random_state(model: Any, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    nv = int(model.nv)
    sampler = getattr(model, "random_configuration", None)
    if callable(sampler):
        q = np.asarray(sampler(rng), dtype=float)
    else:  # a hand-written model in a vector space
        q = rng.uniform(-np.pi, np.pi, int(model.nq))
    return q, rng.standard_normal(nv), rng.standard_normal(nv), rng.standard_normal(nv)


def _column_scan(Wn: np.ndarray, active: np.ndarray, rtol: float) -> list[int]:
    """Greedy, order-preserving pivoting (modified Gram-Schmidt, twice for stability)."""
    basis: list[np.ndarray] = []
    kept: list[int] = []
    for k, j in enumerate(active):
        r = _residual(Wn[:, k], basis)
        nr = float(np.linalg.norm(r))
        if nr > rtol:
            basis.append(r / nr)
            kept.append(int(j))
    return kept


def _residual(x: np.ndarray, basis: list[np.ndarray]) -> np.ndarray:
    """``x`` minus its components along the orthonormal ``basis`` (Gram-Schmidt, twice)."""
    r = x.copy()
    for _ in range(2):
        for b in basis:
            r -= (b @ r) * b
    return r


def _null_space_scan(Wn: np.ndarray, active: np.ndarray, rank: int) -> list[int]:
    """Return the ``rank`` columns to keep, choosing the dependent ones from the end.

    ``N`` (rows: the active columns) spans the right singular vectors past ``rank``: a
    set ``B`` of columns is independent exactly when the rows of ``N`` outside ``B`` are.
    Those rows are picked from the last parameter backwards (Gram-Schmidt on rows,
    twice), a row joining when its residual exceeds ``1 / (2 sqrt(n))`` for ``n`` rows:
    the rows of ``N`` have orthonormal columns, so in any direction still missing some
    row has a component ``>= 1 / sqrt(n)``, and the pass always finds ``n - rank`` rows.
    The kept columns are the earliest ones, as in :func:`_column_scan`, and their count
    is the singular values' (used where weak directions straddle the tolerance and the
    residual scan disagrees with it).
    """
    n = Wn.shape[1]
    k = n - rank
    if k <= 0:
        return [int(j) for j in active]
    Vt = np.linalg.svd(Wn, full_matrices=Wn.shape[0] < n)[2]
    N = Vt[rank:].T  # (n, k), orthonormal columns
    tau = 0.5 / math.sqrt(n)
    basis: list[np.ndarray] = []
    dependent: set[int] = set()
    for row in range(n - 1, -1, -1):
        r = _residual(N[row], basis)
        nr = float(np.linalg.norm(r))
        if nr > tau:
            basis.append(r / nr)
            dependent.add(row)
            if len(dependent) == k:
                break
    return [int(j) for i, j in enumerate(active) if i not in dependent]


def _format_name(lead: str, terms: list[tuple[float, str]]) -> str:
    out = lead
    for coef, name in terms:
        sign = "-" if coef < 0 else "+"
        size = f"{abs(coef):.4g}"
        out += f" {sign} {name}" if size == "1" else f" {sign} {size}*{name}"
    return out


def base_parameters(
    model: Any,
    *,
    n_samples: int | None = None,
    seed: int = 0,
    rtol: float | None = None,
    column_rtol: float = 1e-7,
) -> BaseParameterization:
    """Parameterisation onto the base (identifiable) parameters ``beta = P pi``.

    Parameters
    ----------
    model : DynamicsModel
        Any model (``regressor``, ``n_params``, ``parameter_names``, ``nv``, ``nq``, and
        ``random_configuration(rng)`` if its configurations are not a box of angles).
    n_samples : int, optional
        Number of random states; default ``max(40, ceil(4 p / nv))``; at most
        :data:`MAX_SAMPLES` (100000).
    seed : int
        Seed of the state sampler (the result is deterministic for a given seed, and the
        count does not depend on it when the states excite the robot).
    rtol : float, optional
        Relative rank tolerance on the column-scaled regressor, in (0, 1). Default: placed
        in ``[1e-4, 1e-3]`` (:data:`RTOL_BAND`) where it is farthest, in ratio, from every
        sampled singular value; 1e-4 unless weak directions crowd it (see the module
        docstring: the band makes files with geometry rounded to ~1e-9 give the count of
        exact geometry, and keeps the count away from weak directions of mimic linkages).
    column_rtol : float
        A column whose norm is below ``column_rtol`` times the largest does not act, in
        (0, 1) (default 1e-7; used as ``min(column_rtol, rtol)``).

    Returns
    -------
    BaseParameterization
        ``kind == "base"``, ``pi_known = 0``, ``S`` selects the columns ``B``, ``P`` maps
        full to base parameters, ``names`` like ``"link1.Izz + 0.1369*link2.m"`` (the kept
        parameter plus the regrouped ones, coefficients to 4 digits; exact values in
        ``P``).

    Raises
    ------
    InvalidInputError
        ``n_samples < 1``, or ``rtol`` or ``column_rtol`` outside (0, 1).
    ModelError
        No parameter acts.
    """
    check_model("model", model, MODEL_ATTRS, MODEL_KIND)
    p, nv = int(model.n_params), int(model.nv)
    if n_samples is None:
        n_samples = max(40, math.ceil(4 * p / max(nv, 1)))
    n_samples = as_int("n_samples", n_samples, minimum=1, maximum=MAX_SAMPLES)
    seed = as_seed("seed", seed)
    if rtol is not None:
        rtol = as_fraction("rtol", rtol)
    column_rtol = min(
        as_fraction("column_rtol", column_rtol), RTOL_BAND[0] if rtol is None else rtol
    )

    rng = np.random.default_rng(seed)
    W = np.vstack([model.regressor(*_random_state(model, rng)) for _ in range(n_samples)])
    norms = np.linalg.norm(W, axis=0)
    if norms.max(initial=0.0) == 0.0:
        raise ModelError("no parameter of the model affects its torques (regressor is 0)")
    active = np.flatnonzero(norms > column_rtol * norms.max())
    Wn = W[:, active] / norms[active]

    sv = np.linalg.svd(Wn, compute_uv=False)
    sv = sv / sv[0]
    rtol = _placed_tolerance(sv) if rtol is None else float(rtol)
    kept = _column_scan(Wn, active, rtol)
    rank = int(np.count_nonzero(sv > rtol))
    if rank != len(kept):
        # weak directions straddle rtol (mimic linkages): choose the dependent columns
        # from the singular vectors instead, which gives their count (module docstring)
        kept = _null_space_scan(Wn, active, rank)

    B = np.array(kept, dtype=int)
    D = np.setdiff1d(np.arange(p), B)
    K = np.zeros((len(B), len(D)))
    dep_active = np.isin(D, active)
    if dep_active.any():
        WD = W[:, D[dep_active]]
        Ksub = np.linalg.lstsq(W[:, B], WD, rcond=None)[0]
        # Drop coefficients whose contribution is round-off.
        contrib = np.abs(Ksub) * norms[B][:, None] / np.linalg.norm(WD, axis=0)[None, :]
        Ksub[contrib < _DROP_COEFFICIENT] = 0.0
        K[:, dep_active] = Ksub

    P = np.zeros((len(B), p))
    P[np.arange(len(B)), B] = 1.0
    P[:, D] = K
    S = np.zeros((p, len(B)))
    S[B, np.arange(len(B))] = 1.0
    full_names = list(model.parameter_names)
    names = [
        _format_name(
            full_names[b],
            [(float(K[i, k]), full_names[d]) for k, d in enumerate(D) if K[i, k] != 0.0],
        )
        for i, b in enumerate(B)
    ]
    return BaseParameterization(
        model=model,
        selection=S,
        offset=np.zeros(p),
        names=names,
        coordinate_map=P,
        kind="base",
        independent=tuple(int(b) for b in B),
        singular_values=sv,
        rtol=rtol,
        column_rtol=column_rtol,
    )


def coordinate_map_from_base(
    model: Any, selection: Any, *, base: BaseParameterization | None = None
) -> np.ndarray:
    """``P = pinv(P_b S) P_b``: the true coordinates of a lumped ``S``, shape (m, p).

    For a parameterisation ``pi = pi_known + S a`` whose ``S`` is only known to give the
    right regressor (``Y S = Y_book``, e.g. a textbook arm's lumped parameters), the true
    ``a`` of a plant ``pi`` is the one with ``Y S a = Y (pi - pi_known)`` at every state.
    With the base map ``beta = P_b pi`` (``Y pi = Y S_b P_b pi``), that is
    ``P_b S a = P_b (pi - pi_known)``, whose solution is ``a = P (pi - pi_known)`` with
    ``P = pinv(P_b S) P_b`` when ``P_b S`` has full column rank (every coordinate of ``a``
    identifiable). Pass it as ``coordinate_map`` to
    :class:`~regressor_ctrl.parameterization.Parameterization`.

    Parameters
    ----------
    model : DynamicsModel
        The model of the parameterisation.
    selection : array_like, shape (p, m)
        ``S``.
    base : BaseParameterization, optional
        Default ``base_parameters(model)``.

    Raises
    ------
    ShapeError
        ``S`` not of shape (p, m).
    InvalidInputError
        ``P_b S`` rank deficient: some combination of ``a`` has no effect on the torques
        (it cannot be the true value of anything).
    """
    p = int(model.n_params)
    S = as_real_array("selection", selection, (p, "m"))
    if S.ndim != 2 or S.shape[0] != p:
        raise ShapeError("selection", (p, "m"), S.shape, hint="S maps a to the model's pi")
    if base is None:
        base = base_parameters(model)
    Pb = np.asarray(base.coordinate_map)
    A = Pb @ S
    m = S.shape[1]
    if m and np.linalg.matrix_rank(A) != m:
        raise InvalidInputError(
            f"P_b S ({A.shape[0]}x{m}) has rank {np.linalg.matrix_rank(A)} < {m}: some "
            "combination of the coordinates a does not change any torque, so no plant "
            "determines it; drop or merge those columns of S"
        )
    return np.linalg.pinv(A) @ Pb
