"""Build Pinocchio models from URDF files, URDF strings and example-robot-data names.

Every failure is reported with a :class:`~regressor_ctrl.exceptions.UrdfError`
(missing file, malformed XML, invalid URDF), an
:class:`~regressor_ctrl.exceptions.UnknownRobotError` (unknown example-robot-data name)
or an :class:`~regressor_ctrl.exceptions.UnknownNameError` (unknown joint to lock).
"""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._native import native_output
from .._validation import as_flag, as_names
from .._warn import warn_user
from ..exceptions import (
    MimicJointError,
    NativeMessageWarning,
    RobotNameWarning,
    UnknownNameError,
    UnknownRobotError,
    UrdfError,
)
from .consistency import check_model, check_xml
from .mimic import MimicJoint, parse_mimic_joints, resolve_chains

__all__ = [
    "DEFAULT_LOCKED_JOINTS",
    "LoadedUrdf",
    "UrdfDocument",
    "example_robot_names",
    "load_example_robot_data",
    "load_urdf",
    "lock_joints",
    "mimic_joints",
    "name_conflict",
    "parse_urdf",
    "parse_xml",
]

#: Joints locked by default when a robot is loaded by name (the Panda's two fingers: the
#: arm alone is the 7-DoF manipulator people mean by "panda").
DEFAULT_LOCKED_JOINTS: dict[str, tuple[str, ...]] = {
    "panda": ("panda_finger_joint1", "panda_finger_joint2"),
    "panda_collision": ("panda_finger_joint1", "panda_finger_joint2"),
}


@dataclass(frozen=True)
class UrdfDocument:
    """A URDF read and parsed once: its text, its XML tree and what Pinocchio ignores.

    Build it with :func:`parse_urdf`. Every loader branches on what was parsed here
    (mimic joints, ``<loop_closure>`` elements), never on the text.

    Attributes
    ----------
    xml_text : str
        The URDF text, as given (Pinocchio parses this).
    source : str
        The path, or ``"<xml string>"``.
    root : xml.etree.ElementTree.Element
        The ``<robot>`` element.
    mimic : tuple of MimicJoint
        The ``<mimic>`` declarations, in file order.
    """

    xml_text: str
    source: str
    root: ET.Element
    mimic: tuple[MimicJoint, ...]

    @property
    def path(self) -> Path | None:
        """The URDF file as an absolute path, or ``None`` for an XML string."""
        return None if self.source == _XML_SOURCE else Path(os.path.abspath(self.source))

    @property
    def has_loop_closures(self) -> bool:
        """Whether ``<loop_closure>`` elements sit directly under ``<robot>``."""
        return self.root.find("loop_closure") is not None


@dataclass(frozen=True)
class LoadedUrdf:
    """A parsed URDF and its Pinocchio tree.

    Attributes
    ----------
    model : pinocchio.Model
        The kinematic tree (joints locked and root joint added as asked); mimic followers
        are ordinary joints of it.
    xml_text : str
        The URDF text (for extensions such as ``<loop_closure>`` that urdfdom ignores).
    source : str
        The path, or ``"<xml string>"``.
    mimic : tuple of MimicJoint
        The mimic declarations whose follower is still a joint of ``model`` (not locked).
    document : UrdfDocument or None
        The parsed file.
    check_physics : bool
        Whether it was checked for physical consistency (:mod:`.consistency`); models
        built from it keep the choice (``with_parameters``).
    """

    model: pin.Model
    xml_text: str
    source: str
    mimic: tuple[MimicJoint, ...] = ()
    document: UrdfDocument | None = None
    check_physics: bool = True

    @property
    def path(self) -> Path | None:
        """The URDF file as an absolute path, or ``None`` for an XML string."""
        return None if self.source == _XML_SOURCE else Path(os.path.abspath(self.source))


_XML_SOURCE = "<xml string>"


def _looks_like_xml(text: str) -> bool:
    return text.lstrip().startswith("<")


def _read_source(urdf: str | os.PathLike) -> tuple[str, str]:
    """Return ``(xml_text, source)`` for a path or an XML string."""
    if isinstance(urdf, (str, os.PathLike)) and not (
        isinstance(urdf, str) and _looks_like_xml(urdf)
    ):
        path = os.fspath(urdf)
        if not os.path.isfile(path):
            raise UrdfError(
                path, "file not found; pass an existing .urdf path or the XML text itself"
            )
        try:
            with open(path, encoding="utf-8") as fh:
                return fh.read(), path
        except (OSError, UnicodeDecodeError) as exc:
            raise UrdfError(path, f"cannot read the file ({exc})") from None
    if isinstance(urdf, str):
        return urdf, _XML_SOURCE
    raise UrdfError(
        repr(urdf)[:60], "expected a path (str or os.PathLike) or a URDF XML string"
    )


