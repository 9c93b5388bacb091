"""Visual geometry for the viewer: from the URDF, or a stick figure when it has none.

Pinocchio only needs the kinematic tree for dynamics; the viewer also needs shapes. They
come from the URDF's ``<visual>`` elements (primitives and meshes, parsed by
``pinocchio.buildGeomFromUrdfString``); a model built without a URDF, or a URDF without
visuals, is drawn as a *stick figure*: a sphere at every joint and a cylinder from each
joint to its children (and, for the last bodies, to their farthest frame or to twice
their centre of mass), so any model can be displayed.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._native import exception_text, native_output
from .._warn import warn_user
from ..exceptions import MissingMeshWarning, NativeMessageWarning

__all__ = ["build_visual_model", "package_dirs_for", "robot_reach", "stick_figure"]

#: Radius (m) of the stick figure's links, relative to the robot's size.
_STICK_RADIUS_FRACTION = 0.025


def package_dirs_for(urdf_path: str | os.PathLike) -> list[str]:
    """Folders that may resolve ``package://`` mesh URIs of a URDF file.

    ``package://name/rest`` is resolved by Pinocchio as ``<dir>/name/rest`` for each
    ``<dir>``; the package's folder is usually an ancestor of the URDF, so all ancestors
    (up to 6 levels) are candidates.
    """
    path = Path(urdf_path).resolve()
    return [str(p) for p in list(path.parents)[:6]]


def build_visual_model(
    model,
    *,
    xml_text: str | None = None,
    urdf_path: str | os.PathLike | None = None,
    package_dirs: Sequence[str] | None = None,
):
    """Return the ``pinocchio.GeometryModel`` of the URDF's visuals for ``model``.

    Parameters
    ----------
    model : pinocchio.Model
        The kinematic tree the URDF describes (possibly with locked joints: the shapes of
        locked bodies follow their frames).
    xml_text : str, optional
        The URDF text; read from ``urdf_path`` when not given.
    urdf_path : str or os.PathLike, optional
        The URDF file (also used to guess ``package_dirs``).
    package_dirs : sequence of str, optional
        Folders for ``package://`` URIs (default: the URDF's ancestors).

    Returns
    -------
    pinocchio.GeometryModel
        The visual shapes; falls back to :func:`stick_figure` when the URDF has no
        ``<visual>`` element or when neither text nor path is given. Mesh files that
        cannot be found are left out and reported by one
        :class:`~regressor_ctrl.exceptions.MissingMeshWarning` naming them and what is
        drawn instead: the shapes that were found plus a stick figure, or the stick
        figure alone when nothing was found.
    """
    import pinocchio as pin

    if xml_text is None and urdf_path is not None and os.path.isfile(urdf_path):
        xml_text = Path(urdf_path).read_text(encoding="utf-8")
    if xml_text is None or "<visual" not in xml_text:
        return stick_figure(model)
    dirs = list(package_dirs or [])
    if urdf_path is not None and os.path.isfile(urdf_path):
        dirs += package_dirs_for(urdf_path)
    base_dir = (
        os.path.dirname(os.path.abspath(urdf_path))
        if urdf_path is not None and os.path.isfile(urdf_path)
        else None
    )
    xml_text, missing, n_meshes, n_visuals = _drop_missing_meshes(xml_text, dirs, base_dir)
    geom = None
    if n_visuals > len(missing):
        with native_output() as printed:  # urdfdom and assimp print on fd 1 / 2
            try:
                geom = pin.buildGeomFromUrdfString(
                    model, xml_text, pin.GeometryType.VISUAL, None, dirs
                )
                error = None
            except (ValueError, RuntimeError) as exc:
                error = exception_text(exc)  # e.g. an unreadable mesh file
        source = str(urdf_path) if urdf_path is not None else "the URDF"
        if printed.messages:
            warn_user(
                NativeMessageWarning(
                    source,
                    "the URDF parser of the viewer (urdfdom, assimp)",
                    printed.messages,
                    "the shapes it could not read are not drawn",
                )
            )
        if error is not None:
            warn_user(
                MissingMeshWarning(
                    f"{source}: the visual shapes cannot be built ({error}); drawing the "
                    "robot as a stick figure (spheres at the joints, cylinders along the "
                    "links). Fix or replace the mesh file named, or pass package_dirs=[...]"
                )
            )
    if missing:
        shown = ", ".join(f"{m!r} ({link})" for link, m in missing[:3])
        more = f" and {len(missing) - 3} more" if len(missing) > 3 else ""
        instead = (
            "the robot as a stick figure (spheres at the joints, cylinders along the links)"
            if geom is None or geom.ngeoms == 0
            else "the shapes that were found, plus a stick figure so that every link shows"
        )
        warn_user(
            MissingMeshWarning(
                f"{len(missing)} of {n_meshes} mesh files of the URDF not found: {shown}"
                f"{more}; drawing {instead}. Pass package_dirs=[...] (the folder holding "
                "the package) or urdf=... to find them"
            )
        )
        if geom is not None and geom.ngeoms > 0:
            for obj in stick_figure(model).geometryObjects:
                geom.addGeometryObject(obj)
            return geom
        return stick_figure(model)
    return geom if geom is not None and geom.ngeoms > 0 else stick_figure(model)


def _resolve_mesh(filename: str, dirs: Sequence[str], base_dir: str | None) -> bool:
    """Whether a ``<mesh filename>`` can be found (``package://``, ``file://`` or a path)."""
    name = filename.strip()
    if name.startswith("package://"):
        rest = name[len("package://") :]
        roots = list(dirs) + os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)
        return any(r and os.path.isfile(os.path.join(r, rest)) for r in roots)
    if name.startswith("file://"):
        name = name[len("file://") :]
    if os.path.isabs(name):
        return os.path.isfile(name)
    roots = ([base_dir] if base_dir else []) + list(dirs)
    return any(os.path.isfile(os.path.join(r, name)) for r in roots)


