r"""Constraint reduction of a kinematic tree closed by point loop closures.

Notation: the tree has ``n`` 1-DoF joints with coordinates ``qt`` (``nq == nv == n``).
Each closure ``c`` asks two points to coincide, ``p_A(qt) == p_B(qt)`` (world frame), so the
closure function and its Jacobian are

.. math::

    \Phi(q_t) = \big[p_{A,c}(q_t) - p_{B,c}(q_t)\big]_c \in \mathbb{R}^{3m},\qquad
    J(q_t) = \partial\Phi/\partial q_t \in \mathbb{R}^{3m\times n}

(differences of LOCAL_WORLD_ALIGNED linear Jacobians). Mimic couplings of the tree
(URDF ``<mimic>``, ``q_f = mult q_l + o``) join ``Phi`` as linear rows
``q_f - mult q_l - o``: constant Jacobian rows, zero ``Jdot`` and drift, so loops and
mimic joints are reduced together (``Phi`` then has ``3 m_c + m_m`` rows, written ``3m``
below; the followers are dependent joints). ``k`` independent joints (index set
``i``, selection ``E_i``) are the closed chain's coordinates ``q = E_i qt``; the others
(``d``) are dependent.

- **Positions**: ``qt = phi(q)`` solves ``Phi(qt) = 0`` with ``E_i qt = q`` by Newton on the
  dependent joints (least-squares steps through the SVD of ``J_d``, so the redundant row of
  a planar loop does no harm). The branch is kept by continuation: starting from the last
  solution (or the reference configuration), the independent joints are moved in steps of
  at most ``max_step`` with a first-order predictor ``qt += G dq`` and Newton corrections.
- **Velocities**: ``vt = G(q) v`` with ``E_i G = I`` and ``J G = 0``. Two routes give this
  unique ``G``:

  * the **fixed partition** (the fast route, used wherever it is well conditioned): at
    construction, ``r = rank J`` rows of ``J`` are chosen once (the subset whose square
    block ``J_{d,r}`` over the dependent columns is best conditioned at the reference
    assembly; for a planar loop closed in 3-D this drops the redundant row). Then
    ``G = [I; -J_{d,r}^{-1} J_{i,r}]`` (dependent rows), the dependent solve operator is
    ``J_{d,r}^{-1}`` on the chosen rows, and the position Newton steps solve
    ``J_{d,r} dq_d = -Phi_r``, the Jacobian and residual coming from one kinematics pass,
    warm-started by the predictor ``qt + G dq`` from the last solution;
  * the **SVD route** (the general one): ``G = N (E_i N)^{-1}``, ``N`` an orthonormal
    basis of the null space of ``J`` from its SVD, least-squares Newton steps. It is used
    when no row subset is well conditioned at the reference (``cond(J_{d,r}) >= 1e6``:
    :attr:`LoopReduction.partition_rows` is then ``None``), and at any configuration where
    the fixed partition fails: its 1-norm condition estimate
    ``|J_r(q_ref)|_1 |J_{d,r}^{-1}|_1`` reaches 1e6, its Newton iteration does not converge,
    the full residual (every row, the dropped ones included) stays above the tolerance,
    or the step from the last solution exceeds ``max_step`` (continuation in steps).
    :attr:`LoopReduction.svd_solves` counts those configurations.
- **Accelerations**: ``at = G a + Gdot(v) v``. Differentiating ``J G = 0`` gives
  ``J Gdot(v) w = -Jdot(vt) G w`` with ``E_i Gdot = 0``, hence
  ``Gdot(v) w = -E_d^T J_d^+ Jdot(G v) G w`` (``docs/derivations.md``, section 3).
  ``Jdot(x) y = \sum_k \partial_k J\, x_k y`` is
  the second derivative of ``Phi`` (a Hessian), symmetric in ``(x, y)``; ``Jdot(x) x`` is the
  classical acceleration of ``p_A - p_B`` at zero joint acceleration (the "drift"), so
  ``Jdot(x) y = [drift(x + y) - drift(x - y)] / 4`` (polarization). The fast path takes
  ``Jdot(vt)`` as a matrix from Pinocchio's ``getFrameJacobianTimeVariation``; the tests
  check it against the polarization formula and finite differences.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._validation import as_flag, as_names, as_vector, bounded_limits
from ..dynamics.mimic import MimicJoint
from ..exceptions import (
    ClosureError,
    ClosureNotSatisfiableError,
    ConfigurationOutOfRangeError,
    MimicJointError,
    UnderdeterminedClosureError,
    UnknownNameError,
    UnsupportedJointError,
)
from .closure import LoopClosure

__all__ = ["LoopReduction", "ReducedKinematics"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: Relative singular-value threshold separating the constraint Jacobian's rank.
_RANK_RTOL = 1e-8
#: E_i N is considered singular when its condition number exceeds this.
_COND_MAX = 1e8
#: Number of solved configurations kept (a controller evaluates at q and q_d, say).
_CACHE_SIZE = 8
#: The fixed partition is used while cond(J_{d,r}) (1-norm estimate) stays below this.
_COND_FIXED = 1e6
#: At most this many row subsets are tried when choosing the fixed partition.
_MAX_SUBSETS = 500


def _inverse_if_well_conditioned(A: np.ndarray, scale: float) -> np.ndarray | None:
    """``A^-1`` if ``scale |A^-1|_1 < 1e6`` (explicit for 1x1 and 2x2), else ``None``.

    ``scale`` is the 1-norm of the chosen rows of ``J`` at the reference assembly, so the
    test bounds the condition number of ``A`` relative to the whole rows (a block that is
    small compared with the independent columns is a dead centre too).
    """
    n = A.shape[0]
    if n == 2:
        (a, b), (c, d) = A.tolist()
        det = a * d - b * c
        if det == 0.0:
            return None
        rows = [[d / det, -b / det], [-c / det, a / det]]
        norm_inv = max(abs(rows[0][0]) + abs(rows[1][0]), abs(rows[0][1]) + abs(rows[1][1]))
        return np.array(rows) if scale * norm_inv < _COND_FIXED else None
    if n == 1:
        a = float(A[0, 0])
        return np.array([[1.0 / a]]) if a != 0.0 and scale / abs(a) < _COND_FIXED else None
    try:
        inv = np.linalg.inv(A)
    except np.linalg.LinAlgError:
        return None
    return inv if scale * np.abs(inv).sum(axis=0).max() < _COND_FIXED else None


@dataclass(frozen=True)
class ReducedKinematics:
    """Kinematic quantities of the closed chain at one configuration.

    Attributes
    ----------
    q : numpy.ndarray, shape (k,)
        Independent coordinates.
    qt : numpy.ndarray, shape (n,)
        Tree configuration, ``Phi(qt) = 0``.
    J : numpy.ndarray, shape (3m, n)
        Constraint Jacobian ``dPhi/dqt``.
    G : numpy.ndarray, shape (n, k)
        Velocity map ``vt = G v``.
    Jd_pinv : numpy.ndarray, shape (n - k, 3m)
        Solve operator of the dependent columns: for ``b`` in the range of ``J``,
        ``x = Jd_pinv @ b`` is the unique solution of ``J_d x = b`` (a pseudo-inverse of
        ``J_d`` on that range).
    """

    q: np.ndarray
    qt: np.ndarray
    J: np.ndarray
    G: np.ndarray
    Jd_pinv: np.ndarray


class LoopReduction:
    """Kinematics of a tree closed by :class:`LoopClosure` constraints (see module doc).

    Parameters
    ----------
    model : pinocchio.Model
        The spanning tree (1-DoF joints only). It is copied; closure points are added to
        the copy as operational frames.
    closures : sequence of LoopClosure
        The loop closures (at least one).
    independent_joints : sequence of str, optional
        Independent (actuated) joints in the order of ``q``. Default: the union of the
        closures' declared lists, followed by the tree joints no loop involves.
    reference : array_like, shape (n,), optional
        A tree configuration near the wanted assembly (it selects the branch). Default: the
        middle of each joint's limits (0 for unlimited joints). It is projected onto the
        closure by a minimum-norm Gauss-Newton iteration over all joints.
    check_limits : bool
        Whether :meth:`solve` rejects solutions whose dependent joints leave their limits.
    max_step : float
        Largest change of an independent coordinate per continuation step (rad or m).

    Raises
    ------
    UnknownNameError
        A closure names a link that is not in the model, or an independent joint is unknown.
    UnsupportedJointError
        A joint is not 1-DoF with ``nq == nv == 1``.
    ClosureNotSatisfiableError
        The closure points cannot be made to coincide near the reference configuration.
    UnderdeterminedClosureError
        Too few independent joints, or joints that do not determine the loop (``E_i N``
        singular at the reference configuration).
    ClosureError
        More independent joints than the loop's degrees of freedom, or no closure at all.

    Notes
    -----
    Branch following is by continuation along the straight segment, in the independent
    coordinates, from the most recent solution (then from the reference assembly) to the
    requested ``q``. A target that is reachable only around a region where the loop cannot
    close (e.g. a non-Grashof linkage) is reported as out of range; approach it in steps.
    """

    def __init__(
        self,
        model: pin.Model,
        closures: Sequence[LoopClosure],
        *,
        independent_joints: Sequence[str] | None = None,
        reference: np.ndarray | None = None,
        check_limits: bool = True,
        max_step: float = 0.2,
        mimic: Sequence[MimicJoint] = (),
    ) -> None:
        closures = list(closures)
        if not closures:
            raise ClosureError("no loop closure given; a closed chain needs at least one")
        self.closures: tuple[LoopClosure, ...] = tuple(closures)
        self.model = pin.Model(model)
        for j in range(1, self.model.njoints):
            jm = self.model.joints[j]
            if jm.nq != 1 or jm.nv != 1:
                raise UnsupportedJointError(
                    self.model.names[j],
                    jm.shortname(),
                    "closed-chain reduction supports 1-DoF joints (revolute, continuous, "
                    "prismatic, helical); replace it by a chain of 1-DoF joints",
                )
        self.n = self.model.nv
        self.joint_names: list[str] = [
            self.model.names[j] for j in range(1, self.model.njoints)
        ]
        self._point_frames = [self._add_point_frames(c) for c in self.closures]
        self._mimic_rows(mimic)
        self.data = self.model.createData()
        self.m = 3 * len(self.closures) + len(self.mimic)
        self.check_limits = as_flag("check_limits", check_limits)
        self.max_step = float(max_step)
        self.lower = np.array(self.model.lowerPositionLimit, dtype=float)
        self.upper = np.array(self.model.upperPositionLimit, dtype=float)
        self.length_scale = self._length_scale()
        self.tol = 1e-12 * self.length_scale

        # --- independent coordinates -----------------------------------------------
        names = self._independent_names(independent_joints)
        self.independent_names: list[str] = names
        self.independent = np.array([self.joint_names.index(n) for n in names], dtype=int)
        self.dependent = np.array(
            [i for i in range(self.n) if i not in set(self.independent.tolist())], dtype=int
        )
        self.dependent_names: list[str] = [self.joint_names[i] for i in self.dependent]
        self.k = len(self.independent)

        # --- reference assembly, rank and determinacy -------------------------------
        qt0 = self._default_reference() if reference is None else reference
        qt0 = as_vector("reference", qt0, self.n).copy()
        qt0 = self._assemble(qt0)
        J0 = self.constraint_jacobian(qt0)
        s = np.linalg.svd(J0, compute_uv=False)
        self.rank = int(np.sum(s > _RANK_RTOL * max(s.max(initial=0.0), 1e-300)))
        dof = self.n - self.rank
        if dof == 0:
            raise ClosureError(
                f"the closures leave the tree no degree of freedom ({self.n} joints, "
                f"{self.rank} independent closure equations): the structure is rigid"
            )
        if self.k < dof:
            raise UnderdeterminedClosureError(
                f"the closed chain has {dof} degrees of freedom but {self.k} independent "
                f"joint(s) are declared ({names}); declare {dof - self.k} more among "
                f"{self.dependent_names} in <independent joints=...>"
            )
        if self.k > dof:
            raise ClosureError(
                f"the closed chain has {dof} degrees of freedom but {self.k} independent "
                f"joints are declared ({names}): the set is over-determined; declare {dof}"
            )
        N = self._null_space(J0)
        cond = np.linalg.cond(N[self.independent, :]) if self.k else 1.0
        if not cond < _COND_MAX:
            raise UnderdeterminedClosureError(
                f"the independent joints {names} do not determine the loop: with them held "
                f"fixed the dependent joints {self.dependent_names} can still move at the "
                f"reference configuration (cond(E_i N) = {cond:.2e}); choose joints whose "
                "motion changes the loop's shape, e.g. the actuated ones"
            )
        if self.check_limits:
            try:
                self._check_dependent_limits(qt0[self.independent], qt0)
            except ConfigurationOutOfRangeError as exc:
                raise ClosureNotSatisfiableError(
                    0.0,
                    "the loop closes near the reference configuration only with "
                    + str(exc).split("linkage's range: ", 1)[-1]
                    + "; pass a reference tree configuration on the intended branch, or "
                    "check the joint limits",
                ) from None
        self.reference_tree = qt0
        self.reference_tree.setflags(write=False)
        ref = self._kinematics(qt0[self.independent].copy(), qt0)
        self.reference_kinematics = ref
        self._cache: OrderedDict[bytes, ReducedKinematics] = OrderedDict()
        #: Rows of ``J`` of the fixed partition (``None``: the SVD route only).
        self.partition_rows: np.ndarray | None = self._choose_rows(J0)
        #: Configurations solved by the SVD route since construction (see module doc).
        self.svd_solves = 0
        self._floor = 1e-15 * self.length_scale  # round-off level of the point positions
        self._zero_n = np.zeros(self.n)
        self._dep_lower = self.lower[self.dependent] - 1e-9  # the margin of the check
        self._dep_upper = self.upper[self.dependent] + 1e-9
        if self.partition_rows is not None:
            rows = self.partition_rows
            self._ix_d = np.ix_(rows, self.dependent)
            self._ix_i = np.ix_(rows, self.independent)
            self._G0 = np.zeros((self.n, self.k))
            self._G0[self.independent] = np.eye(self.k)
            self._K0 = np.zeros((len(self.dependent), self.m))
            self._row_norm = float(np.abs(J0[rows]).sum(axis=0).max())

    # --- construction helpers -------------------------------------------------------
    def _mimic_rows(self, mimic: Sequence[MimicJoint]) -> None:
        """Rows ``A qt - b = 0`` of the mimic couplings ``q_f - m q_l - o = 0``."""
        kept = [m for m in mimic if m.follower in self.joint_names]
        orphans = [m for m in kept if m.leader not in self.joint_names]
        if orphans:
            followers = [m.follower for m in orphans]
            leaders = sorted({m.leader for m in orphans})
            raise MimicJointError(
                followers,
                leaders,
                f"mimic joint(s) {', '.join(map(repr, followers))} copy "
                f"{', '.join(map(repr, leaders))}, not a moving joint of the tree (absent "
                "from the URDF, fixed, or locked), so the coupling cannot be applied; fix "
                f'the <mimic joint="..."> names, or lock the followers '
                f"(locked_joints={followers!r})",
            )
        #: The mimic couplings closing the tree beside the point closures.
        self.mimic: tuple[MimicJoint, ...] = tuple(kept)
        A = np.zeros((len(kept), self.n))
        for r, m in enumerate(kept):
            A[r, self.joint_names.index(m.follower)] += 1.0
            A[r, self.joint_names.index(m.leader)] -= m.multiplier
        self._mimic_A = A
        self._mimic_b = np.array([m.offset for m in kept], dtype=float)
        self._followers = {m.follower for m in kept}

    def _add_point_frames(self, closure: LoopClosure) -> tuple[int, int]:
        bodies = [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]
        ids = []
        for tag, link, point in (
            ("1", closure.link1, closure.point1),
            ("2", closure.link2, closure.point2),
        ):
            if link not in bodies:
                raise UnknownNameError("link", link, bodies)
            parent_frame = self.model.getFrameId(link, pin.FrameType.BODY)
            frame = self.model.frames[parent_frame]
            placement = frame.placement * pin.SE3(np.eye(3), np.asarray(point, dtype=float))
            ids.append(
                self.model.addFrame(
                    pin.Frame(
                        f"__closure_{closure.name}_{tag}",
                        frame.parentJoint,
                        parent_frame,
                        placement,
                        pin.FrameType.OP_FRAME,
                    )
                )
            )
        return ids[0], ids[1]

    def _choose_rows(self, J0: np.ndarray) -> np.ndarray | None:
        """Return the best-conditioned square row block of ``J_d`` (None if none is good)."""
        from itertools import combinations, islice

        r, nd = self.rank, len(self.dependent)
        if r != nd or nd == 0:
            return None
        Jd = J0[:, self.dependent]
        best, best_cond = None, np.inf
        for rows in islice(combinations(range(J0.shape[0]), r), _MAX_SUBSETS):
            cond = float(np.linalg.cond(Jd[list(rows)]))
            if cond < best_cond:
                best, best_cond = rows, cond
        if best is None or not best_cond < _COND_FIXED:
            return None
        return np.array(best, dtype=int)

    def _independent_names(self, independent_joints: Sequence[str] | None) -> list[str]:
        if independent_joints is None:
            declared: list[str] = []
            for c in self.closures:
                declared += [j for j in c.independent_joints if j not in declared]
            if not declared:
                raise ClosureError(
                    'no independent joints declared: add <independent joints="j1 j2"/> to '
                    "a <loop_closure>, or pass independent_joints"
                )
            in_loop = self._loop_joints()
            extra = [
                name
                for i, name in enumerate(self.joint_names)
                if i not in in_loop and name not in self._followers
            ]
            declared += [j for j in extra if j not in declared]
        else:
            declared = list(as_names("independent_joints", independent_joints, "joint name"))
        for name in declared:
            if name not in self.joint_names:
                raise UnknownNameError("joint", name, self.joint_names)
        if len(set(declared)) != len(declared):
            raise ClosureError(f"independent joints {declared} contain duplicates")
        return declared

    def _loop_joints(self) -> set[int]:
        """Return the indices (in ``qt``) of the joints that move a closure's points apart."""
        out: set[int] = set()
        for fa, fb in self._point_frames:
            ja, jb = self.model.frames[fa].parentJoint, self.model.frames[fb].parentJoint
            sa, sb = set(self.model.supports[ja]), set(self.model.supports[jb])
            out |= {j - 1 for j in (sa ^ sb) if j > 0}
        return out

    def _default_reference(self) -> np.ndarray:
        lo, hi = self.lower, self.upper
        return np.where(bounded_limits(lo, hi), 0.5 * (lo + hi), 0.0)

    def _length_scale(self) -> float:
        total = sum(
            float(np.linalg.norm(self.model.jointPlacements[j].translation))
            for j in range(1, self.model.njoints)
        )
        for c in self.closures:
            total += float(np.linalg.norm(c.point1) + np.linalg.norm(c.point2))
        return max(total, 1e-3)

    def _assemble(self, qt: np.ndarray, max_iter: int = 100) -> np.ndarray:
        """Project ``qt`` onto ``Phi = 0`` by minimum-norm Gauss-Newton on all joints."""
        r = self.closure_residual(qt)
        for _ in range(max_iter):
            if np.linalg.norm(r) <= self.tol:
                return qt
            step = np.linalg.lstsq(self.constraint_jacobian(qt), -r, rcond=None)[0]
            biggest = np.abs(step).max()
            if biggest > 0.5:
                step *= 0.5 / biggest
            qt = qt + step
            r = self.closure_residual(qt)
        res = float(np.linalg.norm(r))
        names = ", ".join(f"{c.name!r} ({c.link1} / {c.link2})" for c in self.closures)
        raise ClosureNotSatisfiableError(
            res,
            f"closure {names}: the two points cannot be made to coincide near the "
            "reference configuration; check the links' xyz points and lengths, or pass a "
            "reference tree configuration close to an assembled one",
        )

    # --- kinematics of the closure --------------------------------------------------
    def closure_residual(self, qt: np.ndarray) -> np.ndarray:
        """``Phi(qt) = [p_A - p_B, q_f - mult q_l - o]``, shape ``(3 m_c + m_m,)``.

        The point gaps (m) stacked over closures, then one row per mimic coupling (rad
        or m).

        ``qt`` is a tree configuration, shape ``(n,)`` (rad or m).
        """
        pin.framesForwardKinematics(self.model, self.data, qt)
        return np.concatenate(
            [
                self.data.oMf[a].translation - self.data.oMf[b].translation
                for a, b in self._point_frames
            ]
            + [self._mimic_A @ qt - self._mimic_b]
        )

    def constraint_jacobian(self, qt: np.ndarray) -> np.ndarray:
        """``J = dPhi/dqt`` (LOCAL_WORLD_ALIGNED linear rows, m/rad), shape ``(3m, n)``.

        ``qt`` has shape ``(n,)``.
        """
        pin.computeJointJacobians(self.model, self.data, qt)
        pin.updateFramePlacements(self.model, self.data)
        return self._jacobian_from_data()

    def _jacobian_from_data(self) -> np.ndarray:
        return np.vstack(
            [
                pin.getFrameJacobian(self.model, self.data, a, _LWA)[:3]
                - pin.getFrameJacobian(self.model, self.data, b, _LWA)[:3]
                for a, b in self._point_frames
            ]
            + [self._mimic_A]
        )

    def jacobian_time_variation(self, qt: np.ndarray, vt: np.ndarray) -> np.ndarray:
        """``Jdot(vt) = d/dt J`` along ``vt`` (m/(rad.s)), shape ``(3m, n)``.

        ``qt, vt`` have shape ``(n,)`` (rad, rad/s).
        """
        pin.computeJointJacobiansTimeVariation(self.model, self.data, qt, vt)
        pin.updateFramePlacements(self.model, self.data)
        return np.vstack(
            [
                pin.getFrameJacobianTimeVariation(self.model, self.data, a, _LWA)[:3]
                - pin.getFrameJacobianTimeVariation(self.model, self.data, b, _LWA)[:3]
                for a, b in self._point_frames
            ]
            + [np.zeros_like(self._mimic_A)]  # the mimic rows are constant
        )

    def drift(self, qt: np.ndarray, vt: np.ndarray) -> np.ndarray:
        """``Jdot(vt) vt``: classical acceleration of ``p_A - p_B`` at zero ``at``.

        ``qt, vt`` have shape ``(n,)`` (rad, rad/s); returns shape ``(3m,)`` (m/s^2).
        """
        pin.forwardKinematics(self.model, self.data, qt, vt, np.zeros(self.n))
        return np.concatenate(
            [
                pin.getFrameClassicalAcceleration(self.model, self.data, a, _LWA).linear
                - pin.getFrameClassicalAcceleration(self.model, self.data, b, _LWA).linear
                for a, b in self._point_frames
            ]
            + [np.zeros(len(self.mimic))]
        )

    def hessian_product(self, qt: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """``Jdot(x) y = Phi''(qt)[x, y]`` by polarization of :meth:`drift`.

        ``qt, x, y`` have shape ``(n,)``; returns shape ``(3m,)`` (m/s^2 for ``x, y`` in
        rad/s).
        """
        return 0.25 * (self.drift(qt, x + y) - self.drift(qt, x - y))

    def _null_space(self, J: np.ndarray) -> np.ndarray:
        _, _, Vt = np.linalg.svd(J)
        return Vt[self.rank :].T

    # --- the reduction ----------------------------------------------------------------
    def _kinematics(self, q: np.ndarray, qt: np.ndarray) -> ReducedKinematics:
        J = self.constraint_jacobian(qt)
        U, S, Vt = np.linalg.svd(J)
        r = self.rank
        if r and not S[r - 1] > _RANK_RTOL * S[0]:
            raise ConfigurationOutOfRangeError(
                q,
                "the closure Jacobian loses rank there (a singular configuration of the "
                f"loop: singular values {S.tolist()})",
            )
        N = Vt[r:].T
        Ni = N[self.independent, :]
        try:
            Ni_inv = np.linalg.inv(Ni)
            # Frobenius-norm condition number: >= the 2-norm one, at the price of an inverse
            cond = float(np.linalg.norm(Ni) * np.linalg.norm(Ni_inv))
        except np.linalg.LinAlgError:
            cond = np.inf
        if not cond < _COND_MAX:
            raise ConfigurationOutOfRangeError(
                q,
                f"the linkage is at a singular (dead-centre) configuration where the "
                f"independent joints {self.independent_names} do not determine it "
                f"(cond(E_i N) = {cond:.2e})",
            )
        G = N @ Ni_inv
        G[self.independent, :] = np.eye(self.k)
        # Dependent solve operator K (n - k, 3m): for b in range(J), x = K b is the unique
        # x with J_d x = b. From y = J^+ b minus its null-space part G y_i.
        Jp = (Vt[:r].T / S[:r]) @ U[:, :r].T
        K = Jp[self.dependent] - G[self.dependent] @ Jp[self.independent]
        for arr in (q, qt, J, G, K):
            arr.setflags(write=False)
        return ReducedKinematics(q=q, qt=qt, J=J, G=G, Jd_pinv=K)

    def _newton(self, qt: np.ndarray, max_iter: int = 30) -> tuple[np.ndarray, float]:
        dep = self.dependent
        r = self.closure_residual(qt)
        floor = 1e-15 * self.length_scale  # round-off level of the point positions
        polished = False
        for _ in range(max_iter):
            res = np.linalg.norm(r)
            if res <= self.tol:
                # one more (quadratically convergent) step takes the residual from the
                # tolerance to round-off, so that qt(q) is smooth to ~1e-15
                if polished or res <= floor:
                    break
                polished = True
            Jd = self.constraint_jacobian(qt)[:, dep]
            step = np.linalg.lstsq(Jd, -r, rcond=_RANK_RTOL)[0]
            biggest = np.abs(step).max()
            if biggest > 0.5:  # damp large steps: stay near the branch of the guess
                step *= 0.5 / biggest
            qt = qt.copy()
            qt[dep] += step
            r = self.closure_residual(qt)
        return qt, float(np.linalg.norm(r))

    def _continue(
        self, start: ReducedKinematics, q: np.ndarray
    ) -> tuple[ReducedKinematics | None, str]:
        """Follow the branch from ``start`` to ``q``; ``(None, reason)`` if it fails."""
        dq = q - start.q
        n_steps = max(1, math.ceil(np.abs(dq).max() / self.max_step))
        state = start
        for i in range(1, n_steps + 1):
            target = q if i == n_steps else start.q + dq * (i / n_steps)
            guess = state.qt + state.G @ (target - state.q)
            guess[self.independent] = target
            qt, res = self._newton(guess)
            if res > self.tol:
                where = "" if i == n_steps else f" on the way, at {target.tolist()}"
                return None, (
                    f"the loop cannot close there{where} (Newton on the closure stopped at "
                    f"residual {res:.2e} m > {self.tol:.1e} m)"
                )
            try:
                state = self._kinematics(target.copy(), qt)
            except ConfigurationOutOfRangeError as exc:
                return None, str(exc).split("linkage's range: ", 1)[-1]
        return state, ""

    def _jacobian_and_residual(self, qt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(J, Phi)`` at ``qt`` from one kinematics pass.

        The same as :meth:`constraint_jacobian` and :meth:`closure_residual`.
        """
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, qt)
        pin.updateFramePlacements(model, data)
        oMf = data.oMf
        if len(self._point_frames) == 1 and not self.mimic:
            ((a, b),) = self._point_frames
            J = (
                pin.getFrameJacobian(model, data, a, _LWA)[:3]
                - pin.getFrameJacobian(model, data, b, _LWA)[:3]
            )
            return J, oMf[a].translation - oMf[b].translation
        J = self._jacobian_from_data()  # with the mimic rows
        gaps = [oMf[a].translation - oMf[b].translation for a, b in self._point_frames]
        return J, np.concatenate([*gaps, self._mimic_A @ qt - self._mimic_b])

    def _solve_fixed(
        self, start: ReducedKinematics, q: np.ndarray
    ) -> ReducedKinematics | None:
        """Newton on the fixed partition from ``start``; ``None`` where it does not apply."""
        rows = self.partition_rows
        if rows is None:
            return None
        dep, ind = self.dependent, self.independent
        dq = q - start.q
        if not max(map(abs, dq.tolist())) <= self.max_step:
            return None
        qt = start.qt + start.G @ dq
        qt[ind] = q
        J, r = self._jacobian_and_residual(qt)
        ix_d = self._ix_d
        polished = False
        for _ in range(30):
            res = math.sqrt(float(r @ r))
            if res <= self.tol:
                if polished or res <= self._floor:
                    break
                polished = True
            try:
                step = np.linalg.solve(J[ix_d], -r[rows])
            except np.linalg.LinAlgError:
                return None
            biggest = np.abs(step).max()
            if biggest > 0.5:
                step *= 0.5 / biggest
            qt = qt.copy()
            qt[dep] += step
            J, r = self._jacobian_and_residual(qt)
        else:
            return None
        if not res <= self.tol:
            return None
        Jd_inv = _inverse_if_well_conditioned(J[ix_d], self._row_norm)
        if Jd_inv is None:
            return None
        G = self._G0.copy()
        G[dep] = -(Jd_inv @ J[self._ix_i])
        K = self._K0.copy()
        K[:, rows] = Jd_inv
        q = q.copy()
        for arr in (q, qt, J, G, K):
            arr.setflags(write=False)
        return ReducedKinematics(q=q, qt=qt, J=J, G=G, Jd_pinv=K)

    def solve(self, q: np.ndarray) -> ReducedKinematics:
        """Assemble the loop at independent coordinates ``q`` (shape ``(k,)``).

        Returns
        -------
        ReducedKinematics
            ``qt``, ``J``, ``G`` and ``J_d^+`` at ``q``. The last 8 solutions are cached:
            a repeated ``q`` costs a dictionary look-up.

        Raises
        ------
        ConfigurationOutOfRangeError
            The loop cannot close at ``q`` (on the branch followed from the reference
            assembly), it is at a singular configuration, or a dependent joint would leave
            its limits (when ``check_limits``).
        """
        return self.solve_unchecked(as_vector("q", q, self.k))

    def solve_unchecked(self, q: np.ndarray) -> ReducedKinematics:
        """:meth:`solve` for a finite float64 ``q`` of shape ``(k,)`` (not validated)."""
        key = q.tobytes()
        cache = self._cache
        hit = cache.get(key)
        if hit is not None:
            cache.move_to_end(key)
            return hit
        last = next(reversed(cache.values())) if cache else None
        state = self._solve_fixed(self.reference_kinematics if last is None else last, q)
        if state is None:
            self.svd_solves += 1
            state = self._solve_svd(q, last)
        if self.check_limits:
            qd = state.qt[self.dependent]
            if (qd < self._dep_lower).any() or (qd > self._dep_upper).any():
                self._check_dependent_limits(q, state.qt)
        cache[key] = state
        if len(cache) > _CACHE_SIZE:
            cache.popitem(last=False)
        return state

    def _solve_svd(self, q: np.ndarray, last: ReducedKinematics | None) -> ReducedKinematics:
        """Solve by the SVD route with continuation (see the module docstring)."""
        state = None
        starts = (
            [self.reference_kinematics] if last is None else [last, self.reference_kinematics]
        )
        reason = ""
        for start in starts:
            state, reason = self._continue(start, q)
            if state is not None:
                break
        if state is None:
            raise ConfigurationOutOfRangeError(
                q.copy(),
                f"{reason}; independent joints {self.independent_names} = "
                f"{np.round(np.rad2deg(q), 3).tolist()} deg if revolute",
            )
        return state

    def _check_dependent_limits(self, q: np.ndarray, qt: np.ndarray) -> None:
        margin = 1e-9
        bad = [
            f"dependent joint {self.joint_names[i]!r} would be at {math.degrees(qt[i]):.3f} "
            f"deg ({qt[i]:.6f} rad), outside its limits [{math.degrees(self.lower[i]):.3f}, "
            f"{math.degrees(self.upper[i]):.3f}] deg"
            for i in self.dependent
            if qt[i] < self.lower[i] - margin or qt[i] > self.upper[i] + margin
        ]
        if bad:
            raise ConfigurationOutOfRangeError(q.copy(), "; ".join(bad))

    def is_reachable(self, q: np.ndarray) -> bool:
        """Whether :meth:`solve` succeeds at ``q`` (shape ``(k,)``; does not raise)."""
        try:
            self.solve(q)
        except ConfigurationOutOfRangeError:
            return False
        return True

    def velocity_product(
        self, kin: ReducedKinematics, v: np.ndarray, w: np.ndarray
    ) -> np.ndarray:
        """``Gdot(v) w`` (shape ``(n,)``), ``Gdot = dG/dt`` along ``vt = G v``.

        ``kin`` from :meth:`solve`; ``v, w`` have shape ``(k,)``; with both in rad/s the
        result is in rad/s^2.
        """
        Jdot = self.jacobian_time_variation(kin.qt, kin.G @ v)
        out = np.zeros(self.n)
        out[self.dependent] = -kin.Jd_pinv @ (Jdot @ (kin.G @ w))
        return out

    def velocity_product_unchecked(self, kin: ReducedKinematics, vt: np.ndarray) -> np.ndarray:
        """``Gdot(v) v`` for ``vt = G v`` (float64 ``(n,)``, not validated), shape ``(n,)``.

        From the drift: ``Gdot(v) v = -E_d^T K Jdot(vt) vt`` with ``Jdot(vt) vt`` the
        classical acceleration of ``p_A - p_B`` at zero joint acceleration (one kinematics
        pass; equal to :meth:`velocity_product` with ``w = v`` to rounding).
        """
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, kin.qt, vt, self._zero_n)
        acc = pin.getFrameClassicalAcceleration
        if len(self._point_frames) == 1 and not self.mimic:
            ((a, b),) = self._point_frames
            drift = acc(model, data, a, _LWA).linear - acc(model, data, b, _LWA).linear
        else:  # the mimic rows are linear: no drift
            drift = np.concatenate([*(acc(model, data, a, _LWA).linear
                                      - acc(model, data, b, _LWA).linear
                                      for a, b in self._point_frames),
                                    np.zeros(len(self.mimic))])  # fmt: skip
        out = np.zeros(self.n)
        out[self.dependent] = -(kin.Jd_pinv @ drift)
        return out

    def velocity_map_derivative(self, kin: ReducedKinematics, v: np.ndarray) -> np.ndarray:
        """``Gdot(v) = dG/dt`` along ``vt = G v`` (1/s), shape ``(n, k)``.

        ``kin`` from :meth:`solve`; ``v`` has shape ``(k,)`` (rad/s).
        """
        Jdot = self.jacobian_time_variation(kin.qt, kin.G @ v)
        out = np.zeros((self.n, self.k))
        out[self.dependent, :] = -kin.Jd_pinv @ (Jdot @ kin.G)
        return out

    def copy(self) -> LoopReduction:
        """Return an independent copy (own Pinocchio data), same reference assembly."""
        new = object.__new__(LoopReduction)
        new.__dict__.update(self.__dict__)
        new.data = new.model.createData()
        new._cache = OrderedDict()
        return new
