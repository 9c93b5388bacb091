"""Build Pinocchio models from MuJoCo MJCF files (Pinocchio's own MJCF parser).

The checks mirror those of URDF loading (:mod:`.loading`): a missing file, malformed XML
or a file that is not MJCF gives a :class:`~regressor_ctrl.exceptions.MjcfError`; an
unknown joint to lock an :class:`~regressor_ctrl.exceptions.UnknownNameError`; and joints
the regressor cannot treat faithfully an
:class:`~regressor_ctrl.exceptions.UnsupportedJointError`:

- a ``<freejoint>`` (or ``<joint type="free">``) when a fixed-base model is asked for
  (the default): pass ``floating_base=True`` to keep it as Pinocchio's free-flyer;
- a joint coupled to another by an ``<equality><joint .../>`` (MJCF's form of a URDF
  ``<mimic>``), left free: Pinocchio would treat it as independent; lock it.

``<equality><connect>`` loop closures are not read (Pinocchio's MJCF parser ignores
them): declare closed chains in a URDF with ``<loop_closure>``.

MuJoCo's ``armature``, ``damping`` and ``frictionloss`` joint attributes become
Pinocchio's ``armature``, ``damping`` and ``friction``; a nonzero armature requires
``extra_columns=("armature",)`` in :class:`~regressor_ctrl.dynamics.RobotModel` (the
regressor must include it).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pinocchio as pin

from .._native import exception_text, native_output
from .._warn import warn_user
from ..exceptions import MjcfError, NativeMessageWarning, UnsupportedJointError
from .consistency import check_model, check_xml
from .loading import lock_joints

__all__ = ["LoadedMjcf", "load_mjcf"]


@dataclass(frozen=True)
class LoadedMjcf:
    """A parsed MJCF file.

    Attributes
    ----------
    model : pinocchio.Model
        The kinematic tree (joints locked as asked).
    path : pathlib.Path
        The file, absolute.
    """

    model: pin.Model
    path: Path


def _joint_couplings(root: ET.Element) -> dict[str, str]:
    """``{joint: other}`` for every ``<equality><joint joint1= joint2=>`` of the file."""
    out = {}
    for eq in root.iter("equality"):
        for el in eq.findall("joint"):
            j1, j2 = el.get("joint1", ""), el.get("joint2", "")
            if j1:
                out[j1] = j2
    return out


def _free_joints(root: ET.Element) -> list[str]:
    names = [el.get("name", "<unnamed freejoint>") for el in root.iter("freejoint")]
    names += [
        el.get("name", "<unnamed free joint>")
        for el in root.iter("joint")
        if el.get("type") == "free"
    ]
    return names


def load_mjcf(
    path: str | os.PathLike,
    *,
    locked_joints: Sequence[str] = (),
    floating_base: bool = False,
    check_physics: bool = True,
) -> LoadedMjcf:
    """Parse an MJCF file into a Pinocchio model.

    Parameters
    ----------
    path : str or os.PathLike
        An MJCF (``<mujoco>``) file. Relative ``<include>`` and asset paths are resolved
        by Pinocchio from the file's directory; meshes are not needed.
    locked_joints : sequence of str
        Joints to lock at their neutral position (see :func:`.loading.lock_joints`).
    floating_base : bool
        Accept a ``<freejoint>`` on the root body (kept as a free-flyer, 7 coordinates).
        Without it, a free joint is refused: the controller's model would have a fixed
        base while MuJoCo's robot floats.
    check_physics : bool
        Check physical consistency (:mod:`.consistency`): the ``<inertial>`` numbers and
        joint axes before Pinocchio parses the file (its parser turns a negative mass
        into 0 and a NaN inertia into garbage), the bodies after (default).

    Raises
    ------
    MjcfError
        Missing file, malformed XML, a root element other than ``<mujoco>``, or a file
        Pinocchio's parser rejects.
    UnsupportedJointError
        A free joint with ``floating_base=False``; a coupled (equality) joint not locked.
    UnknownNameError
        A locked joint that is not in the file.
    PhysicalConsistencyError
        Inertial data or joint axes no physical robot has (``check_physics``).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise MjcfError(repr(path)[:60], "expected a path (str or os.PathLike) to a file")
    source = os.fspath(path)
    if source.lstrip().startswith("<"):
        raise MjcfError(source[:40] + "...", "pass the path of the MJCF file, not its text")
    if not os.path.isfile(source):
        raise MjcfError(source, "file not found; pass an existing MJCF (.xml) path")
    try:
        root = ET.parse(source).getroot()
    except ET.ParseError as exc:
        raise MjcfError(source, f"malformed XML ({exc}); fix the XML syntax") from None
    except OSError as exc:
        raise MjcfError(source, f"cannot read the file ({exc})") from None
    if root.tag != "mujoco":
        hint = " (a URDF: use RobotModel.from_urdf)" if root.tag == "robot" else ""
        raise MjcfError(source, f"root element is <{root.tag}>, an MJCF needs <mujoco>{hint}")
    free = _free_joints(root)
    if free and not floating_base:
        raise UnsupportedJointError(
            free[0],
            "free",
            "the controller's model has a fixed base; remove the free joint (weld the root "
            "body to the world) or load with floating_base=True",
        )
    if check_physics:
        check_xml(root, source, kind="mjcf")
    with native_output() as printed:
        try:
            model = pin.buildModelFromMJCF(source)
            error = None
        except (ValueError, RuntimeError) as exc:
            error = exc
    if error is not None:
        said = "; ".join([*printed.messages, exception_text(error)])
        raise MjcfError(source, f"Pinocchio cannot parse it ({said})") from None
    if printed.messages:
        warn_user(
            NativeMessageWarning(
                source,
                "Pinocchio's MJCF parser",
                printed.messages,
                "the file is used as Pinocchio read it (what it skips, e.g. textures "
                "without files, concerns drawing only)",
            )
        )
    model = lock_joints(model, locked_joints)
    if check_physics:
        check_model(model, source)
    for name, other in _joint_couplings(root).items():
        if model.existJointName(name):
            raise UnsupportedJointError(
                name,
                "coupled",
                f"an <equality><joint> ties it to {other!r}, a coupling the regressor cannot "
                f"express; lock it with locked_joints=[{name!r}]",
            )
    return LoadedMjcf(model, Path(os.path.abspath(source)))