def _drop_missing_meshes(
    xml_text: str, dirs: Sequence[str], base_dir: str | None
) -> tuple[str, list[tuple[str, str]], int, int]:
    """Remove the ``<visual>`` elements whose mesh file cannot be found.

    Returns the URDF text (unchanged when nothing is missing), the missing meshes as
    ``(link, filename)``, the number of mesh visuals and the number of visuals.
    """
    import xml.etree.ElementTree as ET

    from ..dynamics.loading import parse_xml
    from ..exceptions import UrdfError

    try:
        root = parse_xml(xml_text, "<visuals>")
    except UrdfError:
        return xml_text, [], 0, 1  # let Pinocchio report on it
    missing: list[tuple[str, str]] = []
    n_meshes = n_visuals = 0
    for link in root.findall("link"):
        for visual in list(link.findall("visual")):
            n_visuals += 1
            mesh = visual.find("geometry/mesh")
            if mesh is None:
                continue
            n_meshes += 1
            filename = mesh.get("filename", "")
            if not _resolve_mesh(filename, dirs, base_dir):
                missing.append((link.get("name", "?"), filename))
                link.remove(visual)
    if not missing:
        return xml_text, [], n_meshes, n_visuals
    return ET.tostring(root, encoding="unicode"), missing, n_meshes, n_visuals


def _terminal_tip(model, joint: int) -> np.ndarray:
    """End point (joint frame) of a body without children: farthest frame or 2 x com."""
    ends = [f.placement.translation for f in model.frames if f.parentJoint == joint]
    ends.append(2.0 * model.inertias[joint].lever)
    return np.asarray(max(ends, key=lambda p: float(np.linalg.norm(p))))


def robot_reach(model) -> float:
    """Upper bound of the robot's reach (m): joint offsets plus the longest end body.

    Used to size the stick figure and to place the camera; at least 0.1 m.
    """
    parents = set(model.parents[1:])
    offsets = sum(
        float(np.linalg.norm(model.jointPlacements[j].translation))
        for j in range(1, model.njoints)
    )
    tips = [
        float(np.linalg.norm(_terminal_tip(model, j)))
        for j in range(1, model.njoints)
        if j not in parents
    ]
    return max(offsets + max(tips, default=0.0), 0.1)


def stick_figure(model):
    """Return a ``pinocchio.GeometryModel`` drawing ``model`` as spheres and cylinders.

    Parameters
    ----------
    model : pinocchio.Model
        Any kinematic tree.

    Returns
    -------
    pinocchio.GeometryModel
        One sphere per joint and one cylinder per parent-to-child offset (and per
        terminal body, towards its farthest frame or twice its centre of mass). Colour:
        light grey.
    """
    import coal
    import pinocchio as pin

    geom = pin.GeometryModel()
    radius = _STICK_RADIUS_FRACTION * robot_reach(model)
    grey = np.array([0.75, 0.75, 0.78, 1.0])

    def add(name: str, joint: int, shape, placement) -> None:
        obj = pin.GeometryObject(name, joint, placement, shape)
        obj.meshColor = grey
        geom.addGeometryObject(obj)

    def add_segment(name: str, joint: int, end: np.ndarray) -> None:
        length = float(np.linalg.norm(end))
        if length < 1e-6:
            return
        axis = end / length
        rot = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), axis).matrix()
        add(name, joint, coal.Cylinder(radius, length), pin.SE3(rot, 0.5 * end))

    children: dict[int, list[int]] = {j: [] for j in range(model.njoints)}
    for j in range(1, model.njoints):
        children[model.parents[j]].append(j)
    for j in range(1, model.njoints):
        add(f"joint_{model.names[j]}", j, coal.Sphere(1.6 * radius), pin.SE3.Identity())
        parent = model.parents[j]
        add_segment(f"link_to_{model.names[j]}", parent, model.jointPlacements[j].translation)
        if not children[j]:
            # Terminal body: reach its farthest frame (a tool or a fixed child link), or
            # twice its centre of mass.
            add_segment(f"tip_of_{model.names[j]}", j, _terminal_tip(model, j))
    return geom