# An element or attribute name with a namespace prefix: <gazebo:plugin, xacro:if="...".
_PREFIX = re.compile(r"[<\s/]([A-Za-z_][\w.-]*):[A-Za-z_][\w.-]*")
_ROOT_TAG = re.compile(r"<robot\b")


def _declare_prefixes(xml_text: str) -> str:
    """Declare every namespace prefix used in ``xml_text`` on its ``<robot>`` element.

    urdfdom (TinyXML) is not namespace-aware and accepts ``<sensor:camera>`` or
    ``xacro:`` attributes that no ``xmlns:`` declares; ElementTree rejects them ("unbound
    prefix"). Prefixes without a declaration get a placeholder URI (``urn:undeclared:P``),
    which changes nothing the loaders read (they look at un-prefixed URDF elements only).
    """
    declared = set(re.findall(r"xmlns:([A-Za-z_][\w.-]*)\s*=", xml_text))
    used = {p for p in _PREFIX.findall(xml_text) if p != "xmlns" and p != "xml"}
    missing = sorted(used - declared)
    if not missing:
        return xml_text
    decl = "".join(f' xmlns:{p}="urn:undeclared:{p}"' for p in missing)
    return _ROOT_TAG.sub(lambda m: m.group(0) + decl, xml_text, count=1)


def parse_xml(xml_text: str, source: str) -> ET.Element:
    """Parse URDF text into its ``<robot>`` element (undeclared prefixes tolerated).

    Raises
    ------
    UrdfError
        Malformed XML, or a root element other than ``<robot>``.
    """
    try:
        root = ET.fromstring(xml_text)
    except ET.ParseError as exc:
        if "unbound prefix" not in str(exc):
            raise UrdfError(source, f"malformed XML ({exc}); fix the XML syntax") from None
        try:
            root = ET.fromstring(_declare_prefixes(xml_text))
        except ET.ParseError as exc2:
            raise UrdfError(source, f"malformed XML ({exc2}); fix the XML syntax") from None
    if root.tag != "robot":
        raise UrdfError(source, f"root element is <{root.tag}>, a URDF needs <robot>")
    return root


def parse_urdf(urdf: str | os.PathLike | UrdfDocument) -> UrdfDocument:
    """Read and parse a URDF file or XML string once.

    Raises
    ------
    UrdfError
        Missing file, malformed XML, a root other than ``<robot>``, a malformed
        ``<mimic>``.
    """
    if isinstance(urdf, UrdfDocument):
        return urdf
    xml_text, source = _read_source(urdf)
    root = parse_xml(xml_text, source)
    return UrdfDocument(xml_text, source, root, parse_mimic_joints(root, source))


def placeholder_inertia_links(root: ET.Element) -> list[str]:
    """Links (top-level ``<link>``, with a mass) whose inertia is the unit tensor.

    ``<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>`` (numbers as floats) is
    a placeholder, not a measured inertia (see
    :class:`~regressor_ctrl.exceptions.PlaceholderInertiaWarning`). In file order.
    """
    out = []
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass, inertia = inertial.find("mass"), inertial.find("inertia")
        if mass is None or inertia is None:
            continue
        try:
            m = float(mass.get("value", "0"))
            diag = [float(inertia.get(k, "nan")) for k in ("ixx", "iyy", "izz")]
            off = [float(inertia.get(k, "0")) for k in ("ixy", "ixz", "iyz")]
        except ValueError:
            continue
        if m > 0.0 and diag == [1.0, 1.0, 1.0] and off == [0.0, 0.0, 0.0]:
            out.append(str(link.get("name")))
    return out


def mimic_joints(xml_text: str) -> dict[str, str]:
    """Joints of a URDF that declare ``<mimic joint="leader"/>``: ``{name: leader}``."""
    root = parse_xml(xml_text, _XML_SOURCE)
    return {m.follower: m.leader for m in parse_mimic_joints(root)}


