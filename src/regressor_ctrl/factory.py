"""One entry point for loading a robot: :func:`load_model`.

The URDF is read and parsed once (:func:`regressor_ctrl.dynamics.loading.parse_urdf`),
and the loader branches on what was parsed: ``<loop_closure>`` elements make a
:class:`~regressor_ctrl.closed_chain.ClosedChainModel`, anything else a
:class:`~regressor_ctrl.dynamics.RobotModel` (mimic joints reduced, continuous joints as
angles). The typed constructors behind it return what their names say:
``RobotModel.from_urdf`` (trees only), ``ClosedChainModel.from_urdf`` (closed chains
only), ``RobotModel.from_example_robot_data``. This module sits above both layers, so
``dynamics`` never imports ``closed_chain``.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from typing import Any

from ._validation import as_flag
from .closed_chain import ClosedChainModel
from .dynamics import RobotModel
from .dynamics.loading import (
    UrdfDocument,
    example_robot_names,
    load_example_robot_data,
    load_urdf,
    parse_urdf,
)

__all__ = ["load_model"]


def _is_robot_name(source: Any) -> bool:
    """Tell a plain robot name (not XML, not a path) from a URDF source."""
    return (
        isinstance(source, str)
        and not source.lstrip().startswith("<")
        and not source.endswith((".urdf", ".xml"))
        and os.sep not in source
        and not os.path.exists(source)
    )


def load_model(
    source: str | os.PathLike | UrdfDocument,
    *,
    locked_joints: Sequence[str] | None = None,
    extra_columns: Iterable[str] = (),
    floating_base: bool | None = None,
    gravity: Any = None,
    check_physics: bool = True,
) -> RobotModel | ClosedChainModel:
    """Load a robot from a URDF (path or XML text) or an example-robot-data name.

    Parameters
    ----------
    source : str, os.PathLike or UrdfDocument
        A ``.urdf`` path, the URDF text (starting with ``<``), a parsed document, or a
        name of :func:`~regressor_ctrl.dynamics.loading.example_robot_names` (e.g.
        ``"panda"``).
    locked_joints : sequence of str, optional
        Joints to lock (a mimic leader locks its followers). Default: none for a URDF;
        :data:`~regressor_ctrl.dynamics.loading.DEFAULT_LOCKED_JOINTS` for a named
        robot (the Panda's fingers).
    extra_columns : iterable of str
        Subset of ``("armature", "viscous", "coulomb")``.
    floating_base : bool, optional
        Add a free-flyer root. Default: no for a URDF; what example-robot-data declares
        for a named robot.
    gravity : array_like, shape (3,), optional
        World gravity (m/s^2); default ``(0, 0, -9.81)``.
    check_physics : bool
        Refuse physically impossible inertial data and zero joint axes (default; see
        :mod:`regressor_ctrl.dynamics.consistency`). ``False`` loads the file as
        Pinocchio reads it.

    Returns
    -------
    RobotModel or ClosedChainModel
        A :class:`ClosedChainModel` in the independent coordinates when the URDF
        declares ``<loop_closure>`` elements, else a :class:`RobotModel`. Both satisfy
        :class:`~regressor_ctrl.protocol.DynamicsModel` and
        :class:`~regressor_ctrl.protocol.KinematicModel`.

    Raises
    ------
    UrdfError
        Missing file, malformed XML, invalid URDF.
    UnknownRobotError
        A name that is neither a file nor an example-robot-data robot.
    PhysicalConsistencyError
        Inertial data or joint axes no physical robot has (names the link).
    UnknownNameError, MimicJointError, ClosureError
        From the loaders (see ``RobotModel.from_urdf``, ``ClosedChainModel.from_urdf``).
    """
    if _is_robot_name(source):
        if str(source) not in example_robot_names():
            from .exceptions import UnknownRobotError

            raise UnknownRobotError(str(source), example_robot_names())
        loaded = load_example_robot_data(
            str(source),
            locked_joints=locked_joints,
            floating_base=floating_base,
            check_physics=check_physics,
        )
        name: str | None = str(source)
    else:
        loaded = load_urdf(
            parse_urdf(source),
            locked_joints=() if locked_joints is None else locked_joints,
            floating_base=False
            if floating_base is None
            else as_flag("floating_base", floating_base),
            check_physics=check_physics,
        )
        name = None
    parsed = loaded.document  # parsed once, by parse_urdf
    if parsed is not None and parsed.has_loop_closures:
        return ClosedChainModel.from_loaded(
            loaded, extra_columns=extra_columns, gravity=gravity, name=name
        )
    return RobotModel.from_loaded(
        loaded, extra_columns=extra_columns, gravity=gravity, name=name
    )
