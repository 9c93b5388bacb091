"""Build Pinocchio models from URDF files, URDF strings and example-robot-data names.

Every failure is reported with a :class:`~regressor_ctrl.exceptions.UrdfError`
(missing file, malformed XML, invalid URDF), an
:class:`~regressor_ctrl.exceptions.UnknownRobotError` (unknown example-robot-data name)
or an :class:`~regressor_ctrl.exceptions.UnknownNameError` (unknown joint to lock).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..exceptions import UnknownNameError, UnknownRobotError, UnsupportedJointError, UrdfError

__all__ = [
    "DEFAULT_LOCKED_JOINTS",
    "LoadedUrdf",
    "example_robot_names",
    "load_example_robot_data",
    "load_urdf",
    "lock_joints",
]

#: Joints locked by default when a robot is loaded by name (the Panda's two fingers: the
#: arm alone is the 7-DoF manipulator people mean by "panda").
DEFAULT_LOCKED_JOINTS: dict[str, tuple[str, ...]] = {
    "panda": ("panda_finger_joint1", "panda_finger_joint2"),
    "panda_collision": ("panda_finger_joint1", "panda_finger_joint2"),
}


@dataclass(frozen=True)
class LoadedUrdf:
    """A parsed URDF.

    Attributes
    ----------
    model : pinocchio.Model
        The kinematic tree (joints locked and root joint added as asked).
    xml_text : str
        The URDF text (for extensions such as ``<loop_closure>`` that urdfdom ignores).
    source : str
        The path, or ``"<xml string>"``.
    """

    model: pin.Model
    xml_text: str
    source: str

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


def _check_xml(xml_text: str, source: str) -> None:
    try:
        root = ET.fromstring(xml_text)
    except ET.ParseError as exc:
        raise UrdfError(source, f"malformed XML ({exc}); fix the XML syntax") from None
    if root.tag != "robot":
        raise UrdfError(source, f"root element is <{root.tag}>, a URDF needs <robot>")


def mimic_joints(xml_text: str) -> dict[str, str]:
    """Joints of a URDF that declare ``<mimic joint="leader"/>``: ``{name: leader}``."""
    root = ET.fromstring(xml_text)
    return {
        joint.get("name", ""): mimic.get("joint", "")
        for joint in root.iter("joint")
        if (mimic := joint.find("mimic")) is not None
    }


def _reject_free_mimic_joints(model: pin.Model, xml_text: str) -> None:
    """Raise if a mimic joint is still a degree of freedom of ``model``.

    Pinocchio's URDF parser turns a ``<mimic>`` joint into an independent joint and its
    regressors do not support mimic couplings, so keeping one would give dynamics that
    are silently wrong. Locking it is the supported way.
    """
    for name, leader in mimic_joints(xml_text).items():
        if model.existJointName(name):
            raise UnsupportedJointError(
                name,
                "mimic",
                f"it copies joint {leader!r}, a coupling the regressor cannot express "
                f"(treated as independent it would give wrong dynamics); lock it with "
                f"locked_joints=[{name!r}]",
            )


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


def load_urdf(
    urdf: str | os.PathLike,
    *,
    locked_joints: Sequence[str] = (),
    floating_base: bool = False,
    package_dirs: Sequence[str] | None = None,
) -> LoadedUrdf:
    """Parse a URDF file or string into a Pinocchio model.

    Parameters
    ----------
    urdf : str or os.PathLike
        Path to a ``.urdf`` file, or the URDF XML text (a string starting with ``<``).
    locked_joints : sequence of str
        Joints to lock at their neutral position (see :func:`lock_joints`).
    floating_base : bool
        Add a 6-DoF free-flyer root joint (``pinocchio.JointModelFreeFlyer``) named
        ``"root_joint"``.
    package_dirs : sequence of str, optional
        Unused by the dynamics (meshes are not loaded); accepted for symmetry with the
        visualisation loaders.

    Raises
    ------
    UrdfError
        Missing file, malformed XML, or a URDF that urdfdom rejects.
    UnknownNameError
        A locked joint that is not in the file.
    UnsupportedJointError
        A ``<mimic>`` joint that is not locked.
    """
    del package_dirs  # meshes are not needed for dynamics
    xml_text, source = _read_source(urdf)
    _check_xml(xml_text, source)
    try:
        if floating_base:
            model = pin.buildModelFromXML(xml_text, pin.JointModelFreeFlyer(), "root_joint")
        else:
            model = pin.buildModelFromXML(xml_text)
    except (ValueError, RuntimeError) as exc:
        raise UrdfError(
            source,
            f"not a valid URDF ({str(exc).strip()}); check that every <joint> has <parent>, "
            "<child> and, for revolute/prismatic joints, <limit>",
        ) from None
    model = lock_joints(model, locked_joints)
    _reject_free_mimic_joints(model, xml_text)
    return LoadedUrdf(model, xml_text, source)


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
    return load_urdf(
        os.path.join(root, rel), locked_joints=locked_joints, floating_base=floating_base
    )
