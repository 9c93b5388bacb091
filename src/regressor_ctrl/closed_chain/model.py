r"""ClosedChainModel: a kinematic tree closed by loop closures, in independent coordinates.

With ``qt = phi(q)``, ``vt = G v``, ``at = G a + Gdot(v) v`` (see :mod:`.reduction`) and the
tree's dynamics ``H_t at + C_t(vt) vt + g_t = tau_t + J^T lambda``, projecting onto the
admissible motions (``G^T J^T = 0`` removes the constraint forces) gives

.. math::

    H_r &= G^T H_t G, \qquad
    C_r(q, v) = G^T \big(H_t \dot G(v) + C_t(G v)\, G\big), \qquad g_r = G^T g_t, \\
    Y_r(q, v, v_r, a_r) &= G^T\, Y_t\big(q_t,\ G v,\ G v_r,\ G a_r + \dot G(v) v_r\big),

with ``Y_r @ pi == H_r ar + C_r vr + g_r`` (+ ``G^T f(G v)`` for friction columns). The
reduced ``C_r`` is skew-consistent: ``dH_r/dt - 2 C_r = (Gdot^T H_t G - G^T H_t Gdot)
+ G^T (dH_t/dt - 2 C_t) G`` is skew-symmetric. It is moreover symmetric in its two
velocity arguments, ``C_r(q, x) y == C_r(q, y) x`` (``Gdot(x) y = -K Jdot(G x) G y`` with
``Jdot`` a Hessian, and the tree's Christoffel ``C_t`` is symmetric), so ``C_r`` is the
Christoffel matrix of ``H_r`` and the polarization identities (``docs/derivations.md``,
sections 1 and 3) hold for the
reduced system when the velocity product ``Gdot(x) x`` is put in the acceleration slot:
``Y_r = Y_r(q, 0, ar) + [Y_r(q, v + vr, 0) - Y_r(q, v - vr, 0)] / 4`` with
``Y_r(q, x, a) = G^T Y_pin(qt, G x, G a + Gdot(x) x)`` (tested). The actuated joints are
the independent ones, so the reduced torque is the motor torque: ``G^T E_i^T tau = tau``.

The parameters are the tree's (``parameters``, ``parameter_names``), so payloads, base
parameters and every parameterisation work unchanged.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import as_scalar, as_vector, bounded_limits
from ..dynamics.loading import LoadedUrdf, UrdfDocument, load_urdf, parse_urdf
from ..dynamics.mimic import MimicJoint
from ..dynamics.robot_model import RobotModel
from ..exceptions import ClosureError, InvalidInputError, ModelError
from .closure import LoopClosure, parse_loop_closures
from .reduction import LoopReduction, ReducedKinematics

__all__ = ["ClosedChainModel", "ConstraintDynamicsPlant"]


class ClosedChainModel:
    """A closed chain reduced to its independent (actuated) joints.

    Build it with :meth:`from_urdf` (a URDF with ``<loop_closure>`` elements),
    :func:`regressor_ctrl.load_model`, or :meth:`from_tree`. It has the interface of
    :class:`regressor_ctrl.dynamics.RobotModel` with ``nq == nv == k`` (the number of
    independent joints, in :attr:`joint_names` order), plus the maps to the tree
    (:meth:`tree_configuration`, :meth:`tree_velocity`, :meth:`tree_acceleration`,
    :meth:`velocity_map`) and a second dynamics path through Pinocchio's
    ``constraintDynamics`` (:meth:`constraint_forward_dynamics`,
    :meth:`constraint_plant`).

    Shapes and units: ``k`` independent coordinates (:attr:`nv`), ``n`` tree joints, ``p``
    parameters. ``q`` in rad (m for a prismatic joint), ``v, vr`` in rad/s (m/s),
    ``a, ar`` in rad/s^2 (m/s^2), torques in N.m (N); frame positions in m, world axes.

    Attributes
    ----------
    tree : RobotModel
        The spanning tree (its parameters are this model's).
    reduction : LoopReduction
        The closure kinematics.
    closures : tuple of LoopClosure
        The loop closures.
    """

    def __init__(self, tree: RobotModel, reduction: LoopReduction) -> None:
        self.tree = tree
        self.reduction = reduction
        self.closures: tuple[LoopClosure, ...] = reduction.closures
        self.name: str = getattr(tree, "name", "closed_chain")
        self._k = reduction.k
        self._constraint: tuple | None = None

    @classmethod
    def from_urdf(
        cls,
        urdf: str | os.PathLike | UrdfDocument,
        *,
        locked_joints: Sequence[str] = (),
        extra_columns: Iterable[str] = (),
        floating_base: bool = False,
        gravity: Any = None,
        independent_joints: Sequence[str] | None = None,
        reference: np.ndarray | None = None,
        check_limits: bool = True,
        check_physics: bool = True,
    ) -> ClosedChainModel:
        """Load a closed chain: a URDF tree with ``<loop_closure>`` elements.

        The spanning tree is a :class:`~regressor_ctrl.dynamics.RobotModel` whose mimic
        followers stay joints of the tree: their couplings are closed together with the
        loops (linear rows of the closure, :mod:`.reduction`).

        Parameters
        ----------
        urdf : str, os.PathLike or UrdfDocument
            Path, XML text, or a document from
            :func:`regressor_ctrl.dynamics.loading.parse_urdf`.
        locked_joints, extra_columns, floating_base, gravity
            As in :meth:`RobotModel.from_urdf <regressor_ctrl.dynamics.RobotModel.from_urdf>`.
        independent_joints, reference, check_limits
            As in :meth:`from_tree`.
        check_physics : bool
            Refuse physically impossible inertial data and zero joint axes, as
            :meth:`RobotModel.from_urdf <regressor_ctrl.dynamics.RobotModel.from_urdf>`.

        Raises
        ------
        ClosureError
            The URDF declares no ``<loop_closure>`` (load it with ``RobotModel.from_urdf``
            or :func:`regressor_ctrl.load_model`), or a closure is malformed.
        UrdfError, UnknownNameError, MimicJointError, ClosureNotSatisfiableError,
        UnderdeterminedClosureError
            See :meth:`RobotModel.from_urdf` and :class:`LoopReduction`.
        """
        doc = parse_urdf(urdf)
        if not doc.has_loop_closures:
            raise ClosureError(
                f"{doc.source!r} declares no <loop_closure>: it is a tree; load it with "
                "RobotModel.from_urdf(...) or regressor_ctrl.load_model(...)"
            )
        loaded = load_urdf(
            doc,
            locked_joints=locked_joints,
            floating_base=floating_base,
            check_physics=check_physics,
        )
        return cls.from_loaded(
            loaded,
            extra_columns=extra_columns,
            gravity=gravity,
            independent_joints=independent_joints,
            reference=reference,
            check_limits=check_limits,
        )

    @classmethod
    def from_loaded(
        cls,
        loaded: LoadedUrdf,
        *,
        extra_columns: Iterable[str] = (),
        gravity: Any = None,
        name: str | None = None,
        independent_joints: Sequence[str] | None = None,
        reference: np.ndarray | None = None,
        check_limits: bool = True,
    ) -> ClosedChainModel:
        """Close a URDF loaded by :func:`~regressor_ctrl.dynamics.loading.load_urdf`.

        The closures are read from the parsed document (``loaded.document.root``), so
        the file is parsed once; see :meth:`from_urdf`.
        """
        tree = RobotModel.from_loaded(
            loaded, extra_columns=extra_columns, gravity=gravity, name=name, reduce_mimic=False
        )
        root = loaded.document.root if loaded.document is not None else loaded.xml_text
        return cls.from_tree(
            tree,
            parse_loop_closures(root),
            independent_joints=independent_joints,
            reference=reference,
            check_limits=check_limits,
            mimic=loaded.mimic,
        )

    @classmethod
    def from_tree(
        cls,
        tree: RobotModel,
        closures: Sequence[LoopClosure],
        *,
        independent_joints: Sequence[str] | None = None,
        reference: np.ndarray | None = None,
        check_limits: bool = True,
        mimic: Sequence[MimicJoint] = (),
    ) -> ClosedChainModel:
        """Close ``tree`` with ``closures``.

        Parameters
        ----------
        tree : RobotModel
            The spanning tree (1-DoF joints, ``nq == nv``).
        closures : sequence of LoopClosure
            From :func:`~regressor_ctrl.closed_chain.parse_loop_closures`.
        independent_joints : sequence of str, optional
            Override the joints declared in the closures (order of ``q``).
        reference : array_like, shape (tree.nv,), optional
            Tree configuration selecting the assembly branch (default: mid-limits).
        check_limits : bool
            Reject configurations where a dependent joint leaves its limits (default).
        mimic : sequence of MimicJoint
            Mimic couplings of the tree (its followers free), closed with the loops.

        Raises
        ------
        UnknownNameError, UnsupportedJointError, ClosureNotSatisfiableError,
        UnderdeterminedClosureError, ClosureError
            See :class:`~regressor_ctrl.closed_chain.LoopReduction`.
        """
        reduction = LoopReduction(
            tree.pinocchio_model,
            closures,
            independent_joints=independent_joints,
            reference=reference,
            check_limits=check_limits,
            mimic=mimic,
        )
        return cls(tree, reduction)

    def __repr__(self) -> str:
        return (
            f"ClosedChainModel({self.name!r}, independent={self.joint_names}, "
            f"dependent={self.dependent_joint_names}, n_params={self.n_params})"
        )

    # --- sizes and names ------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Number of independent coordinates ``k``."""
        return self._k

    @property
    def nv(self) -> int:
        """Number of degrees of freedom ``k`` (= :attr:`nq`)."""
        return self._k

    @property
    def joint_names(self) -> list[str]:
        """Independent (actuated) joints, in the order of ``q``."""
        return list(self.reduction.independent_names)

    @property
    def dof_names(self) -> list[str]:
        """Same as :attr:`joint_names` (1-DoF joints)."""
        return self.joint_names

    @property
    def dependent_joint_names(self) -> list[str]:
        """Joints solved from the closures."""
        return list(self.reduction.dependent_names)

    @property
    def tree_joint_names(self) -> list[str]:
        """All tree joints, in the order of ``qt``."""
        return list(self.reduction.joint_names)

    @property
    def link_names(self) -> list[str]:
        """The tree's link (body) names."""
        return list(self.tree.link_names)

    @property
    def frame_names(self) -> list[str]:
        """The tree's frame names."""
        return list(self.tree.frame_names)

    @property
    def pinocchio_model(self) -> pin.Model:
        """The tree's Pinocchio model (e.g. for a viewer: display ``tree_configuration``)."""
        return self.tree.pinocchio_model

    @property
    def pinocchio_data(self) -> pin.Data:
        """The tree's Pinocchio data."""
        return self.tree.pinocchio_data

    # --- parameters -------------------------------------------------------------------
    @property
    def n_params(self) -> int:
        """Number of parameters (the tree's)."""
        return self.tree.n_params

    @property
    def parameters(self) -> np.ndarray:
        """The tree's parameter vector ``pi``, shape ``(p,)``."""
        return self.tree.parameters

    @property
    def parameter_names(self) -> list[str]:
        """The tree's parameter names."""
        return self.tree.parameter_names

    @property
    def extra_columns(self) -> tuple[str, ...]:
        """The tree's extra parameter kinds (armature, friction)."""
        return tuple(getattr(self.tree, "extra_columns", ()))

    @property
    def regressor_path(self) -> str:
        """The tree's regressor path (``"fast"`` or ``"general"``)."""
        return getattr(self.tree, "regressor_path", "general")

    def with_parameters(
        self, pi: Any, *, check_physics: bool | None = None
    ) -> ClosedChainModel:
        """Return an independent copy whose tree has parameter vector ``pi`` (``(p,)``).

        ``check_physics`` as in :meth:`RobotModel.with_parameters
        <regressor_ctrl.dynamics.RobotModel.with_parameters>` (default: the tree's).
        """
        tree = self.tree.with_parameters(pi, check_physics=check_physics)
        return ClosedChainModel(tree, self.reduction.copy())

    # --- maps to the tree -------------------------------------------------------------
    def _kin(self, q: Any) -> ReducedKinematics:
        return self.reduction.solve(q)

    def _v(self, name: str, x: Any) -> np.ndarray:
        return as_vector(name, x, self._k)

    def tree_configuration(self, q: Any) -> np.ndarray:
        """Tree configuration ``qt = phi(q)`` (rad or m) with the loops closed, shape ``(n,)``.

        ``q`` has shape ``(k,)``.

        Raises
        ------
        ConfigurationOutOfRangeError
            The loop cannot close at ``q``, or a dependent joint leaves its limits.
        """
        return self._kin(q).qt.copy()

    def velocity_map(self, q: Any) -> np.ndarray:
        """``G(q) = dqt/dq`` with ``vt = G v``, shape ``(n, k)``; ``q`` shape ``(k,)``.

        Dimensionless between revolute joints (rad/s per rad/s); ``E_i G = I``.
        """
        return self._kin(q).G.copy()

    def tree_velocity(self, q: Any, v: Any) -> np.ndarray:
        """Tree velocity ``vt = G(q) v`` (rad/s or m/s), shape ``(n,)``; ``q, v`` ``(k,)``."""
        return self._kin(q).G @ self._v("v", v)

    def velocity_product(self, q: Any, v: Any, w: Any | None = None) -> np.ndarray:
        """``Gdot(v) w`` (default ``w = v``: the velocity-product term), shape ``(n,)``.

        ``q, v, w`` have shape ``(k,)``; with ``v, w`` in rad/s the result is in rad/s^2.
        """
        kin = self._kin(q)
        v = self._v("v", v)
        w = v if w is None else self._v("w", w)
        return self.reduction.velocity_product(kin, v, w)

    def tree_acceleration(self, q: Any, v: Any, a: Any) -> np.ndarray:
        """Tree acceleration ``at = G a + Gdot(v) v`` (rad/s^2), shape ``(n,)``.

        ``q, v, a`` have shape ``(k,)``.
        """
        kin = self._kin(q)
        v, a = self._v("v", v), self._v("a", a)
        return kin.G @ a + self.reduction.velocity_product(kin, v, v)

    def closure_residual(self, q_tree: Any) -> np.ndarray:
        """``Phi(qt)``: gap between the closure points (m), shape ``(3 * n_closures,)``.

        Followed by one row ``q_f - mult q_l - o`` per mimic coupling (rad or m), if any.

        ``q_tree`` is a tree configuration, shape ``(n,)`` (rad or m).
        """
        return self.reduction.closure_residual(as_vector("q_tree", q_tree, self.reduction.n))

    # --- dynamics ---------------------------------------------------------------------
    def regressor(self, q: Any, v: Any, vr: Any, ar: Any) -> np.ndarray:
        """Reduced Slotine-Li regressor, shape ``(k, p)`` (N.m per unit parameter).

        ``Y_r = G^T Y_t(qt, G v, G vr, G ar + Gdot(v) vr)``, so that
        ``Y_r @ pi == H_r ar + C_r(q, v) vr + g_r``. ``q, v, vr, ar`` have shape ``(k,)``
        (rad, rad/s, rad/s, rad/s^2); columns in the order of :attr:`parameter_names`.
        """
        kin = self._kin(q)
        v, vr, ar = self._v("v", v), self._v("vr", vr), self._v("ar", ar)
        G = kin.G
        gdot_vr = self.reduction.velocity_product(kin, v, vr)
        Yt = self.tree.regressor(kin.qt, G @ v, G @ vr, G @ ar + gdot_vr)
        return G.T @ Yt

    def mass_matrix(self, q: Any) -> np.ndarray:
        """``H_r = G^T H_t G`` (kg.m^2), shape ``(k, k)``, symmetric positive definite.

        ``q`` has shape ``(k,)``.
        """
        kin = self._kin(q)
        Hr = kin.G.T @ self.tree.mass_matrix(kin.qt) @ kin.G
        return 0.5 * (Hr + Hr.T)

    def coriolis_matrix(self, q: Any, v: Any) -> np.ndarray:
        """``C_r = G^T (H_t Gdot(v) + C_t(G v) G)`` (kg.m^2/s), shape ``(k, k)``.

        Skew-consistent (``dH_r/dt - 2 C_r`` skew-symmetric); ``q, v`` shape ``(k,)``.
        """
        kin = self._kin(q)
        v = self._v("v", v)
        Gdot = self.reduction.velocity_map_derivative(kin, v)
        Ht = self.tree.mass_matrix(kin.qt)
        Ct = self.tree.coriolis_matrix(kin.qt, kin.G @ v)
        return kin.G.T @ (Ht @ Gdot + Ct @ kin.G)

    def gravity(self, q: Any) -> np.ndarray:
        """Gravity torque ``g_r = G^T g_t`` (N.m), shape ``(k,)``; ``q`` shape ``(k,)``."""
        kin = self._kin(q)
        return kin.G.T @ self.tree.gravity(kin.qt)

    def friction(self, v: Any, q: Any | None = None) -> np.ndarray:
        """``G^T f_t(G v)`` (tree friction columns, N.m), shape ``(k,)``; needs ``q``.

        ``v, q`` have shape ``(k,)``; zero when the tree has no friction columns.

        Raises
        ------
        InvalidInputError
            If ``q`` is not given (the friction of dependent joints depends on ``G(q)``).
        """
        if q is None:
            raise InvalidInputError(
                "ClosedChainModel.friction(v, q) needs q: dependent joints move with G(q) v"
            )
        kin = self._kin(q)
        friction = getattr(self.tree, "friction", None)
        if friction is None:
            return np.zeros(self._k)
        return kin.G.T @ friction(kin.G @ self._v("v", v))

    def inverse_dynamics(self, q: Any, v: Any, a: Any) -> np.ndarray:
        """Motor torques ``tau = H_r a + C_r v + g_r`` (N.m or N), shape ``(k,)``.

        Equals ``regressor(q, v, v, a) @ parameters`` (computed as
        ``G^T ID_t(qt, G v, G a + Gdot(v) v)``).
        """
        kin = self._kin(q)
        v, a = self._v("v", v), self._v("a", a)
        at = kin.G @ a + self.reduction.velocity_product(kin, v, v)
        return kin.G.T @ self.tree.inverse_dynamics(kin.qt, kin.G @ v, at)

    def forward_dynamics(self, q: Any, v: Any, tau: Any) -> np.ndarray:
        """Independent accelerations ``a = H_r^-1 (tau - C_r v - g_r)`` (rad/s^2).

        ``q, v, tau`` have shape ``(k,)`` (rad, rad/s, N.m); returns shape ``(k,)``.
        """
        q, v, tau = self._v("q", q), self._v("v", v), self._v("tau", tau)
        return self.forward_dynamics_unchecked(q, v, tau)

    def forward_dynamics_unchecked(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        """:meth:`forward_dynamics` for float64 ``(k,)`` arrays, not validated.

        The simulator's inner loop: the same equations with the tree's unchecked kernels.
        """
        red, tree = self.reduction, self.tree
        kin = red.solve_unchecked(q)
        G, qt = kin.G, kin.qt
        GT = G.T
        vt = G @ v
        idyn = getattr(tree, "inverse_dynamics_unchecked", tree.inverse_dynamics)
        mass = getattr(tree, "mass_matrix_unchecked", tree.mass_matrix)
        rhs = tau - GT @ idyn(qt, vt, red.velocity_product_unchecked(kin, vt))
        Hr = GT @ mass(qt) @ G
        if self._k == 2:  # symmetrised 2x2 solve by Cramer's rule (H_r is SPD)
            (h00, h01), (h10, h11) = Hr.tolist()
            h01 = 0.5 * (h01 + h10)
            r0, r1 = rhs.tolist()
            det = h00 * h11 - h01 * h01
            return np.array([(h11 * r0 - h01 * r1) / det, (h00 * r1 - h01 * r0) / det])
        return np.linalg.solve(0.5 * (Hr + Hr.T), rhs)

    # --- constraint dynamics (second, independent path) -------------------------------
    def _constraint_setup(self) -> tuple:
        if self._constraint is None:
            pm = self.tree.pinocchio_model
            red = self.reduction
            cmodels = pin.StdVec_RigidConstraintModel()
            for fa, fb in red._point_frames:
                A, B = red.model.frames[fa], red.model.frames[fb]
                cmodels.append(
                    pin.RigidConstraintModel(
                        pin.ContactType.CONTACT_3D,
                        pm,
                        A.parentJoint,
                        A.placement,
                        B.parentJoint,
                        B.placement,
                        pin.ReferenceFrame.LOCAL,
                    )
                )
            cdatas = pin.StdVec_RigidConstraintData()
            for cm in cmodels:
                cdatas.append(cm.createData())
            data = pm.createData()
            pin.initConstraintDynamics(pm, data, cmodels, cdatas)
            self._constraint = (pm, data, cmodels, cdatas)
        return self._constraint

    def constraint_forward_dynamics(
        self,
        q: Any,
        v: Any,
        tau: Any,
        *,
        mu: float = 1e-8,
        max_iter: int = 50,
        return_tree: bool = False,
    ) -> np.ndarray:
        """Accelerations from Pinocchio's ``constraintDynamics`` on the closed tree.

        The tree state is ``(phi(q), G v)``, the motor torques act on the independent
        joints (``tau_t = E_i^T tau``, minus the tree's friction if it has friction
        columns), and each closure is a ``CONTACT_3D`` constraint between its two points.
        This path shares only the position solve and ``G`` with the reduced model.

        Parameters
        ----------
        q, v, tau : array_like, shape (k,)
            Independent state and motor torques.
        mu : float
            Proximal regularisation (> 0: a planar loop closed with CONTACT_3D has a
            redundant row, and ``mu = 0`` gives NaN). 1e-8..1e-6 is accurate to ~1e-9.
        max_iter : int
            Proximal iterations.
        return_tree : bool
            Return the tree accelerations ``at`` (shape ``(n,)``) instead of ``a``.

        Returns
        -------
        numpy.ndarray
            ``a`` (shape ``(k,)``) or ``at`` (shape ``(n,)``).
        """
        mu = as_scalar("mu", mu, positive=True)  # typically 1e-8..1e-6
        q, v, tau = self._v("q", q), self._v("v", v), self._v("tau", tau)
        settings = pin.ProximalSettings(1e-12, float(mu), int(max_iter))
        return self._constraint_fd(q, v, tau, settings, return_tree)

    def _constraint_fd(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, settings: Any, return_tree: bool
    ) -> np.ndarray:
        """:meth:`constraint_forward_dynamics` for validated float64 ``(k,)`` arrays."""
        if self.reduction.mimic:
            raise ModelError(
                f"{self.name!r} couples mimic joints "
                f"({', '.join(m.follower for m in self.reduction.mimic)}), which "
                "Pinocchio's constraintDynamics cannot express; simulate it with "
                "dynamics='reduced'"
            )
        kin = self.reduction.solve_unchecked(q)
        pm, data, cmodels, cdatas = self._constraint_setup()
        vt = kin.G @ v
        tau_t = np.zeros(self.reduction.n)
        tau_t[self.reduction.independent] = tau
        friction = getattr(self.tree, "friction", None)
        if friction is not None:
            tau_t = tau_t - friction(vt)
        at = np.array(
            pin.constraintDynamics(pm, data, kin.qt, vt, tau_t, cmodels, cdatas, settings)
        )
        if not np.all(np.isfinite(at)):
            raise ModelError(
                f"constraintDynamics returned non-finite accelerations (mu = {settings.mu}); "
                "raise mu (1e-8..1e-6)"
            )
        return at if return_tree else at[self.reduction.independent]

    def constraint_plant(self, *, mu: float = 1e-8) -> ConstraintDynamicsPlant:
        """Return this model with :meth:`forward_dynamics` from ``constraintDynamics``.

        For the simulator's ``"constraint"`` plant: an independent dynamics path.
        """
        return ConstraintDynamicsPlant(self, mu=mu)

    # --- kinematics -------------------------------------------------------------------
    def frame_position(self, q: Any, frame: str) -> np.ndarray:
        """World position of a tree frame with the loops closed, shape ``(3,)`` (m).

        ``q`` has shape ``(k,)``; ``frame`` is a name in :attr:`frame_names`.
        """
        return self.tree.frame_position(self._kin(q).qt, frame)

    def frame_jacobian(self, q: Any, frame: str) -> np.ndarray:
        """``J_t(qt) G(q)``: frame origin velocity in world axes, shape ``(3, k)``.

        Linear rows, LOCAL_WORLD_ALIGNED (m/s per rad/s); ``q`` shape ``(k,)``.
        """
        kin = self._kin(q)
        return self.tree.frame_jacobian(kin.qt, frame) @ kin.G

    def frame_jacobian_dot_v(self, q: Any, v: Any, frame: str) -> np.ndarray:
        """``d/dt(J_t G) v = Jdot_t(vt) vt + J_t Gdot(v) v``, shape ``(3,)`` (m/s^2).

        ``q, v`` have shape ``(k,)``; ``vt = G v``.
        """
        kin = self._kin(q)
        v = self._v("v", v)
        vt = kin.G @ v
        return self.tree.frame_jacobian_dot_v(kin.qt, vt, frame) + self.tree.frame_jacobian(
            kin.qt, frame
        ) @ self.reduction.velocity_product(kin, v, v)

    def frame_jacobian_dot(self, q: Any, v: Any, frame: str) -> np.ndarray:
        """``d/dt (J_t G) = Jdot_t(vt) G + J_t Gdot(v)``, shape ``(3, k)`` (m/s per rad).

        ``vt = G v``; ``Jdot_t`` is the tree's :meth:`RobotModel.frame_jacobian_dot` and
        ``Gdot(v) = dG/dt`` (:meth:`LoopReduction.velocity_map_derivative`, whose columns
        are ``velocity_product(kin, v, e_j)``). ``frame_jacobian_dot(q, v) @ v ==
        frame_jacobian_dot_v(q, v)``.
        """
        kin = self._kin(q)
        v = self._v("v", v)
        G, qt = kin.G, kin.qt
        Gdot = self.reduction.velocity_map_derivative(kin, v)
        Jdot_t = self.tree.frame_jacobian_dot(qt, G @ v, frame)
        return Jdot_t @ G + self.tree.frame_jacobian(qt, frame) @ Gdot

    # --- configurations ---------------------------------------------------------------
    def neutral_configuration(self) -> np.ndarray:
        """Independent coordinates of the reference assembly (rad or m), shape ``(k,)``."""
        return self.reduction.reference_kinematics.q.copy()

    def is_admissible(self, q: Any) -> bool:
        """Whether the loop closes at ``q`` (shape ``(k,)``) within the joint limits."""
        return self.reduction.is_reachable(q)

    def random_configuration(
        self, rng: np.random.Generator | int | None = None, *, max_tries: int = 1000
    ) -> np.ndarray:
        """Random admissible ``q`` (rad or m), shape ``(k,)``.

        The independent joints are drawn uniformly within their limits (``[-pi, pi]``
        when unlimited) until the loop closes with every dependent joint within limits.

        Raises
        ------
        ModelError
            If no admissible configuration is found in ``max_tries`` draws.
        """
        rng = np.random.default_rng(rng)
        red = self.reduction
        lo = red.lower[red.independent]
        hi = red.upper[red.independent]
        bounded = bounded_limits(lo, hi)
        lo = np.where(bounded, lo, -np.pi)
        hi = np.where(bounded, hi, np.pi)
        for _ in range(max_tries):
            q = rng.uniform(lo, hi)
            if red.is_reachable(q):
                return q
        raise ModelError(
            f"no admissible configuration of {self.name!r} found in {max_tries} random "
            "draws within the independent joints' limits; check the joint limits"
        )


class ConstraintDynamicsPlant:
    """A :class:`ClosedChainModel` whose forward dynamics use ``constraintDynamics``.

    Everything but :meth:`forward_dynamics` is the wrapped model's (attribute access is
    delegated), so it can stand in for the model as a simulation plant.
    """

    def __init__(self, model: ClosedChainModel, *, mu: float = 1e-8) -> None:
        mu = as_scalar("mu", mu, positive=True)  # typically 1e-8..1e-6
        self.model = model
        self.mu = float(mu)
        self._settings: Any = None

    def __getattr__(self, name: str) -> Any:
        if name == "model":  # not yet set (e.g. during unpickling)
            raise AttributeError(name)
        return getattr(self.model, name)

    def __repr__(self) -> str:
        return f"ConstraintDynamicsPlant({self.model!r}, mu={self.mu})"

    @property
    def nq(self) -> int:
        """Number of independent coordinates."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Number of degrees of freedom."""
        return self.model.nv

    @property
    def n_params(self) -> int:
        """Number of parameters."""
        return self.model.n_params

    @property
    def parameters(self) -> np.ndarray:
        """The wrapped model's parameters."""
        return self.model.parameters

    @property
    def parameter_names(self) -> list[str]:
        """The wrapped model's parameter names."""
        return self.model.parameter_names

    # The DynamicsModel members other than forward_dynamics, spelled out (not only through
    # __getattr__) so that isinstance(plant, DynamicsModel) holds on Python >= 3.12 too.
    def regressor(self, q: Any, v: Any, vr: Any, ar: Any) -> np.ndarray:
        """Return the wrapped model's Slotine-Li regressor, shape ``(k, p)``."""
        return self.model.regressor(q, v, vr, ar)

    def mass_matrix(self, q: Any) -> np.ndarray:
        """Return the wrapped model's reduced inertia matrix, shape ``(k, k)``."""
        return self.model.mass_matrix(q)

    def coriolis_matrix(self, q: Any, v: Any) -> np.ndarray:
        """Return the wrapped model's reduced Coriolis matrix, shape ``(k, k)``."""
        return self.model.coriolis_matrix(q, v)

    def gravity(self, q: Any) -> np.ndarray:
        """Return the wrapped model's reduced gravity torque, shape ``(k,)`` (N.m)."""
        return self.model.gravity(q)

    def forward_dynamics(self, q: Any, v: Any, tau: Any) -> np.ndarray:
        """Independent accelerations from ``constraintDynamics`` (rad/s^2), shape ``(k,)``.

        ``q, v, tau`` have shape ``(k,)`` (rad, rad/s, N.m).
        """
        return self.model.constraint_forward_dynamics(q, v, tau, mu=self.mu)

    def forward_dynamics_unchecked(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        """:meth:`forward_dynamics` for float64 ``(k,)`` arrays, not validated."""
        settings = self._settings
        if settings is None:
            settings = self._settings = pin.ProximalSettings(1e-12, self.mu, 50)
        return self.model._constraint_fd(q, v, tau, settings, False)

    def with_parameters(
        self, pi: Any, *, check_physics: bool | None = None
    ) -> ConstraintDynamicsPlant:
        """Return the same plant for the model with parameters ``pi`` (checked as there)."""
        model = self.model.with_parameters(pi, check_physics=check_physics)
        return ConstraintDynamicsPlant(model, mu=self.mu)