def lock_joints(
    model: pin.Model, names: Iterable[str], q_ref: np.ndarray | None = None
) -> pin.Model:
    """Return ``model`` with the named joints locked (rigidly fixed) at ``q_ref``.

    Parameters
    ----------
    model : pinocchio.Model
        The full model.
    names : iterable of str
        Joint names to lock (inertias of the bodies they carry are merged into their
        parent body).
    q_ref : numpy.ndarray, shape (model.nq,), optional
        Configuration at which the joints are frozen; default ``pinocchio.neutral``.

    Raises
    ------
    UnknownNameError
        If a name is not a joint of ``model``.
    """
    names = [names] if isinstance(names, str) else list(names)
    if not names:
        return model
    available = [model.names[i] for i in range(1, model.njoints)]
    ids = []
    for name in names:
        if not isinstance(name, str) or name not in available:
            raise UnknownNameError("joint", str(name), available)
        ids.append(model.getJointId(name))
    if q_ref is None:
        q_ref = pin.neutral(model)
    return pin.buildReducedModel(model, sorted(set(ids)), np.asarray(q_ref, dtype=np.float64))


def _lock_with_followers(
    model: pin.Model, locked: Sequence[str], mimics: Sequence[MimicJoint], source: str
) -> pin.Model:
    """Lock ``locked`` and every follower of a locked leader, followers where they mimic.

    A locked leader sits at its neutral value 0, so each follower is locked at its
    (chain-composed) offset. Locking a follower whose leader stays free is refused: the
    coupling would be broken.
    """
    locked = list(as_names("locked_joints", locked, "joint name"))
    if not locked:
        return model
    available = [model.names[i] for i in range(1, model.njoints)]
    for name in locked:
        if not isinstance(name, str) or name not in available:
            raise UnknownNameError("joint", str(name), available)
    resolved = {
        f: m for f, m in resolve_chains(mimics, source).items() if model.existJointName(f)
    }
    chosen = set(locked)
    alone = [
        f
        for f in locked
        if f in resolved
        and resolved[f].leader not in chosen
        and model.existJointName(resolved[f].leader)
    ]
    if alone:
        leaders = sorted({resolved[f].leader for f in alone})
        followers_of = {
            lead: [f for f, m in resolved.items() if m.leader == lead] for lead in leaders
        }
        raise MimicJointError(
            alone,
            leaders,
            f"{_names(alone)} {'mimics' if len(alone) == 1 else 'mimic'} "
            f"{_names(leaders)}, which stays free: a follower cannot be locked alone. "
            f"Lock the leader instead (locked_joints={leaders!r} also locks "
            + "; ".join(
                f"{lead!r}'s followers {_names(fs)}" for lead, fs in followers_of.items()
            )
            + "), or keep the follower free",
        )
    names = list(
        dict.fromkeys([*locked, *(f for f, m in resolved.items() if m.leader in chosen)])
    )
    q_ref = np.array(pin.neutral(model))
    for f in names:
        if f in resolved:
            jm = model.joints[model.getJointId(f)]
            o = resolved[f].offset
            q_ref[jm.idx_q : jm.idx_q + jm.nq] = (
                [math.cos(o), math.sin(o)] if jm.nq == 2 else o
            )
    return lock_joints(model, names, q_ref)


def _names(names: Sequence[str]) -> str:
    return ", ".join(repr(n) for n in names)


def load_urdf(
    urdf: str | os.PathLike | UrdfDocument,
    *,
    locked_joints: Sequence[str] = (),
    floating_base: bool = False,
    check_physics: bool = True,
) -> LoadedUrdf:
    """Parse a URDF file or string into a Pinocchio model.

    Parameters
    ----------
    urdf : str, os.PathLike or UrdfDocument
        Path to a ``.urdf`` file, the URDF XML text (a string starting with ``<``), or a
        document from :func:`parse_urdf`.
    locked_joints : sequence of str
        Joints to lock at their neutral position (see :func:`lock_joints`). A mimic
        leader locks its followers too (at the value the coupling gives them).
    floating_base : bool
        Add a 6-DoF free-flyer root joint (``pinocchio.JointModelFreeFlyer``) named
        ``"root_joint"``.
    check_physics : bool
        Check physical consistency (:mod:`.consistency`): the ``<inertial>`` numbers and
        joint axes before Pinocchio parses the file, every moving body after (default).
        ``False`` loads the file as Pinocchio reads it.

    Returns
    -------
    LoadedUrdf
        The tree, with the free mimic followers as ordinary joints and their couplings
        in ``mimic`` (:class:`~regressor_ctrl.dynamics.RobotModel` reduces them).

    Raises
    ------
    UrdfError
        Missing file, malformed XML, or a URDF that urdfdom rejects.
    UnknownNameError
        A locked joint that is not in the file.
    MimicJointError
        A mimic follower locked while its leader stays free (every such follower listed).
    PhysicalConsistencyError
        Inertial data or joint axes no physical robot has (``check_physics``).
    """
    doc = parse_urdf(urdf)
    check_physics = as_flag("check_physics", check_physics)
    if check_physics:
        check_xml(doc.root, doc.source)
    with native_output() as messages:
        try:
            if floating_base:
                model = pin.buildModelFromXML(
                    doc.xml_text, pin.JointModelFreeFlyer(), "root_joint"
                )
            else:
                model = pin.buildModelFromXML(doc.xml_text)
            error = None
        except (ValueError, RuntimeError) as exc:
            error = exc
    if error is not None:
        said = "; ".join(messages.messages)
        because = f"urdfdom: {said}" if said else str(error).strip()
        raise UrdfError(
            doc.source,
            f"not a valid URDF ({because}); check that every <joint> has <parent>, "
            "<child> and, for revolute/prismatic joints, <limit>",
        ) from None
    if messages.messages:  # what urdfdom printed about a file it accepted
        warn_user(
            NativeMessageWarning(
                doc.source,
                "urdfdom",
                messages.messages,
                "the file is used as urdfdom read it (an element it could not parse, "
                "e.g. a <visual> without a shape, is left out)",
            )
        )
    model = _lock_with_followers(model, locked_joints, doc.mimic, doc.source)
    if check_physics:
        check_model(model, doc.source, doc.root)
    free = tuple(m for m in doc.mimic if model.existJointName(m.follower))
    return LoadedUrdf(model, doc.xml_text, doc.source, free, doc, check_physics)


