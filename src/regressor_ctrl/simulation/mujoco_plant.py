r"""MuJoCo as the plant: the controllers against an independent physics engine.

:class:`MujocoPlant` satisfies the :class:`~regressor_ctrl.simulation.plant.Plant`
protocol (``nv``, ``reset(q, v)``, ``step(tau, dt) -> (q, v)``): the controller's torque
is held over each control period while MuJoCo integrates the robot at its own timestep
with its own integrator, rigid-body algorithms and constraint solver. The controller's
model (Pinocchio) and this plant share only the robot description, so an error that a
shared model would hide (a wrong sign, a wrong inertia transform) shows up as a tracking
error here.

Compilation
-----------
- From a URDF (:meth:`MujocoPlant.from_model` with the controller's own model, or
  :meth:`MujocoPlant.from_urdf`): MuJoCo's own URDF parser. ``<visual>`` elements and
  ``<collision>`` meshes are dropped before parsing (MuJoCo cannot resolve ``package://``
  paths and the dynamics do not need them): the robot is collision-free unless contacts are
  asked for, and then each link collides through its primitive ``<collision>`` shapes, or,
  where the file has a mesh, a capsule from the link origin to each child joint (radius
  ``contact_radius``). Links welded by fixed joints stay bodies of their own
  (``fusestatic`` off), so a payload can be welded to any link by name.
- From an MJCF file (:meth:`MujocoPlant.from_mjcf`), compiled as written (meshes must then
  be found).
- Joints are mapped by name to the controller's joints. MuJoCo joints the controller does
  not have must be listed in ``locked_joints`` (they are removed, i.e. welded at their
  reference position 0, as Pinocchio locks them at its neutral configuration);
  :meth:`from_model` does this for the joints the model locked (the Panda's fingers).
- Everything MuJoCo would add on its own is switched off so that, with no unmodelled
  dynamics asked for, the physics is the controller model's: joint damping, friction
  loss and armature read from the file (the Panda's ``<dynamics damping="0.003">``) are
  set to zero, joint limits are disabled (the built-in plant has none), contacts are
  disabled, gravity is the model's.

Unmodelled dynamics (:class:`Unmodelled`)
-----------------------------------------
Per-joint viscous ``damping`` (N.m.s/rad), ``armature`` (rotor inertia added to
``H(q)``'s diagonal, kg.m^2), ``frictionloss`` (MuJoCo's dry friction, a constraint
with a static regime: the joint sticks while ``|tau| < frictionloss``), a
``payload`` welded to a link as a MuJoCo body, and contacts with a ``floor`` plane and/or
a ``table`` box.

Plant-side friction of :class:`~regressor_ctrl.simulation.Imperfections`
------------------------------------------------------------------------
``viscous`` becomes MuJoCo joint damping (evaluated at each integrator stage, like the
built-in plant's), ``coulomb * tanh(v / coulomb_velocity)`` a generalized force updated
at every MuJoCo step (held over the step: first order in the timestep; 1.6e-6 rad along
the case study at 1e-4 s, ``docs/mujoco.md``). Pass them as ``friction=`` (a
:class:`~regressor_ctrl.simulation.Friction` or the ``Imperfections``) and leave them out
of ``simulate``'s imperfections.

Closed chains
-------------
A :class:`~regressor_ctrl.closed_chain.ClosedChainModel` compiles its spanning tree; each
``<loop_closure>`` becomes a MuJoCo ``connect`` equality between two sites at the closure
points. MuJoCo's equality constraints are soft: the constraint force is that of a
damped spring of time constant ``solref[0]`` and damping ratio ``solref[1]``, with
impedance ``solimp``, so the loop opens by a gap growing as ``solref[0]^2`` and
``1 - d``. Defaults, chosen by measurement (``docs/mujoco.md``): ``solref = (2 timestep,
1)`` (:data:`CLOSURE_TIMECONST_STEPS`, the stiffest MuJoCo advises) and
:data:`CLOSURE_SOLIMP` ``d = 0.9999``: along the case study the gap stays below 2.1e-9 m
and the arm within 3.4e-8 rad of the reduced plant (no imperfections). Friction loss uses
the same pair. ``q`` and ``v`` are the tree's
independent joints; :meth:`MujocoPlant.closure_error` gives the loop's gap (m).

Integration
-----------
Default integrator RK4 with timestep :data:`DEFAULT_TIMESTEP` (1e-4 s), by the rule:
halving the timestep must change the trajectories by less than 1e-6 rad in every measured
scenario, and the default is the largest tested step that passes (the binding one: the
case study with the paper's friction, 7.8e-7 rad at 1e-4 s, 3.9e-6 at 5e-4 s; open-chain
adaptive runs: round-off, 5e-14 rad). ``step(tau, dt)`` needs ``dt`` to be an integer
multiple of the timestep.

mujoco is an optional dependency (``pip install 'regressor_ctrl[mujoco]'``), imported
when a plant is built.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from .._validation import as_broadcast, as_scalar, as_vector
from .._warn import warn_user
from ..exceptions import (
    InvalidInputError,
    JointMappingError,
    MissingDependencyError,
    ModelError,
    MujocoCompileError,
    NativeMessageWarning,
    ShapeError,
    SimulationDivergedError,
    UnknownNameError,
    UnsupportedJointError,
)

__all__ = [
    "CLOSURE_SOLIMP",
    "CLOSURE_TIMECONST_STEPS",
    "DEFAULT_TIMESTEP",
    "MujocoPlant",
    "Table",
    "Unmodelled",
    "import_mujoco",
]

#: Default MuJoCo timestep (s): 10 kHz (see the accuracy rule in ``docs/mujoco.md``).
DEFAULT_TIMESTEP: float = 1e-4
#: ``solref[0]`` of the loop-closure equalities in MuJoCo timesteps: the constraint's time
#: constant is ``2 * timestep`` (the stiffest MuJoCo advises), damping ratio 1.
CLOSURE_TIMECONST_STEPS: float = 2.0
#: ``solimp`` of the loop-closure equalities: (d0, d_width, width, midpoint, power).
CLOSURE_SOLIMP: tuple[float, float, float, float, float] = (0.9999, 0.9999, 0.001, 0.5, 2.0)

_INTEGRATORS = ("RK4", "implicitfast", "implicit", "Euler")


def import_mujoco() -> Any:
    """Import and return the ``mujoco`` module, or raise a one-line install hint.

    Raises
    ------
    MissingDependencyError
        ``mujoco`` is not installed (``pip install 'regressor_ctrl[mujoco]'``).
    """
    try:
        import mujoco
    except ImportError:
        raise MissingDependencyError("mujoco", "mujoco", "the MuJoCo plant") from None
    return mujoco


# ---------------------------------------------------------------------- options
@dataclass(frozen=True)
class Table:
    """A box the robot can touch: centre (m, world frame) and half sizes (m)."""

    center: tuple[float, float, float]
    half_size: tuple[float, float, float]

    def __post_init__(self) -> None:
        c = as_vector("Table.center", self.center, 3)
        h = as_vector("Table.half_size", self.half_size, 3, positive=True)  # m
        object.__setattr__(self, "center", tuple(float(x) for x in c))
        object.__setattr__(self, "half_size", tuple(float(x) for x in h))


@dataclass(frozen=True)
class Unmodelled:
    """Dynamics of the MuJoCo plant that the controller's model does not have.

    Parameters
    ----------
    damping : float or array_like (nv,), optional
        Viscous joint damping (N.m.s/rad), ``>= 0``: torque ``-damping * v``.
    armature : float or array_like (nv,), optional
        Rotor inertia (kg.m^2), ``>= 0``, added to the mass matrix's diagonal.
    frictionloss : float or array_like (nv,), optional
        MuJoCo's dry joint friction (N.m), ``>= 0``: the joint sticks while the other
        torques stay below it (static friction), and slides against it otherwise.
    payload_link : str, optional
        Link the payload is welded to (needs ``payload``).
    payload : Payload, optional
        The load (:class:`~regressor_ctrl.dynamics.Payload`: mass, centre of mass in the
        link frame, inertia about the centre of mass), a MuJoCo body welded to the link.
    floor : float, optional
        Height (m, world z) of a floor plane the robot collides with.
    table : Table, optional
        A box the robot collides with.
    contact_radius : float, optional
        Radius (m) of the capsules standing in for mesh collision shapes; default 0.04.

    The per-joint values follow the controller's joint order.
    """

    damping: float | np.ndarray | None = None
    armature: float | np.ndarray | None = None
    frictionloss: float | np.ndarray | None = None
    payload_link: str | None = None
    payload: Any = None
    floor: float | None = None
    table: Table | None = None
    contact_radius: float = 0.04

    def __post_init__(self) -> None:
        if (self.payload is None) != (self.payload_link is None):
            raise InvalidInputError(
                "Unmodelled: give both payload_link and payload (a regressor_ctrl.Payload), "
                "or neither"
            )
        if self.payload is not None:
            from ..dynamics.payload import Payload

            if not isinstance(self.payload, Payload):
                raise InvalidInputError(
                    f"Unmodelled.payload must be a regressor_ctrl.Payload, got "
                    f"{type(self.payload).__name__}"
                )
        if self.floor is not None:
            as_scalar("Unmodelled.floor", self.floor, unit="m")
        if self.table is not None and not isinstance(self.table, Table):
            raise InvalidInputError("Unmodelled.table must be a Table(center, half_size)")
        as_scalar("Unmodelled.contact_radius", self.contact_radius, positive=True, unit="m")

    @property
    def has_contacts(self) -> bool:
        """Whether a floor or a table is present."""
        return self.floor is not None or self.table is not None

    def per_joint(self, name: str, nv: int) -> np.ndarray:
        """``damping``, ``armature`` or ``frictionloss`` as a ``(nv,)`` array (0 if unset)."""
        value = getattr(self, name)
        if value is None:
            return np.zeros(nv)
        return as_broadcast(
            f"Unmodelled.{name}",
            value,
            nv,
            non_negative=True,
            hint="a scalar or one per joint",
        )


@dataclass(frozen=True)
class _Friction:
    viscous: np.ndarray | None = None
    coulomb: np.ndarray | None = None
    coulomb_velocity: float = 0.01


# ---------------------------------------------------------------------- URDF text
def _urdf_for_mujoco(xml_text: str, source: str, *, keep_collision: bool) -> tuple[str, dict]:
    """Strip what MuJoCo must not read; return the text and the capsules for mesh links.

    Returns ``(text, capsules)`` with ``capsules[link] = [segment end points in the link
    frame]`` for links whose collision shape was a mesh (only when ``keep_collision``).
    """
    try:
        root = ET.fromstring(xml_text)
    except ET.ParseError as exc:
        raise MujocoCompileError(source, f"malformed XML ({exc})") from None
    if root.tag != "robot":
        raise MujocoCompileError(source, f"root element is <{root.tag}>, a URDF needs <robot>")
    for tag in ("loop_closure",):
        for el in root.findall(tag):
            root.remove(el)
    mesh_links: list[str] = []
    for link in root.findall("link"):
        for vis in link.findall("visual"):
            link.remove(vis)
        for col in link.findall("collision"):
            if not keep_collision or col.find("geometry/mesh") is not None:
                if keep_collision:
                    mesh_links.append(link.get("name", ""))
                link.remove(col)
    capsules: dict[str, list[np.ndarray]] = {}
    if keep_collision:
        children: dict[str, list[np.ndarray]] = {}
        for joint in root.findall("joint"):
            parent = joint.find("parent")
            origin = joint.find("origin")
            xyz = (
                np.zeros(3)
                if origin is None
                else np.array([float(x) for x in origin.get("xyz", "0 0 0").split()])
            )
            if parent is not None:
                children.setdefault(parent.get("link", ""), []).append(xyz)
        for name in set(mesh_links):
            ends = [p for p in children.get(name, []) if np.linalg.norm(p) > 1e-6]
            capsules[name] = ends if ends else [np.zeros(3)]
    return ET.tostring(root, encoding="unicode"), capsules


# ---------------------------------------------------------------------- the plant
class MujocoPlant:
    """A robot simulated by MuJoCo, driven in the controller's joint coordinates.

    Build it with :meth:`from_model` (the controller's own URDF), :meth:`from_urdf` or
    :meth:`from_mjcf`; see the module docstring for what is compiled and how.

    Attributes
    ----------
    mj_model : mujoco.MjModel
        The compiled model (its options may be read; changing them is at your own risk).
    mj_data : mujoco.MjData
        Its state.
    mj_spec : mujoco.MjSpec
        What was compiled (``mj_spec.to_xml()`` gives the MJCF text).
    parameters : numpy.ndarray or None
        With :meth:`from_model`: the parameter vector of the controller's model that
        describes this plant's rigid bodies (the model's own, plus the welded payload as
        :func:`~regressor_ctrl.dynamics.add_payload` adds it), so that ``simulate`` can
        log the true value of adapted parameters; armature, damping and friction are not
        in it. ``None`` otherwise.
    joint_names : list of str
        The controller's joints, the order of ``q``, ``v`` and ``tau``.
    timestep : float
        MuJoCo's step (s).
    integrator : str
        ``"RK4"``, ``"implicitfast"``, ``"implicit"`` or ``"Euler"``.
    """

    def __init__(
        self,
        spec: Any,
        joint_names: Sequence[str],
        *,
        source: str,
        gravity: Any = (0.0, 0.0, -9.81),
        unmodelled: Unmodelled | None = None,
        friction: Any = None,
        locked_joints: Sequence[str] = (),
        closures: Sequence[Any] = (),
        closure_solref: Sequence[float] | None = None,
        closure_solimp: Sequence[float] = CLOSURE_SOLIMP,
        timestep: float = DEFAULT_TIMESTEP,
        integrator: Literal["RK4", "implicitfast", "implicit", "Euler"] = "RK4",
        joint_limits: bool = False,
        capsules: dict | None = None,
        reduced_model: Any = None,
    ) -> None:
        mujoco = import_mujoco()
        self._mj = mujoco
        self.source = source
        self.parameters: np.ndarray | None = None
        self.joint_names = [str(n) for n in joint_names]
        nv = len(self.joint_names)
        extras = Unmodelled() if unmodelled is None else unmodelled
        if not isinstance(extras, Unmodelled):
            raise InvalidInputError(
                f"unmodelled must be an Unmodelled instance, got {type(extras).__name__}"
            )
        self.unmodelled = extras
        timestep = as_scalar("timestep", timestep, positive=True, unit="s")
        if integrator not in _INTEGRATORS:
            raise InvalidInputError(
                f"integrator must be one of {list(_INTEGRATORS)}, got {integrator!r}"
            )
        self.timestep, self.integrator = timestep, integrator

        # --- joints: free joints, locked joints, mapping by name ---------------------
        spec_joints = {j.name: j for j in spec.joints}
        free = [
            n or "<unnamed>"
            for n, j in spec_joints.items()
            if j.type == mujoco.mjtJoint.mjJNT_FREE
        ]
        if free:
            raise UnsupportedJointError(
                free[0],
                "free",
                "the MuJoCo plant drives fixed-base robots, like the controller's model: "
                "remove the <freejoint> (weld the robot's root body to the world)",
            )
        locked = [str(n) for n in locked_joints]
        for name in locked:
            if name not in spec_joints:
                raise UnknownNameError("MuJoCo joint", name, sorted(spec_joints))
            spec.delete(spec_joints.pop(name))
        for eq in list(spec.equalities):  # e.g. a <mimic> of a locked joint
            coupled = eq.name1 in locked or eq.name2 in locked
            if eq.type == mujoco.mjtEq.mjEQ_JOINT and coupled:
                spec.delete(eq)
        self._closures = list(closures)
        self._reduced = reduced_model if self._closures else None
        tree_names = (
            list(reduced_model.tree_joint_names) if self._closures else list(self.joint_names)
        )
        # followers of a mapped joint (a URDF <mimic>, which MuJoCo makes a joint equality
        # q_f = a0 + a1 q_l): kept, driven through the equality like the reduced model's
        # G^T tau; their state is set from the leader's in reset()
        self._followers: list[tuple[str, str, float, float]] = []
        for eq in spec.equalities:
            if (
                eq.type == mujoco.mjtEq.mjEQ_JOINT
                and eq.name2 in tree_names
                and eq.name1 in spec_joints
                and eq.name1 not in tree_names
            ):
                a0, a1 = float(eq.data[0]), float(eq.data[1])
                self._followers.append((eq.name1, eq.name2, a0, a1))
                eq.solref = [CLOSURE_TIMECONST_STEPS * timestep, 1.0]
                eq.solimp = list(CLOSURE_SOLIMP)
        followers = {f[0] for f in self._followers}
        missing = [n for n in tree_names if n not in spec_joints]
        extra = [n for n in spec_joints if n not in tree_names and n not in followers]
        if missing or extra:
            raise JointMappingError(source, missing, extra)
        for name in tree_names:
            jt = spec_joints[name].type
            if jt not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                raise UnsupportedJointError(
                    name, str(jt), "the MuJoCo plant maps 1-DoF hinge and slide joints only"
                )

        # --- physics switched to the controller model's, then the unmodelled terms ----
        spec.compiler.fusestatic = False
        for j in spec.joints:
            j.damping = np.zeros(3)  # MuJoCo 4: polynomial coefficients, [linear, ...]
            j.stiffness = np.zeros(3)
            j.frictionloss = 0.0
            j.armature = 0.0
            if not joint_limits:
                j.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        damping = extras.per_joint("damping", nv)
        armature = extras.per_joint("armature", nv)
        frictionloss = extras.per_joint("frictionloss", nv)
        fr = self._friction = self._resolve_friction(friction, nv)
        if fr.viscous is not None:
            damping = damping + fr.viscous
        friction_solref = [CLOSURE_TIMECONST_STEPS * timestep, 1.0]
        for i, name in enumerate(self.joint_names):
            j = spec_joints[name]
            if frictionloss[i] > 0:  # as stiff as the closures: creep 2e-7 rad in 0.2 s
                j.solref_friction = friction_solref
                j.solimp_friction = list(CLOSURE_SOLIMP)
            j.damping = np.array([damping[i], 0.0, 0.0])
            j.armature, j.frictionloss = float(armature[i]), float(frictionloss[i])
        self._add_payload(spec, extras)
        self._add_contacts(spec, extras, capsules or {})
        if closure_solref is None:
            closure_solref = (CLOSURE_TIMECONST_STEPS * timestep, 1.0)
        self.closure_solref = tuple(float(x) for x in closure_solref)
        self.closure_solimp = tuple(float(x) for x in closure_solimp)
        for k, c in enumerate(self._closures):
            for body, point, tag in ((c.link1, c.point1, "a"), (c.link2, c.point2, "b")):
                b = spec.body(body)
                if b is None:
                    raise UnknownNameError("MuJoCo body", body, [x.name for x in spec.bodies])
                b.add_site(name=f"_closure{k}_{tag}", pos=list(point))
            eq = spec.add_equality()
            eq.type = mujoco.mjtEq.mjEQ_CONNECT
            eq.objtype = mujoco.mjtObj.mjOBJ_SITE
            eq.name1, eq.name2 = f"_closure{k}_a", f"_closure{k}_b"
            eq.solref = list(self.closure_solref)
            eq.solimp = list(closure_solimp)
        opt = spec.option
        opt.timestep = timestep
        opt.integrator = {
            "RK4": mujoco.mjtIntegrator.mjINT_RK4,
            "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
            "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
            "Euler": mujoco.mjtIntegrator.mjINT_EULER,
        }[integrator]
        opt.gravity = [float(x) for x in as_vector("gravity", gravity, 3)]
        if not extras.has_contacts:
            opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        try:
            self.mj_model = spec.compile()
        except Exception as exc:  # mujoco raises ValueError with the compiler's message
            raise MujocoCompileError(source, str(exc).strip().splitlines()[0]) from None
        self.mj_spec = spec
        self.mj_data = mujoco.MjData(self.mj_model)
        m = self.mj_model
        self._qadr = np.array([m.joint(n).qposadr[0] for n in self.joint_names], dtype=int)
        self._vadr = np.array([m.joint(n).dofadr[0] for n in self.joint_names], dtype=int)
        self._tree_qadr = np.array([m.joint(n).qposadr[0] for n in tree_names], dtype=int)
        self._tree_vadr = np.array([m.joint(n).dofadr[0] for n in tree_names], dtype=int)
        self._tau = np.zeros(nv)
        self._follow = [
            (m.joint(f).qposadr[0], m.joint(f).dofadr[0], m.joint(lead).qposadr[0],
             m.joint(lead).dofadr[0], a0, a1)
            for f, lead, a0, a1 in self._followers
        ]  # fmt: skip
        self._bad = int(mujoco.mjtWarning.mjWARN_BADQACC)
        self._said: list[str] = []  # MuJoCo's warnings during a step (see step)
        self._substeps: dict[float, int] = {}
        mujoco.mj_forward(self.mj_model, self.mj_data)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_model(
        cls,
        model: Any,
        *,
        unmodelled: Unmodelled | None = None,
        friction: Any = None,
        timestep: float = DEFAULT_TIMESTEP,
        integrator: Literal["RK4", "implicitfast", "implicit", "Euler"] = "RK4",
        closure_solref: Sequence[float] | None = None,
        closure_solimp: Sequence[float] = CLOSURE_SOLIMP,
        joint_limits: bool = False,
    ) -> MujocoPlant:
        """Compile the URDF the controller's ``model`` was loaded from.

        Parameters
        ----------
        model : RobotModel or ClosedChainModel
            Loaded by ``from_urdf`` / ``from_example_robot_data`` (it keeps its URDF text)
            or ``from_mjcf`` (it keeps its MJCF path). Joints the model locked are
            welded in MuJoCo too. The model's own parameter changes
            (``with_parameters``, ``add_payload``) are NOT carried over: MuJoCo reads the
            file's inertias; put a payload in ``unmodelled`` instead.
        unmodelled : Unmodelled, optional
            Dynamics the controller does not know (none by default: matched physics).
        friction : Friction or Imperfections, optional
            Plant friction ``viscous * v + coulomb * tanh(v / coulomb_velocity)``
            (``regressor_ctrl.simulation.Friction``, or the ``viscous``/``coulomb``
            fields of an ``Imperfections``), applied by MuJoCo (see the module docstring).
        timestep, integrator : optional
            MuJoCo's step (s) and integrator; default RK4 at 1e-4 s.
        closure_solref, closure_solimp : optional
            Soft-constraint parameters of the loop closures (closed chains only).
        joint_limits : bool, optional
            Keep the file's joint limits as MuJoCo limit constraints (off by default).

        Raises
        ------
        ModelError
            A model without a URDF or MJCF source (e.g. ``from_pinocchio``).
        MujocoCompileError
            MuJoCo cannot compile the file (the message is MuJoCo's).
        JointMappingError
            The MuJoCo joints and the model's joints do not match by name.
        """
        tree = getattr(model, "tree", None)
        closures = tuple(getattr(model, "closures", ()))
        base = tree if closures and tree is not None else model
        pm = getattr(base, "pinocchio_model", None)
        if pm is not None and pm.nq != pm.nv:
            raise ModelError(
                f"the MuJoCo plant drives fixed-base robots of hinge and slide joints; "
                f"{getattr(model, 'name', 'the model')!r} has nq={pm.nq}, nv={pm.nv} (a "
                "floating base or ball joints): lock or remove those joints"
            )
        mjcf_path = getattr(base, "mjcf_path", None)
        xml = getattr(base, "urdf_xml", None)
        model_joints = [str(n) for n in base.joint_names]
        gravity = None if pm is None else np.array(pm.gravity.linear)
        common: dict[str, Any] = dict(
            unmodelled=unmodelled, friction=friction, timestep=timestep,
            integrator=integrator, joint_limits=joint_limits, gravity=gravity,
            closure_solref=closure_solref, closure_solimp=closure_solimp,
        )  # fmt: skip
        if mjcf_path is not None:
            mujoco = import_mujoco()
            spec = _spec_from_mjcf(mujoco, os.fspath(mjcf_path))
            names = [j.name for j in spec.joints if j.type != mujoco.mjtJoint.mjJNT_FREE]
            locked = [n for n in names if n not in model_joints]
            source = os.fspath(mjcf_path)
            capsules: dict = {}
        elif xml is not None:
            mujoco = import_mujoco()
            source = str(getattr(base, "urdf_path", None) or "<URDF string>")
            text, capsules = _urdf_for_mujoco(
                xml, source, keep_collision=unmodelled is not None and unmodelled.has_contacts
            )
            spec = _spec_from_string(mujoco, text, source)
            file_joints = _urdf_movable_joints(xml)
            followers = {m.follower for m in getattr(base, "mimic_joints", ())}
            locked = [n for n in file_joints if n not in model_joints and n not in followers]
        else:
            raise ModelError(
                f"{type(model).__name__} {getattr(model, 'name', '')!r} has no URDF or MJCF "
                "source to compile for MuJoCo; load it with RobotModel.from_urdf, "
                "from_example_robot_data or from_mjcf, or use MujocoPlant.from_urdf/from_mjcf"
            )
        if common["gravity"] is None:
            common["gravity"] = (0.0, 0.0, -9.81)
        plant = cls(
            spec, list(model.joint_names), source=source, locked_joints=locked,
            closures=closures, reduced_model=model if closures else None,
            capsules=capsules, **common,
        )  # fmt: skip
        plant.parameters = _equivalent_parameters(model, plant.unmodelled)
        return plant

    @classmethod
    def from_urdf(
        cls,
        urdf: str | os.PathLike,
        joint_names: Sequence[str],
        *,
        locked_joints: Sequence[str] = (),
        gravity: Any = (0.0, 0.0, -9.81),
        unmodelled: Unmodelled | None = None,
        friction: Any = None,
        timestep: float = DEFAULT_TIMESTEP,
        integrator: Literal["RK4", "implicitfast", "implicit", "Euler"] = "RK4",
        joint_limits: bool = False,
    ) -> MujocoPlant:
        """Compile a URDF file or text with MuJoCo's parser (open trees).

        Parameters
        ----------
        urdf : str or os.PathLike
            Path, or the URDF text.
        joint_names : sequence of str
            The controller's joints (order of ``q``); every other movable joint of the
            file must be in ``locked_joints``.
        locked_joints : sequence of str, optional
            MuJoCo joints welded at their reference position.
        gravity : array_like (3,), optional
            m/s^2, world frame.
        unmodelled, friction, timestep, integrator, joint_limits : optional
            See :meth:`from_model`.
        """
        mujoco = import_mujoco()
        if isinstance(urdf, str) and urdf.lstrip().startswith("<"):
            xml, source = urdf, "<URDF string>"
        else:
            source = os.fspath(urdf)
            if not os.path.isfile(source):
                raise MujocoCompileError(source, "file not found")
            with open(source, encoding="utf-8") as fh:
                xml = fh.read()
        text, capsules = _urdf_for_mujoco(
            xml, source, keep_collision=unmodelled is not None and unmodelled.has_contacts
        )
        spec = _spec_from_string(mujoco, text, source)
        return cls(
            spec, joint_names, source=source, gravity=gravity, unmodelled=unmodelled,
            friction=friction, locked_joints=locked_joints, timestep=timestep,
            integrator=integrator, joint_limits=joint_limits, capsules=capsules,
        )  # fmt: skip

    @classmethod
    def from_mjcf(
        cls,
        path: str | os.PathLike,
        joint_names: Sequence[str],
        *,
        locked_joints: Sequence[str] = (),
        gravity: Any = (0.0, 0.0, -9.81),
        unmodelled: Unmodelled | None = None,
        friction: Any = None,
        timestep: float = DEFAULT_TIMESTEP,
        integrator: Literal["RK4", "implicitfast", "implicit", "Euler"] = "RK4",
        joint_limits: bool = False,
    ) -> MujocoPlant:
        """Compile an MJCF file (fixed base: a ``<freejoint>`` is refused).

        Parameters as in :meth:`from_urdf`. The file's own options (timestep, integrator,
        gravity, damping, armature, friction loss, limits) are replaced by this
        constructor's, so that only ``unmodelled`` differs from the controller's model.
        """
        mujoco = import_mujoco()
        spec = _spec_from_mjcf(mujoco, os.fspath(path))
        return cls(
            spec, joint_names, source=os.fspath(path), gravity=gravity,
            unmodelled=unmodelled, friction=friction, locked_joints=locked_joints,
            timestep=timestep, integrator=integrator, joint_limits=joint_limits,
        )  # fmt: skip

    # ------------------------------------------------------------------ helpers (build)
    @staticmethod
    def _resolve_friction(friction: Any, nv: int) -> _Friction:
        if friction is None:
            return _Friction()
        resolve = getattr(friction, "resolve", None)
        if resolve is not None:  # an Imperfections
            friction = resolve(nv)
        from .stiction import StickSlipFriction

        if isinstance(friction, StickSlipFriction) or (
            getattr(friction, "static_friction", None) is not None
        ):  # a StickSlipFriction, or an Imperfections with static_friction
            raise InvalidInputError(
                "the MuJoCo plant does not simulate the stick-slip friction "
                "(static_friction, StickSlipFriction: a break-away torque above the "
                "Coulomb level, integrated with its events by the built-in plant); MuJoCo's "
                "own dry friction has one level for sticking and sliding: use "
                "Unmodelled(frictionloss=...) and leave static_friction out, or simulate "
                "the built-in plant"
            )
        if not hasattr(friction, "coulomb_velocity"):
            raise InvalidInputError(
                "friction must be a regressor_ctrl.simulation.Friction or an Imperfections, "
                f"got {type(friction).__name__}"
            )
        out = []
        for name in ("viscous", "coulomb"):
            value = getattr(friction, name, None)
            if value is not None:
                value = np.broadcast_to(np.asarray(value, dtype=np.float64), (nv,)).copy()
            out.append(value)
        return _Friction(out[0], out[1], float(friction.coulomb_velocity))

    def _add_payload(self, spec: Any, extras: Unmodelled) -> None:
        if extras.payload is None:
            return
        body = spec.body(extras.payload_link)
        if body is None:
            raise UnknownNameError(
                "link", str(extras.payload_link), [b.name for b in spec.bodies][1:]
            )
        p = extras.payload
        Ic = np.asarray(p.inertia, dtype=np.float64)
        if np.abs(Ic).max() < 1e-12 * max(p.mass, 1.0):
            Ic = np.eye(3) * 1e-12  # a point mass: MuJoCo needs some inertia
        load = body.add_body(name="_payload")  # its frame is the link's
        load.explicitinertial = True
        load.ipos = [float(x) for x in p.com]
        load.mass = float(p.mass)
        load.fullinertia = [Ic[0, 0], Ic[1, 1], Ic[2, 2], Ic[0, 1], Ic[0, 2], Ic[1, 2]]

    def _add_contacts(self, spec: Any, extras: Unmodelled, capsules: dict) -> None:
        if not extras.has_contacts:
            return
        mj = self._mj
        spec.compiler.inertiafromgeom = mj.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
        for g in spec.geoms:  # the robot's own shapes touch the environment only
            g.contype, g.conaffinity = 2, 0
        r = float(extras.contact_radius)
        for link, ends in capsules.items():
            body = spec.body(link)
            if body is None:
                continue
            for end in ends:
                g = body.add_geom()
                g.contype, g.conaffinity, g.density, g.mass = 2, 0, 0.0, 0.0
                if np.linalg.norm(end) > 1e-6:
                    g.type = mj.mjtGeom.mjGEOM_CAPSULE
                    g.fromto = [0.0, 0.0, 0.0, *(float(x) for x in end)]
                    g.size = [r, 0.0, 0.0]
                else:
                    g.type = mj.mjtGeom.mjGEOM_SPHERE
                    g.size = [r, 0.0, 0.0]
        world = spec.worldbody
        if extras.floor is not None:
            g = world.add_geom(name="_floor")
            g.type = mj.mjtGeom.mjGEOM_PLANE
            g.size = [0.0, 0.0, 1.0]
            g.pos = [0.0, 0.0, float(extras.floor)]
            g.contype, g.conaffinity = 1, 2
        if extras.table is not None:
            g = world.add_geom(name="_table")
            g.type = mj.mjtGeom.mjGEOM_BOX
            g.size = list(extras.table.half_size)
            g.pos = list(extras.table.center)
            g.contype, g.conaffinity = 1, 2

    # ------------------------------------------------------------------ Plant protocol
    @property
    def nv(self) -> int:
        """Number of controlled joints (the controller's ``nv``)."""
        return len(self.joint_names)

    @property
    def nq(self) -> int:
        """Same as :attr:`nv` (hinge and slide joints)."""
        return len(self.joint_names)

    @property
    def rate(self) -> float:
        """MuJoCo's integration rate ``1 / timestep`` (Hz)."""
        return 1.0 / self.timestep

    def __repr__(self) -> str:
        return (
            f"MujocoPlant({os.path.basename(self.source)!r}, joints={self.nv}, "
            f"{self.integrator} at {self.timestep:g} s)"
        )

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Set the true state (``q``, ``v``: shape ``(nv,)``, rad and rad/s).

        For a closed chain, the dependent joints are set from the loop solution of the
        reduced model (``tree_configuration``, ``velocity_map``), so the loop starts
        closed with a consistent velocity.
        """
        mj = self._mj
        q = as_vector("q", q, self.nv)
        v = as_vector("v", v, self.nv)
        d = self.mj_data
        mj.mj_resetData(self.mj_model, d)
        if self._reduced is not None:
            d.qpos[self._tree_qadr] = self._reduced.tree_configuration(q)
            d.qvel[self._tree_vadr] = self._reduced.velocity_map(q) @ v
        else:
            d.qpos[self._qadr] = q
            d.qvel[self._vadr] = v
        for fq, fv, lq, lv, a0, a1 in self._follow:  # on their mimic constraint
            d.qpos[fq] = a0 + a1 * d.qpos[lq]
            d.qvel[fv] = a1 * d.qvel[lv]
        mj.mj_forward(self.mj_model, d)

    def substeps(self, dt: float) -> int:
        """Return the number of MuJoCo steps in a control period ``dt`` (s), else raise."""
        n = self._substeps.get(dt)
        if n is None:
            ratio = float(dt) / self.timestep
            n = round(ratio)
            if n < 1 or abs(ratio - n) > 1e-9 * ratio:
                raise InvalidInputError(
                    f"the control period {dt:g} s is not an integer multiple of the MuJoCo "
                    f"timestep {self.timestep:g} s; choose a timestep that divides it "
                    f"(e.g. {dt / max(1, math.ceil(ratio)):g} s)"
                )
            self._substeps[dt] = n
        return n

    def step(self, tau: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Hold ``tau`` (N.m, shape ``(nv,)``) for ``dt`` s; return the new ``(q, v)``.

        Raises
        ------
        SimulationDivergedError
            MuJoCo reported non-finite accelerations (it would reset the state).
        """
        mj, m, d = self._mj, self.mj_model, self.mj_data
        n = self.substeps(dt)
        tau = np.asarray(tau, dtype=np.float64)
        if tau.shape != (self.nv,):
            raise ShapeError("tau", (self.nv,), tau.shape)
        warnings_before = d.warning[self._bad].number
        fr = self._friction
        applied = d.qfrc_applied
        applied[self._vadr] = tau
        # MuJoCo's default warning handler prints to stdout and appends to MUJOCO_LOG.TXT
        # in the working directory: its warnings are collected here instead
        said = self._said
        previous = mj.get_mju_user_warning()
        mj.set_mju_user_warning(said.append)
        try:
            if fr.coulomb is None:
                mj.mj_step(m, d, n)
            else:
                vadr, c, inv = self._vadr, fr.coulomb, 1.0 / fr.coulomb_velocity
                for _ in range(n):
                    applied[vadr] = tau - c * np.tanh(d.qvel[vadr] * inv)
                    mj.mj_step(m, d)
        finally:
            mj.set_mju_user_warning(previous)
        if d.warning[self._bad].number != warnings_before or not np.all(
            np.isfinite(d.qvel[self._vadr])
        ):
            what = f" (MuJoCo: {' '.join(said[-1].split())})" if said else ""
            said.clear()
            raise SimulationDivergedError(
                float(d.time),
                list(range(self.nv)),
                f"MuJoCo reported a non-finite qacc{what}",
            )
        if said:
            text = "; ".join(dict.fromkeys(" ".join(x.split()) for x in said))
            said.clear()
            warn_user(NativeMessageWarning(self.source, "MuJoCo", [text]))
        return d.qpos[self._qadr].copy(), d.qvel[self._vadr].copy()

    # ------------------------------------------------------------------ extras
    @property
    def time(self) -> float:
        """MuJoCo's clock (s) since the last :meth:`reset`."""
        return float(self.mj_data.time)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the current ``(q, v)`` (copies)."""
        return self.mj_data.qpos[self._qadr].copy(), self.mj_data.qvel[self._vadr].copy()

    def tree_state(self) -> tuple[np.ndarray, np.ndarray]:
        """All mapped joints' ``(q, v)`` (closed chains: the spanning tree's order)."""
        return self.mj_data.qpos[self._tree_qadr].copy(), self.mj_data.qvel[
            self._tree_vadr
        ].copy()

    def closure_error(self) -> float:
        """Largest distance (m) between the two points of a loop closure (0 if none)."""
        if not self._closures:
            return 0.0
        d, m = self.mj_data, self.mj_model
        worst = 0.0
        for k in range(len(self._closures)):
            a = d.site_xpos[m.site(f"_closure{k}_a").id]
            b = d.site_xpos[m.site(f"_closure{k}_b").id]
            worst = max(worst, float(np.linalg.norm(a - b)))
        return worst


def _equivalent_parameters(model: Any, extras: Unmodelled) -> np.ndarray | None:
    """Return the controller model's parameters with the welded payload added (or None)."""
    pi = getattr(model, "parameters", None)
    if pi is None:
        return None
    if extras.payload is None:
        return np.array(pi, dtype=np.float64)
    from ..dynamics.payload import add_payload

    try:
        p = extras.payload
        loaded = add_payload(model, str(extras.payload_link), p.mass, p.com, p.inertia)
    except Exception:  # e.g. a model without with_parameters: no true value then
        return None
    return np.array(loaded.parameters, dtype=np.float64)


def _urdf_movable_joints(xml_text: str) -> list[str]:
    root = ET.fromstring(xml_text)
    return [
        j.get("name", "")
        for j in root.findall("joint")
        if j.get("type") not in ("fixed", "floating", "planar")
    ]


def _spec_from_string(mujoco: Any, text: str, source: str) -> Any:
    try:
        return mujoco.MjSpec.from_string(text)
    except Exception as exc:
        raise MujocoCompileError(source, str(exc).strip().splitlines()[0]) from None


def _spec_from_mjcf(mujoco: Any, path: str) -> Any:
    if not os.path.isfile(path):
        raise MujocoCompileError(path, "file not found; pass an existing MJCF (.xml) path")
    try:
        return mujoco.MjSpec.from_file(path)
    except Exception as exc:
        raise MujocoCompileError(path, str(exc).strip().splitlines()[0]) from None
