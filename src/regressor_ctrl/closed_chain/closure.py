"""Loop closures declared in a URDF (the ``<loop_closure>`` element).

URDF describes kinematic trees only. A closed chain is written as its spanning tree plus
one ``<loop_closure>`` element per cut joint, directly under ``<robot>``; urdfdom (and so
Pinocchio's URDF parser) ignores elements it does not know. Schema::

    <loop_closure name="fourbar">
      <link1 name="link2"   xyz="-0.05 0 0"/>   <!-- point A, in link2's frame (m) -->
      <link2 name="coupler" xyz="0.37 0 0"/>    <!-- point B, in coupler's frame (m) -->
      <independent joints="shoulder crank"/>    <!-- optional, see below -->
    </loop_closure>

The closure is holonomic: the world positions of point A (``xyz`` of ``link1``, in that
link's frame, default the origin) and point B coincide, i.e. the cut joint is a revolute
joint (a pin) through that point; for a planar loop one of the three equations is
redundant, which the reduction handles. ``<independent joints="...">`` lists the tree
joints taken as the closed chain's coordinates (the actuated ones), in the order of ``q``.
With several closures the independent joints are the union of the lists, in order of first
appearance; at least one closure must declare them.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..exceptions import ClosureError, UrdfError

__all__ = ["LoopClosure", "parse_loop_closures"]


@dataclass(frozen=True)
class LoopClosure:
    """One holonomic loop closure: a point of ``link1`` coincides with a point of ``link2``.

    Attributes
    ----------
    name : str
        Name of the closure (for messages).
    link1, link2 : str
        Names of the two links (URDF link names).
    point1, point2 : tuple of float
        The coinciding points, each in its own link's frame (m), length 3.
    independent_joints : tuple of str
        Joints declared as independent coordinates (possibly empty).
    """

    name: str
    link1: str
    point1: tuple[float, float, float]
    link2: str
    point2: tuple[float, float, float]
    independent_joints: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for attr in ("point1", "point2"):
            p = np.asarray(getattr(self, attr), dtype=float)
            if p.shape != (3,) or not np.all(np.isfinite(p)):
                raise ClosureError(
                    f"loop closure {self.name!r}: {attr} must be 3 finite numbers, got "
                    f"{getattr(self, attr)!r}"
                )
            object.__setattr__(self, attr, tuple(float(x) for x in p))
        if self.link1 == self.link2:
            raise ClosureError(
                f"loop closure {self.name!r} joins link {self.link1!r} to itself; "
                "name two different links"
            )
        object.__setattr__(self, "independent_joints", tuple(self.independent_joints))


def _xyz(element: ET.Element, closure: str) -> tuple[float, float, float]:
    text = element.get("xyz", "0 0 0")
    try:
        values = [float(x) for x in text.split()]
    except ValueError:
        values = []
    if len(values) != 3:
        raise ClosureError(
            f"loop closure {closure!r}: <{element.tag} xyz={text!r}> must be three numbers "
            "(metres, in the link's frame)"
        )
    return values[0], values[1], values[2]


def parse_loop_closures(xml_text: str | ET.Element) -> list[LoopClosure]:
    """Read the ``<loop_closure>`` elements of a URDF (see the module docstring).

    Parameters
    ----------
    xml_text : str or xml.etree.ElementTree.Element
        The URDF's XML text, or its parsed ``<robot>`` element (e.g.
        ``UrdfDocument.root``: the file is then not parsed again).

    Returns
    -------
    list of LoopClosure
        One per ``<loop_closure>`` directly under ``<robot>``, in file order (empty if
        the URDF declares none).

    Raises
    ------
    UrdfError
        The text is not well-formed XML.
    ClosureError
        A ``<loop_closure>`` lacks ``<link1>``/``<link2>`` or a link name, or has a
        malformed ``xyz``, or two closures share a name.
    """
    if isinstance(xml_text, ET.Element):
        root = xml_text
    else:
        try:
            root = ET.fromstring(xml_text)
        except ET.ParseError as exc:
            excerpt = xml_text[:60].replace("\n", " ")
            raise UrdfError(excerpt, f"not well-formed XML ({exc})") from None
    closures: list[LoopClosure] = []
    for i, element in enumerate(root.findall("loop_closure")):
        name = element.get("name") or f"loop_closure_{i}"
        ends = []
        for tag in ("link1", "link2"):
            end = element.find(tag)
            link = None if end is None else end.get("name")
            if end is None or not link:
                raise ClosureError(
                    f'loop closure {name!r} needs <{tag} name="LINK" xyz="x y z"/>'
                )
            ends.append((link, _xyz(end, name)))
        independent: tuple[str, ...] = ()
        indep = element.find("independent")
        if indep is not None:
            independent = tuple(indep.get("joints", "").split())
            if not independent:
                raise ClosureError(
                    f'loop closure {name!r}: <independent joints="..."> lists no joint'
                )
        if any(c.name == name for c in closures):
            raise ClosureError(f"two loop closures are named {name!r}; names must be unique")
        closures.append(
            LoopClosure(
                name=name,
                link1=ends[0][0],
                point1=ends[0][1],
                link2=ends[1][0],
                point2=ends[1][1],
                independent_joints=independent,
            )
        )
    return closures