def example_robot_names() -> list[str]:
    """Names accepted by :func:`load_example_robot_data` (its URDF robots)."""
    import example_robot_data as erd

    return sorted(
        n for n, loader in erd.ROBOTS.items() if getattr(loader, "urdf_filename", "")
    )


def load_example_robot_data(
    name: str,
    *,
    locked_joints: Sequence[str] | None = None,
    floating_base: bool | None = None,
    check_physics: bool = True,
) -> LoadedUrdf:
    """Load a robot of the ``example-robot-data`` collection by name.

    Parameters
    ----------
    name : str
        E.g. ``"ur5"``, ``"panda"``, ``"double_pendulum"``; see :func:`example_robot_names`.
    locked_joints : sequence of str, optional
        Joints to lock; default :data:`DEFAULT_LOCKED_JOINTS` for the robot (the Panda's
        fingers), or none. Pass ``()`` to keep every joint.
    floating_base : bool, optional
        Add a free-flyer root; default: what example-robot-data declares for the robot.
    check_physics : bool
        As in :func:`load_urdf`.

    Raises
    ------
    UnknownRobotError
        If ``name`` is not a URDF robot of example-robot-data (the message lists them).
    """
    import example_robot_data as erd
    from example_robot_data.utils import getModelPath

    names = example_robot_names()
    if not isinstance(name, str) or name not in names:
        raise UnknownRobotError(str(name), names)
    loader = erd.ROBOTS[name]
    rel = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    root = loader.model_path or getModelPath(rel)
    if locked_joints is None:
        locked_joints = DEFAULT_LOCKED_JOINTS.get(name, ())
    if floating_base is None:
        floating_base = bool(loader.free_flyer)
    loaded = load_urdf(
        os.path.join(root, rel),
        locked_joints=locked_joints,
        floating_base=floating_base,
        check_physics=check_physics,
    )
    conflict = name_conflict(name, Path(loaded.source).stem, loaded.model.name)
    if conflict:
        warn_user(
            RobotNameWarning(
                name, os.path.normpath(loaded.source), loaded.model.name, conflict
            )
        )
    return loaded


def _model_tokens(text: str) -> set[str]:
    """Lower-case alphanumeric tokens of a name: ``"ur5_robot"`` -> ``{"ur5", "robot"}``."""
    return {t for t in re.split(r"[^0-9a-z]+", text.lower()) if t}


def name_conflict(requested: str, file_stem: str, robot_name: str) -> str:
    """Say how a loaded file contradicts the name asked for, or return ``""``.

    A token of ``requested`` made of letters then digits (a model number: ``ur3``,
    ``gp7``) contradicts the file when the file name or the URDF robot name has a token
    with the same letters and other digits (``ur5``) and not the token itself. Names
    without model numbers are not compared (``solo8`` loading ``solo.urdf`` is not a
    contradiction, ``ur3`` loading ``ur5_robot.urdf`` is).
    """
    loaded = _model_tokens(file_stem) | _model_tokens(robot_name)
    for token in sorted(_model_tokens(requested)):
        match = re.fullmatch(r"([a-z]+)(\d+)", token)
        if match is None or token in loaded:
            continue
        others = sorted(
            t for t in loaded if re.fullmatch(rf"{match.group(1)}\d+", t) and t != token
        )
        if others:
            return f"{token!r} asked for, {others[0]!r} loaded"
    return ""
