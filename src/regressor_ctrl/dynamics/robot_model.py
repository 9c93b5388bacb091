r"""RobotModel: a kinematic tree from a URDF with its exact Slotine-Li regressor.

Dynamics, in SI units and radians (``q`` shape ``(nq,)``, ``v``, ``vr``, ``ar``, ``tau``
shape ``(nv,)``):

.. math::  H(q) \dot v + C(q, v) v + g(q) + f(v) = \tau

with ``H`` from ``pinocchio.crba`` (including the rotor inertia ``model.armature``), ``C``
from ``pinocchio.computeCoriolisMatrix`` (skew-consistent), ``g`` from
``pinocchio.computeGeneralizedGravity`` and friction ``f(v) = fv * v + fc * phi(v)`` when
the model carries the friction columns (see :mod:`.extra_terms`). The parameter vector

    pi = [phi_1, ..., phi_N, armature (nv), fv (nv), fc (nv)]

stacks the bodies' 10-vectors (see :mod:`.inertial`) and the extra columns requested
(each optional, in this order). Always:

- ``regressor(q, v, vr, ar) @ parameters == H(q) ar + C(q, v) vr + g(q) + f(v)``;
- ``regressor(q, v, v, a) @ parameters == inverse_dynamics(q, v, a)``.

Pinocchio's ``rnea``/``crba`` include ``model.armature`` but its regressor does not, so a
model with nonzero armature must be built with ``extra_columns=("armature",)`` (otherwise
:class:`~regressor_ctrl.exceptions.ModelError` is raised); URDF files carry no armature.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import as_flag, as_vector, bounded_limits
from .._warn import warn_user
from ..accel import SlotineLiKernel, slotine_li_kernel
from ..exceptions import (
    InvalidInputError,
    MissingInertiaWarning,
    ModelError,
    PlaceholderInertiaWarning,
    UnknownNameError,
)
from .consistency import check_model, check_parameters
from .coordinates import angle_coordinates
from .extra_terms import coulomb_phi, extra_parameter_names, normalize_extra_columns
from .inertial import (
    N_INERTIAL,
    body_names,
    inertial_parameter_names,
    massless_bodies,
    model_inertial_parameters,
    set_model_inertial_parameters,
)
from .loading import (
    LoadedUrdf,
    UrdfDocument,
    load_example_robot_data,
    load_urdf,
    parse_urdf,
    placeholder_inertia_links,
)
from .mimic import MimicCoupling, MimicJoint
from .slotine_li import SlotineLiRegressor

__all__ = ["RobotModel"]

_F64 = np.dtype(np.float64)
# Frame types tried in order when a name is shared (see RobotModel.frame_id).
_FRAME_PREFERENCE = (
    pin.FrameType.BODY,
    pin.FrameType.FIXED_JOINT,
    pin.FrameType.JOINT,
    pin.FrameType.OP_FRAME,
    pin.FrameType.SENSOR,
)
_NDARRAY = np.ndarray
_JTR = pin.computeJointTorqueRegressor
_mul, _add, _sub = np.multiply, np.add, np.subtract
_isfinite = math.isfinite


class RobotModel:
    """A fixed- or floating-base kinematic tree with its Slotine-Li regressor.

    Build it with :meth:`from_urdf`, :meth:`from_example_robot_data` or
    :meth:`from_pinocchio`. Instances are treated as immutable: :meth:`with_parameters`
    returns an independent copy; do not modify :attr:`pinocchio_model` in place.

    Continuous joints take one unbounded angle (rad) each, like revolute joints:
    :attr:`pinocchio_model` has them as revolute joints without position limits (see
    :mod:`.coordinates`), so a tree of 1-DoF joints has ``nq == nv``.

    Attributes
    ----------
    pinocchio_model : pinocchio.Model
        The tree (read-only by convention), continuous joints as unlimited revolute ones.
    continuous_joints : tuple of str
        The joints that are continuous in the source (one angle each, rad).
    pinocchio_data : pinocchio.Data
        Work data used by every method.
    name : str
        Robot name.
    extra_columns : tuple of str
        The extra parameter kinds, subset of ``("armature", "viscous", "coulomb")``.
    urdf_path : pathlib.Path or None
        The URDF file the model was loaded from (:meth:`from_urdf` with a path,
        :meth:`from_example_robot_data`); ``None`` for an XML string or a Pinocchio model.
    urdf_xml : str or None
        The text of that URDF (also for an XML string); ``None`` for
        :meth:`from_pinocchio`. Kept by :meth:`with_parameters` and
        :func:`~regressor_ctrl.dynamics.add_payload` (then the file's ``<inertial>`` values
        are no longer the model's, its kinematics and shapes still are); read by the
        viewer for the ``<visual>`` shapes.
    check_physics : bool
        Whether the inertial data were checked for physical consistency when the model
        was built (``check_physics=`` of the constructors; see :mod:`.consistency`).
    """

    def __init__(
        self,
        model: pin.Model,
        *,
        extra_columns: Iterable[str] = (),
        name: str | None = None,
        urdf_path: str | os.PathLike | None = None,
        urdf_xml: str | None = None,
        continuous_joints: Sequence[str] = (),
        mimic: Sequence[MimicJoint] = (),
        check_physics: bool = True,
    ):
        if not isinstance(model, pin.Model):
            raise ModelError(f"expected a pinocchio.Model, got {type(model).__name__}")
        #: Whether the model's inertial data were checked for physical consistency at
        #: load (:mod:`.consistency`); the default of :meth:`with_parameters`.
        self.check_physics = as_flag("check_physics", check_physics)
        if name is not None and not isinstance(name, str):
            raise InvalidInputError(f"name must be a str or None, got {type(name).__name__}")
        # continuous joints, (cos, sin) in Pinocchio, become one unbounded angle each
        # (see .coordinates and docs/coordinates.md)
        model, converted = angle_coordinates(model)
        #: Joints that are continuous in the source (URDF or Pinocchio model) and take
        #: one unbounded angle (rad) each here.
        self.continuous_joints: tuple[str, ...] = tuple(continuous_joints) + tuple(converted)
        self.urdf_path: Path | None = None if urdf_path is None else Path(urdf_path)
        self.mjcf_path: Path | None = None  # set by from_mjcf
        self.urdf_xml: str | None = urdf_xml
        self.pinocchio_model = model
        self.pinocchio_data = model.createData()
        self.name = name if name is not None else (model.name or "robot")
        self.extra_columns = normalize_extra_columns(extra_columns)
        if "armature" not in self.extra_columns and np.any(model.armature != 0.0):
            raise ModelError(
                f"model {self.name!r} has nonzero rotor inertia (model.armature = "
                f"{np.asarray(model.armature).tolist()}), which pinocchio's regressor omits; "
                'build it with extra_columns=("armature",) so that the regressor and the '
                "dynamics agree, or zero model.armature"
            )
        self._sl = SlotineLiRegressor(model, self.pinocchio_data)
        self.regressor_path = "fast" if self._sl.fast_valid else "general"
        # mimic followers are joints of the tree, reduced by the constant map of .mimic
        self._mimic = MimicCoupling(model, mimic) if mimic else None
        if self._mimic is not None and not self._mimic.followers:
            self._mimic = None
        #: The mimic couplings reduced in this model: each follower with its ultimate
        #: leader, ``q_follower = multiplier * q_leader + offset`` (empty without).
        self.mimic_joints: tuple[MimicJoint, ...] = (
            () if self._mimic is None else tuple(self._mimic.followers.values())
        )
        self._nq_t, self._nv_t = model.nq, model.nv
        kept = range(1, model.njoints) if self._mimic is None else self._mimic.kept_joints
        self._nq = model.nq if self._mimic is None else self._mimic.nq
        self._nv = model.nv if self._mimic is None else self._mimic.nv
        self._nb = model.njoints - 1
        self._n_inertial = N_INERTIAL * self._nb
        self._joint_names = [model.names[j] for j in kept]
        tree_dofs: list[str] = []
        for j in range(1, model.njoints):
            nvj = model.joints[j].nv
            jn = model.names[j]
            tree_dofs += [jn] if nvj == 1 else [f"{jn}[{k}]" for k in range(nvj)]
        self._dof_names = (
            tree_dofs if self._mimic is None else [tree_dofs[i] for i in self._mimic.kept_v]
        )
        self._link_names = body_names(model)
        extra_values = {
            "armature": np.array(model.armature, dtype=np.float64),
            "viscous": np.array(model.damping, dtype=np.float64),
            "coulomb": np.array(model.friction, dtype=np.float64),
        }
        self._parameters = np.concatenate(
            [model_inertial_parameters(model)] + [extra_values[k] for k in self.extra_columns]
        )
        self._parameters.setflags(write=False)
        # extra columns belong to every tree DoF (a follower's rotor and friction too)
        self._parameter_names = inertial_parameter_names(self._link_names) + (
            extra_parameter_names(self.extra_columns, tree_dofs)
        )
        self._n_params = self._parameters.shape[0]
        self._col = {
            k: self._n_inertial + i * self._nv_t for i, k in enumerate(self.extra_columns)
        }
        self._viscous = extra_values["viscous"] if "viscous" in self.extra_columns else None
        self._coulomb = extra_values["coulomb"] if "coulomb" in self.extra_columns else None
        self._dofs = np.arange(self._nv_t)
        self._frame_names = [f.name for f in model.frames]
        self._frame_ids: dict[str, int] = {}  # frame_id of names resolved before
        # hot-path constants of regressor(), one attribute (None: no hot path): the two
        # models, the data, zero acceleration, 1/4 as a vector (an array-array multiply
        # is cheaper than array-scalar; the product is bit-identical) and two work
        # vectors (Pinocchio copies its inputs, so they are free again after each call)
        hot = (
            self._sl.fast_valid
            and not self.extra_columns
            and self._nq == self._nv
            and self._mimic is None
        )
        self._shape = (self._nv,)
        nv = self._nv
        self._fast = (
            (model, self.pinocchio_data, self._sl.model_no_gravity, np.zeros(nv),
             np.full(nv, 0.25), np.empty(nv), np.empty(nv))
            if hot
            else None
        )  # fmt: skip
        # the compiled kernel of the same two calls (regressor_ctrl.accel), when built
        self._kernel = slotine_li_kernel(model, self._sl.model_no_gravity) if hot else None

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_urdf(
        cls,
        urdf: str | os.PathLike | UrdfDocument,
        *,
        locked_joints: Sequence[str] = (),
        extra_columns: Iterable[str] = (),
        floating_base: bool = False,
        gravity: Any = None,
        check_physics: bool = True,
    ) -> RobotModel:
        """Load a kinematic tree from a URDF file or XML string.

        Mimic joints are reduced (:mod:`.mimic`); continuous joints are angles. A URDF
        with ``<loop_closure>`` elements is a closed chain: load it with
        :func:`regressor_ctrl.load_model` (which returns the right class) or
        ``regressor_ctrl.closed_chain.ClosedChainModel.from_urdf``.

        Parameters
        ----------
        urdf : str, os.PathLike or UrdfDocument
            Path to a ``.urdf`` file, the URDF text (a string starting with ``<``), or a
            document parsed by :func:`.loading.parse_urdf`.
        locked_joints : sequence of str
            Joints to lock at their neutral position (a mimic leader locks its followers).
        extra_columns : iterable of str
            Subset of ``("armature", "viscous", "coulomb")`` (see :mod:`.extra_terms`).
        floating_base : bool
            Add a free-flyer root joint ``"root_joint"`` (6 DoF, general regressor path).
        gravity : array_like, shape (3,), optional
            Gravity in the world frame (m/s^2); default ``(0, 0, -9.81)``.
        check_physics : bool
            Refuse physically impossible inertial data and zero joint axes
            (:mod:`.consistency`, ``docs/physical_consistency.md``); default on.
            ``False`` loads the file as Pinocchio reads it (and :meth:`with_parameters`
            of the model then skips the check too).

        Returns
        -------
        RobotModel

        Raises
        ------
        UrdfError
            Missing file, malformed XML or invalid URDF.
        PhysicalConsistencyError
            Inertial data or axes no physical robot has (names the link and the numbers).
        ModelError
            The URDF declares ``<loop_closure>`` elements (the message says how to load it).
        UnknownNameError
            Unknown joint in ``locked_joints``.
        MimicJointError
            A mimic follower locked alone, or one whose leader is not a moving joint.
        UnsupportedJointError
            A joint type outside those of :mod:`.slotine_li`.
        """
        doc = parse_urdf(urdf)
        if doc.has_loop_closures:
            raise ModelError(
                f"{doc.source!r} declares <loop_closure> elements: it is a closed chain, "
                "which RobotModel.from_urdf does not close; load it with "
                "regressor_ctrl.load_model(...) or ClosedChainModel.from_urdf(...)"
            )
        loaded = load_urdf(
            doc,
            locked_joints=locked_joints,
            floating_base=floating_base,
            check_physics=check_physics,
        )
        return cls.from_loaded(loaded, extra_columns=extra_columns, gravity=gravity)

    @classmethod
    def from_mjcf(
        cls,
        path: str | os.PathLike,
        *,
        locked_joints: Sequence[str] = (),
        extra_columns: Iterable[str] = (),
        floating_base: bool = False,
        gravity: Any = None,
        check_physics: bool = True,
    ) -> RobotModel:
        """Load a MuJoCo MJCF file with Pinocchio's MJCF parser (see :mod:`.mjcf`).

        The returned model remembers the file (``mjcf_path``), so that
        :meth:`regressor_ctrl.simulation.MujocoPlant.from_model` compiles the same file.

        Raises
        ------
        MjcfError
            Missing file, malformed XML, not MJCF, or rejected by Pinocchio.
        UnsupportedJointError
            A free joint without ``floating_base=True``; an equality-coupled joint left free.
        UnknownNameError
            Unknown joint in ``locked_joints``.
        PhysicalConsistencyError
            Inertial data or axes no physical robot has (``check_physics``, as in
            :meth:`from_urdf`).
        """
        from .mjcf import load_mjcf

        loaded = load_mjcf(
            path,
            locked_joints=locked_joints,
            floating_base=floating_base,
            check_physics=check_physics,
        )
        model = loaded.model
        if gravity is not None:
            model.gravity = pin.Motion(as_vector("gravity", gravity, 3), np.zeros(3))
        robot = cls(
            model,
            extra_columns=extra_columns,
            name=model.name or loaded.path.stem,
            check_physics=check_physics,
        )
        robot.mjcf_path = loaded.path
        return robot

    @classmethod
    def from_example_robot_data(
        cls,
        name: str,
        *,
        locked_joints: Sequence[str] | None = None,
        extra_columns: Iterable[str] = (),
        floating_base: bool | None = None,
        gravity: Any = None,
        check_physics: bool = True,
    ) -> RobotModel:
        """Load a robot of ``example-robot-data`` by name (e.g. "ur5", "panda").

        ``"panda"`` has its two finger joints locked by default (7 DoF, the arm people
        mean by "panda"); the second finger mimics the first, so ``locked_joints=()``
        gives 8 DoF (one coordinate for both fingers), and locking the follower
        ``panda_finger_joint2`` alone raises :class:`MimicJointError`. See
        :func:`.loading.load_example_robot_data`.

        Raises
        ------
        UnknownRobotError
            Unknown name (the message lists the available robots).
        """
        loaded = load_example_robot_data(
            name,
            locked_joints=locked_joints,
            floating_base=floating_base,
            check_physics=check_physics,
        )
        return cls.from_loaded(loaded, extra_columns=extra_columns, gravity=gravity, name=name)

    @classmethod
    def from_pinocchio(
        cls,
        model: pin.Model,
        *,
        extra_columns: Iterable[str] = (),
        name: str | None = None,
        check_physics: bool = True,
    ) -> RobotModel:
        """Wrap a copy of a Pinocchio model (built depth-first, as ``addJoint`` requires).

        Parameters
        ----------
        model : pinocchio.Model
            The kinematic tree, SI units (m, kg, kg.m^2; ``model.gravity`` in m/s^2,
            default ``(0, 0, -9.81)``). It is copied; later changes to it do not affect
            the returned model. Nonzero ``model.armature`` requires
            ``extra_columns=("armature",)``.
        extra_columns : iterable of str
            Subset of ``("armature", "viscous", "coulomb")``: per-DoF columns appended to
            the regressor, valued from ``model.armature`` (kg.m^2 or kg),
            ``model.damping`` (N.m.s/rad or N.s/m) and ``model.friction`` (N.m or N)
            (see :mod:`.extra_terms`).
        name : str, optional
            Robot name (default: ``model.name``, else ``"robot"``).
        check_physics : bool
            Refuse bodies no rigid body can be and zero joint axes (:mod:`.consistency`);
            default on.

        Returns
        -------
        RobotModel
            ``nq = model.nq``, ``nv = model.nv``, ``n_params = 10 (model.njoints - 1)``
            plus ``nv`` per extra column kind.

        Raises
        ------
        ModelError
            ``model`` is not a ``pinocchio.Model``, or has nonzero armature without the
            ``"armature"`` column.
        UnsupportedJointError
            A joint type the regressor does not support.
        InvalidInputError
            An unknown extra column kind.
        PhysicalConsistencyError
            A body with negative mass, non-finite or impossible inertia, or a zero axis.
        """
        if not isinstance(model, pin.Model):
            raise ModelError(f"expected a pinocchio.Model, got {type(model).__name__}")
        robot = cls(
            model.copy(), extra_columns=extra_columns, name=name, check_physics=check_physics
        )
        if check_physics:
            check_model(robot.pinocchio_model, name or model.name or "pinocchio model")
        return robot

    @classmethod
    def from_loaded(
        cls,
        loaded: LoadedUrdf,
        *,
        extra_columns: Iterable[str] = (),
        gravity: Any = None,
        name: str | None = None,
        reduce_mimic: bool = True,
    ) -> RobotModel:
        """Build the model of a URDF loaded by :func:`.loading.load_urdf`.

        Parameters
        ----------
        loaded : LoadedUrdf
            The tree (it is used, not copied: load it for this model only).
        extra_columns, gravity, name
            As in :meth:`from_urdf` (``name`` defaults to the URDF's robot name).
        reduce_mimic : bool
            Reduce the free mimic couplings (default). ``False`` keeps the followers as
            independent joints: for a closed chain, which closes the couplings together
            with its loops (:meth:`ClosedChainModel.from_urdf`).
        """
        model = loaded.model
        if gravity is not None:
            model.gravity = pin.Motion(as_vector("gravity", gravity, 3), np.zeros(3))
        missing = massless_bodies(model)
        source = name if name is not None else loaded.source
        if missing:  # loads (the structure is usable), but cannot be simulated
            warn_user(MissingInertiaWarning(source, missing))
        if loaded.document is not None:
            static = {  # links welded to the world: their inertia never acts
                f.name
                for f in model.frames
                if f.type == pin.FrameType.BODY and f.parentJoint == 0
            }
            placeholders = [
                link
                for link in placeholder_inertia_links(loaded.document.root)
                if link not in static
            ]
            if placeholders:
                warn_user(PlaceholderInertiaWarning(source, placeholders))
        return cls(
            model,
            extra_columns=extra_columns,
            name=name,
            urdf_path=loaded.path,
            urdf_xml=loaded.xml_text,
            mimic=loaded.mimic if reduce_mimic else (),
            check_physics=loaded.check_physics,
        )

    # ------------------------------------------------------------------ descriptions
    @property
    def nq(self) -> int:
        """Size of the configuration vector ``q``."""
        return self._nq

    @property
    def nv(self) -> int:
        """Number of degrees of freedom (size of ``v``)."""
        return self._nv

    @property
    def joint_names(self) -> list[str]:
        """Joint names in the order of ``v`` (a multi-DoF joint appears once)."""
        return list(self._joint_names)

    @property
    def dof_names(self) -> list[str]:
        """One name per entry of ``v`` (``"joint[k]"`` for multi-DoF joints)."""
        return list(self._dof_names)

    @property
    def link_names(self) -> list[str]:
        """Name of the body moved by each joint (the prefix of its parameter names)."""
        return list(self._link_names)

    @property
    def frame_names(self) -> list[str]:
        """Every frame name accepted by the ``frame_*`` methods."""
        return list(self._frame_names)

    @property
    def parameters(self) -> np.ndarray:
        """Nominal parameter vector ``pi``, shape ``(p,)`` (read-only; SI units)."""
        return self._parameters

    @property
    def parameter_names(self) -> list[str]:
        """One name per entry of :attr:`parameters`, e.g. ``"panda_link3.Ixy"``."""
        return list(self._parameter_names)

    @property
    def n_params(self) -> int:
        """Number of parameters ``p``."""
        return self._n_params

    def __repr__(self) -> str:
        return (
            f"RobotModel({self.name!r}, nq={self._nq}, nv={self._nv}, "
            f"n_params={self._n_params}, path={self.regressor_path!r})"
        )

    # ------------------------------------------------------------------ validation
    def _q(self, q: Any) -> np.ndarray:
        """Validate ``q`` (shape ``(nq,)``) and return the TREE configuration."""
        q = as_vector("q", q, self._nq)
        if self._mimic is not None:
            q = self._mimic.tree_configuration(q)
        if self._nq_t != self._nv_t and not pin.isNormalized(self.pinocchio_model, q, 1e-6):
            raise InvalidInputError(
                "q is not a valid configuration: its unit quaternions / (cos, sin) pairs "
                "are not normalised; use pinocchio.normalize or random_configuration()"
            )
        return q

    def _v(self, name: str, x: Any) -> np.ndarray:
        """Validate a velocity-like vector (shape ``(nv,)``); return the tree's ``G x``."""
        x = as_vector(name, x, self._nv)
        return x if self._mimic is None else self._mimic.tree_velocity(x)

    def _reduce(self, x: np.ndarray) -> np.ndarray:
        """``G^T x`` for tree torques ``(nv_t,)`` or regressor rows ``(nv_t, p)``."""
        return x if self._mimic is None else self._mimic.reduce_torque(x)

    def _reduce_matrix(self, M: np.ndarray) -> np.ndarray:
        """``G^T M G`` for a tree matrix ``(nv_t, nv_t)``."""
        if self._mimic is None:
            return M
        G = self._mimic.G_v
        return G.T @ M @ G

    # ------------------------------------------------------------------ coordinates
    def tree_configuration(self, q: Any) -> np.ndarray:
        """Return the configuration of :attr:`pinocchio_model` at ``q``, ``(pinocchio nq,)``.

        ``q`` itself (a copy) without mimic joints; with them ``q_t = G q + o``: every
        follower where its coupling puts it (the viewer draws this).
        """
        return np.array(self._q(q))

    def velocity_map(self, q: Any = None) -> np.ndarray:
        """``G = dq_t/dq`` with ``v_t = G v``, shape ``(pinocchio nv, nv)`` (constant).

        The identity without mimic joints; ``q`` is accepted for symmetry with
        ``ClosedChainModel.velocity_map`` and ignored.
        """
        del q
        return np.eye(self._nv) if self._mimic is None else np.array(self._mimic.G_v)

    @property
    def position_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` limits of ``q`` (rad or m), each shape ``(nq,)``.

        The URDF's limits (``+-1.8e308`` where a joint has none: continuous joints and
        hand-built models); a mimic leader's range is narrowed to where every follower
        stays within its own limits.
        """
        lo, hi = self._tree_limits()
        if self._mimic is None:
            return lo, hi
        return lo[self._mimic.kept_q], hi[self._mimic.kept_q]

    def _tree_limits(self) -> tuple[np.ndarray, np.ndarray]:
        model = self.pinocchio_model
        lo = np.array(model.lowerPositionLimit, dtype=np.float64)
        hi = np.array(model.upperPositionLimit, dtype=np.float64)
        if self._mimic is None:
            return lo, hi
        for m in self._mimic.followers.values():
            iq_f = model.idx_qs[model.getJointId(m.follower)]
            iq_l = model.idx_qs[model.getJointId(m.leader)]
            if not bounded_limits(lo[iq_f], hi[iq_f]) or m.multiplier == 0:
                continue
            a, b = (lo[iq_f] - m.offset) / m.multiplier, (hi[iq_f] - m.offset) / m.multiplier
            a, b = min(a, b), max(a, b)
            leader_free = not bounded_limits(lo[iq_l], hi[iq_l])
            new_lo = a if leader_free else max(lo[iq_l], a)
            new_hi = b if leader_free else min(hi[iq_l], b)
            if new_lo < new_hi:  # an empty intersection keeps the leader's own range
                lo[iq_l], hi[iq_l] = new_lo, new_hi
        return lo, hi

    # ------------------------------------------------------------------ regressor
    @property
    def compiled_kernel(self) -> SlotineLiKernel | None:
        """The compiled regressor kernel this model uses (:mod:`regressor_ctrl.accel`).

        None when it is not built, ``REGRESSOR_CTRL_ACCEL=off`` (or
        :func:`regressor_ctrl.accel.disabled`) held when the model was created, or the
        model is off the hot path (multi-DoF or mimic joints, extra columns). The results
        are the same either way (bit for bit).
        """
        return self._kernel

    def regressor(
        self, q: Any, v: Any, vr: Any, ar: Any, *, path: str | None = None
    ) -> np.ndarray:
        r"""Slotine-Li regressor :math:`Y(q, \dot q, \dot q_r, \ddot q_r)`, shape ``(nv, p)``.

        ``Y @ parameters == H(q) ar + C(q, v) vr + g(q) + f(v)`` exactly (up to rounding).

        Parameters
        ----------
        q : array_like, shape (nq,)
            Configuration (rad, m).
        v : array_like, shape (nv,)
            Measured velocity :math:`\dot q` (rad/s).
        vr : array_like, shape (nv,)
            Reference velocity :math:`\dot q_r` (rad/s).
        ar : array_like, shape (nv,)
            Reference acceleration :math:`\ddot q_r` (rad/s^2).
        path : {"fast", "general"}, optional
            Force a path; default :attr:`regressor_path`.

        Raises
        ------
        ShapeError, DtypeError, NonFiniteError
            Bad inputs.
        ModelError
            ``path="fast"`` on a model with multi-DoF joints.
        """
        # Hot path (1-DoF tree, no extra columns, float64 arrays of the right shapes):
        # the exact 2-call polarisation of slotine_li.SlotineLiRegressor.fast, inlined.
        # Finiteness probe, after the first velocity w = v + vr/4 is formed: w is
        # non-finite wherever v or vr is (inf - inf = nan), so one Python sum over the
        # entries of q, w and ar is non-finite iff one of the four inputs is (Python float
        # sums never warn); a finite overflow falls through to the exact per-argument
        # checks. Measured, in units of one raw Pinocchio call on the Panda: 0.19 for the
        # sum over these 3 lists, 0.25 over the 4 inputs, 0.25 for two dot products.
        kernel = self._kernel
        if kernel is not None and path is None:
            Y = kernel.regressor(q, v, vr, ar)  # None: not finite float64 vectors
            return Y if Y is not None else self._regressor_checked(q, v, vr, ar, path)
        fast = self._fast
        if (
            path is None
            and fast is not None
            and type(q) is type(v) is type(vr) is type(ar) is _NDARRAY
            and q.dtype is v.dtype is vr.dtype is ar.dtype is _F64
            and q.shape == v.shape == vr.shape == ar.shape == self._shape
        ):
            pm, pd, pm0, zero, quarter, t, w = fast
            _mul(vr, quarter, t)  # t = vr / 4, in place (positional out: the fastest)
            _add(v, t, w)
            if _isfinite(sum(q.tolist() + w.tolist() + ar.tolist())):
                Y = _JTR(pm, pd, q, w, ar)
                Y -= _JTR(pm0, pd, q, _sub(v, t, w), zero)
                return Y
        return self._regressor_checked(q, v, vr, ar, path)

    def regressor_unchecked(
        self, q: np.ndarray, v: np.ndarray, vr: np.ndarray, ar: np.ndarray
    ) -> np.ndarray:
        """:meth:`regressor` without input validation (the controllers' inner kernel).

        ``q`` (``(nq,)``), ``v``, ``vr``, ``ar`` (``(nv,)``) must be finite float64
        arrays (the caller validated them once, at its own boundary); the result is a
        new array, bit for bit the one of :meth:`regressor`. A model off the hot path
        (extra columns, mimic joints, multi-DoF joints) takes the checked path.
        """
        kernel = self._kernel
        if kernel is not None:
            Y = kernel.regressor(q, v, vr, ar)
            return Y if Y is not None else self._regressor_checked(q, v, vr, ar, None)
        fast = self._fast
        if fast is None:
            return self._regressor_checked(q, v, vr, ar, None)
        pm, pd, pm0, zero, quarter, t, w = fast
        _mul(vr, quarter, t)
        Y = _JTR(pm, pd, q, _add(v, t, w), ar)
        Y -= _JTR(pm0, pd, q, _sub(v, t, w), zero)
        return Y

    def _regressor_checked(self, q: Any, v: Any, vr: Any, ar: Any, path: str | None):
        sl = self._sl
        q, v, vr, ar = self._q(q), self._v("v", v), self._v("vr", vr), self._v("ar", ar)
        if path is None:
            Y = sl.fast(q, v, vr, ar) if sl.fast_valid else sl.general(q, v, vr, ar)
        elif path == "general":
            Y = sl.general(q, v, vr, ar)
        elif path == "fast":
            if not sl.fast_valid:
                raise ModelError(
                    f"the fast regressor path needs a tree of 1-DoF joints; {self.name!r} "
                    'has multi-DoF joints, use path="general" (the default picks it)'
                )
            Y = sl.fast(q, v, vr, ar)
        else:
            raise InvalidInputError(f'path must be None, "fast" or "general", got {path!r}')
        if not self.extra_columns:
            return self._reduce(Y)
        out = np.zeros((self._nv_t, self._n_params))
        out[:, : self._n_inertial] = Y
        dofs, col = self._dofs, self._col
        if "armature" in col:
            out[dofs, col["armature"] + dofs] = ar
        if "viscous" in col:
            out[dofs, col["viscous"] + dofs] = v
        if "coulomb" in col:
            out[dofs, col["coulomb"] + dofs] = coulomb_phi(v)
        return self._reduce(out)

    # ------------------------------------------------------------------ dynamics
    def _friction(self, v: np.ndarray) -> np.ndarray | None:
        f = None
        if self._viscous is not None:
            f = self._viscous * v
        if self._coulomb is not None:
            fc = self._coulomb * coulomb_phi(v)
            f = fc if f is None else f + fc
        return f

    def mass_matrix(self, q: Any) -> np.ndarray:
        """Inertia matrix ``H(q)`` (incl. armature), shape ``(nv, nv)``, symmetric.

        Pinocchio 4's ``crba`` binding returns a new, full matrix whose lower triangle is
        the copy of the upper one (exactly symmetric: tested), so it is used as is.
        """
        return self._reduce_matrix(
            pin.crba(self.pinocchio_model, self.pinocchio_data, self._q(q))
        )

    def coriolis_matrix(self, q: Any, v: Any) -> np.ndarray:
        """Skew-consistent Coriolis matrix ``C(q, v)``, shape ``(nv, nv)``.

        ``C v`` is the Coriolis/centrifugal torque and ``dH/dt = C + C^T``.
        """
        q, v = self._q(q), self._v("v", v)
        return self._reduce_matrix(
            np.array(
                pin.computeCoriolisMatrix(self.pinocchio_model, self.pinocchio_data, q, v)
            )
        )

    def gravity(self, q: Any) -> np.ndarray:
        """Gravity torque ``g(q)``, shape ``(nv,)`` (N.m or N)."""
        q = self._q(q)
        return self._reduce(
            np.array(
                pin.computeGeneralizedGravity(self.pinocchio_model, self.pinocchio_data, q)
            )
        )

    def friction(self, v: Any) -> np.ndarray:
        """Friction torque ``f(v) = fv v + fc phi(v)`` (extra columns), shape ``(nv,)``."""
        f = self._friction(self._v("v", v))
        return np.zeros(self._nv) if f is None else self._reduce(f)

    def inverse_dynamics(self, q: Any, v: Any, a: Any) -> np.ndarray:
        """Torque ``tau = H a + C v + g + f(v)``, shape ``(nv,)``.

        Equals ``regressor(q, v, v, a) @ parameters``.
        """
        q, v, a = self._q(q), self._v("v", v), self._v("a", a)
        tau = np.array(pin.rnea(self.pinocchio_model, self.pinocchio_data, q, v, a))
        f = self._friction(v)
        return self._reduce(tau if f is None else tau + f)

    def forward_dynamics(self, q: Any, v: Any, tau: Any) -> np.ndarray:
        """Acceleration ``a = H^-1 (tau - C v - g - f(v))``, shape ``(nv,)`` (ABA)."""
        q, v, tau = self._q(q), self._v("v", v), as_vector("tau", tau, self._nv)
        f = self._friction(v)
        model, data = self.pinocchio_model, self.pinocchio_data
        if self._mimic is None:
            if f is not None:
                tau = tau - f
            return pin.aba(model, data, q, v, tau)  # the binding returns a new array
        # H_r a = tau - G^T (C_t v_t + g_t + f_t): ABA cannot carry the coupling
        bias = np.array(pin.rnea(model, data, q, v, np.zeros(self._nv_t)))
        if f is not None:
            bias = bias + f
        Hr = self._reduce_matrix(pin.crba(model, data, q))
        return np.linalg.solve(Hr, tau - self._reduce(bias))

    def forward_dynamics_unchecked(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        """:meth:`forward_dynamics` without input validation (the simulator's inner loop).

        ``q`` (``(nq,)``, normalised), ``v``, ``tau`` (``(nv,)``) must be float64 arrays;
        the result is a new array. A model with mimic joints takes the checked path.
        """
        if self._mimic is not None:
            return self.forward_dynamics(q, v, tau)
        f = self._friction(v)
        if f is not None:
            tau = tau - f
        return pin.aba(self.pinocchio_model, self.pinocchio_data, q, v, tau)

    def inverse_dynamics_unchecked(
        self, q: np.ndarray, v: np.ndarray, a: np.ndarray
    ) -> np.ndarray:
        """:meth:`inverse_dynamics` without input validation (float64 arrays assumed)."""
        if self._mimic is not None:
            return self.inverse_dynamics(q, v, a)
        tau = pin.rnea(self.pinocchio_model, self.pinocchio_data, q, v, a)
        f = self._friction(v)
        return tau if f is None else tau + f

    def mass_matrix_unchecked(self, q: np.ndarray) -> np.ndarray:
        """:meth:`mass_matrix` without input validation (a float64 ``q`` assumed)."""
        if self._mimic is not None:
            return self.mass_matrix(q)
        return pin.crba(self.pinocchio_model, self.pinocchio_data, q)

    def with_parameters(self, pi: Any, *, check_physics: bool | None = None) -> RobotModel:
        """Independent copy with parameter vector ``pi`` (shape ``(p,)``).

        Parameters
        ----------
        pi : array_like, shape (p,)
            The parameters, in the order of :attr:`parameter_names`.
        check_physics : bool, optional
            Refuse bodies no rigid body can be (each link's 10-vector: ``m >= 0``, the
            inertia about the centre of mass ``I_c = I_O - m (|c|^2 1 - c c^T)`` positive
            semi-definite with the triangle inequality, within the tolerance of
            :mod:`.consistency`). Default: :attr:`check_physics` of this model (on,
            unless it was loaded with ``check_physics=False``).

        Raises
        ------
        ShapeError, NonFiniteError
            Wrong shape or NaN/inf.
        PhysicalConsistencyError
            A body with negative mass or an impossible inertia (names the link).
        ModelError
            A body with zero mass (Pinocchio stores ``c = h / m``).
        """
        pi = as_vector("pi", pi, self._n_params)
        check = (
            self.check_physics
            if check_physics is None
            else as_flag("check_physics", check_physics)
        )
        if check:
            check_parameters(
                pi[: self._n_inertial], self._link_names, f"{self.name} parameters"
            )
        model = self.pinocchio_model.copy()
        set_model_inertial_parameters(
            model, pi[: self._n_inertial], allow_negative_mass=not check
        )
        for kind, attr in (
            ("armature", "armature"),
            ("viscous", "damping"),
            ("coulomb", "friction"),
        ):
            if kind in self._col:
                c = self._col[kind]
                setattr(model, attr, pi[c : c + self._nv_t].copy())
        out = RobotModel(
            model,
            extra_columns=self.extra_columns,
            name=self.name,
            urdf_path=self.urdf_path,
            urdf_xml=self.urdf_xml,
            continuous_joints=self.continuous_joints,
            mimic=self.mimic_joints,
            check_physics=check,
        )
        out.mjcf_path = self.mjcf_path
        return out

    # ------------------------------------------------------------------ kinematics
    def frame_id(self, frame: str) -> int:
        """Pinocchio index of a frame (link, joint or other URDF frame).

        URDF lets a link and a joint share a name (the MIT arm's ``crank``); such a name
        resolves to the link (Pinocchio BODY frame), then to a fixed joint, then to a
        moving joint. A link's frame coincides with its parent joint's frame in URDF, so
        positions and Jacobians do not depend on the choice.

        Raises
        ------
        UnknownNameError
            ``frame`` names no frame of the model (the message lists the frames).
        """
        known = self._frame_ids.get(frame) if isinstance(frame, str) else None
        if known is not None:  # resolved before (frames are never renamed or removed)
            return known
        model = self.pinocchio_model
        if not isinstance(frame, str) or not model.existFrame(frame):
            raise UnknownNameError("frame", str(frame), self._frame_names)
        for frame_type in _FRAME_PREFERENCE:
            if model.existFrame(frame, frame_type):
                fid = int(model.getFrameId(frame, frame_type))
                break
        else:  # pragma: no cover (every frame has one of the types)
            fid = int(model.getFrameId(frame))
        self._frame_ids[frame] = fid
        return fid

    def frame_position(self, q: Any, frame: str) -> np.ndarray:
        """World position of ``frame``'s origin, shape ``(3,)`` (m)."""
        fid = self.frame_id(frame)
        q = self._q(q)
        model, data = self.pinocchio_model, self.pinocchio_data
        pin.forwardKinematics(model, data, q)
        return np.array(pin.updateFramePlacement(model, data, fid).translation)

    def frame_jacobian(self, q: Any, frame: str) -> np.ndarray:
        """Jacobian of the frame origin's velocity in world axes, shape ``(3, nv)``."""
        fid = self.frame_id(frame)
        q = self._q(q)
        J = pin.computeFrameJacobian(
            self.pinocchio_model,
            self.pinocchio_data,
            q,
            fid,
            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
        )
        J = np.array(J[:3])
        return J if self._mimic is None else J @ self._mimic.G_v

    def frame_jacobian_dot_v(self, q: Any, v: Any, frame: str) -> np.ndarray:
        """``dJ/dt @ v`` for :meth:`frame_jacobian`, shape ``(3,)`` (m/s^2).

        The classical acceleration of the frame origin at zero joint acceleration.
        """
        fid = self.frame_id(frame)
        q, v = self._q(q), self._v("v", v)
        model, data = self.pinocchio_model, self.pinocchio_data
        pin.forwardKinematics(model, data, q, v, np.zeros(self._nv_t))
        acc = pin.getFrameClassicalAcceleration(
            model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return np.array(acc.linear)

    def frame_jacobian_dot(self, q: Any, v: Any, frame: str) -> np.ndarray:
        r"""Time derivative :math:`\dot J(q, v)` of :meth:`frame_jacobian`, shape ``(3, nv)``.

        ``dJ/dt`` along a motion through ``q`` with velocity ``v`` (1/s times the units of
        ``J``), from Pinocchio's ``computeJointJacobiansTimeVariation`` and
        ``getFrameJacobianTimeVariation`` in ``LOCAL_WORLD_ALIGNED`` axes (linear rows).
        Then ``frame_jacobian_dot(q, v, frame) @ v == frame_jacobian_dot_v(q, v, frame)``
        (the classical acceleration of the frame origin at zero joint acceleration), and
        for a path ``q(t)`` with velocity ``v``, ``d/dt frame_jacobian(q(t)) ==
        frame_jacobian_dot(q, v)`` (both checked in the tests, the latter by finite
        differences).
        """
        fid = self.frame_id(frame)
        q, v = self._q(q), self._v("v", v)
        model, data = self.pinocchio_model, self.pinocchio_data
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.updateFramePlacement(model, data, fid)
        dJ = pin.getFrameJacobianTimeVariation(
            model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        dJ = np.array(dJ[:3])  # d/dt (J_t G) = Jdot_t G: G is constant
        return dJ if self._mimic is None else dJ @ self._mimic.G_v

    def neutral_configuration(self) -> np.ndarray:
        """Pinocchio's neutral configuration (zero angles, identity quaternions), ``(nq,)``.

        It may lie outside the joint limits (e.g. the Panda's joint 4).
        """
        q = np.array(pin.neutral(self.pinocchio_model))
        return q if self._mimic is None else self._mimic.reduced_configuration(q)

    def random_configuration(self, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """Draw a random configuration within the joint limits, shape ``(nq,)``.

        Bounded coordinates are uniform between their URDF limits (limits beyond 1e10
        count as none, Pinocchio's default for hand-built models); unbounded coordinates
        of 1-DoF or translation joints uniform in ``[-pi, pi]`` (rad or m), continuous
        joints uniform in angle; rotations of
        spherical/free-flyer/planar joints are ``exp`` of a rotation vector uniform in
        ``[-pi, pi]^3``; their unbounded translations uniform in ``[-1, 1]`` m.

        Parameters
        ----------
        rng : numpy.random.Generator or int, optional
            Random generator or seed (default: a fresh unseeded generator).
        """
        rng = np.random.default_rng(rng)
        model = self.pinocchio_model
        lo, hi = self._tree_limits()
        q = np.array(pin.neutral(model))
        for j in range(1, model.njoints):
            jm = model.joints[j]
            iq, nqj, iv, nvj = jm.idx_q, jm.nq, jm.idx_v, jm.nv
            kind = jm.shortname()
            if nqj == nvj:
                sl = slice(iq, iq + nqj)
                a, b = lo[sl].copy(), hi[sl].copy()
                unbounded = ~bounded_limits(a, b)
                a[unbounded], b[unbounded] = -np.pi, np.pi
                q[sl] = rng.uniform(a, b)
                continue
            dv = np.zeros(model.nv)
            dv[iv : iv + nvj] = rng.uniform(-np.pi, np.pi, nvj)
            q = np.array(pin.integrate(model, q, dv))
            if kind in ("JointModelFreeFlyer", "JointModelPlanar"):
                ntr = 3 if kind == "JointModelFreeFlyer" else 2
                sl = slice(iq, iq + ntr)
                a, b = lo[sl].copy(), hi[sl].copy()
                unbounded = ~bounded_limits(a, b)
                a[unbounded], b[unbounded] = -1.0, 1.0
                q[sl] = rng.uniform(a, b)
        return q if self._mimic is None else self._mimic.reduced_configuration(q)
