r"""Physical consistency of a robot's inertial data and joint axes, checked at load.

A rigid body of mass ``m`` and rotational inertia ``I_c`` about its centre of mass
(principal moments ``I1 <= I2 <= I3``) exists iff

- every number is finite, ``m >= 0``;
- ``I_c`` is symmetric positive semi-definite (``I1 >= 0``);
- the principal moments satisfy the triangle inequality ``I1 + I2 >= I3``
  (``I3 = int (x^2 + y^2) dm <= int (x^2 + z^2) dm + int (y^2 + z^2) dm = I1 + I2``);

and a joint needs an axis that can be made a unit vector. Vendor files state their
inertias rounded to a few significant digits, which can move a consistent inertia just
outside the set, so each inertia condition is judged against the body's own scale

.. math::  s = |I_1| + |I_2| + |I_3| + m \ell^2, \qquad \ell = 1\ \mathrm{mm},

(``m l^2`` makes the zero inertia of a point mass, computed in floating point, count as
zero) with the worst-case effect of rounding each of the six entries to ``d`` significant
digits: ``||dI||_2 <= ||dI||_F <= rho_d ||I||_F <= rho_d tr I``, ``rho_d = 1/2 10^(1-d)``,
so (Weyl) ``I1`` drops by at most ``rho_d s`` and ``I3 - I1 - I2`` grows by at most
``3 rho_d s``. A defect within the rounding of 6 digits (:data:`ROUNDING_SILENT`) is
accepted silently; one beyond what rounding to 2 digits can do (:data:`ROUNDING_REFUSED`)
is refused with :class:`~regressor_ctrl.exceptions.PhysicalConsistencyError`; in between
a :class:`~regressor_ctrl.exceptions.PhysicalConsistencyWarning` is issued. A negative
diagonal moment (``Ixx``, ``Iyy`` or ``Izz``) beyond the silent band is refused outright:
rounding never changes a sign.

What the dynamics uses is the *body* a joint moves: a URDF link together with the links
welded to it by fixed joints (their inertias added, as Pinocchio does). The body is judged
by the rules above. A link's own impossible inertia that its body absorbs (e.g. a 1e-6 kg
dummy link welded to a 10 kg one) is reported by a warning when it exceeds the body's
silent band, and not refused; links welded to the world move nothing and are not judged
on their inertia. Refused at any link, whatever it is welded to: a number that is not a
finite decimal (urdfdom silently drops an ``<inertial>`` whose mass is ``"nan"``), a
missing ``<mass>``/``<inertia>``, a negative mass or diagonal moment, and a joint axis of
norm below :data:`MIN_AXIS_NORM` (normalising it would turn rounding noise into a
direction). The derivation and the measured effect on real robots are in
``docs/physical_consistency.md``.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._validation import as_int, as_real_array, as_vector
from .._warn import warn_user
from ..exceptions import (
    InvalidInputError,
    ModelError,
    PhysicalConsistencyError,
    PhysicalConsistencyWarning,
    ShapeError,
    format_names,
)
from .inertial import body_names

__all__ = [
    "MIN_AXIS_NORM",
    "POINT_MASS_LENGTH",
    "ROUNDING_REFUSED",
    "ROUNDING_SILENT",
    "Violation",
    "check_model",
    "check_parameters",
    "check_xml",
    "enforce",
    "inertia_scale",
    "mjcf_violations",
    "model_violations",
    "parameter_violations",
    "rigid_body_violations",
    "rounding_level",
    "urdf_violations",
]


def rounding_level(digits: int) -> float:
    """``rho_d = 1/2 10^(1 - d)``: the relative error of rounding to ``d`` digits."""
    return 0.5 * 10.0 ** (1 - as_int("digits", digits, minimum=1))


#: Defects within the rounding of 6 significant digits pass silently (5e-6).
ROUNDING_SILENT = rounding_level(6)
#: Defects beyond the rounding of 2 significant digits are refused (5e-2).
ROUNDING_REFUSED = rounding_level(2)
#: ``l`` in the scale ``s = sum |I_k| + m l^2`` (m): 1 mm, below any link's size.
POINT_MASS_LENGTH = 1e-3
#: Joint axes shorter than this are zero axes (a URDF axis is a unit vector).
MIN_AXIS_NORM = 1e-6

# A decimal number as urdfdom reads one (no nan, inf, hex or digit separators).
_NUMBER = re.compile(r"\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\s*")
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_AXIS_JOINTS = ("revolute", "continuous", "prismatic", "planar")


@dataclass(frozen=True)
class Violation:
    """One physical-consistency finding.

    Attributes
    ----------
    where : str
        The link, body or joint, e.g. ``"link 'arm'"``.
    condition : str
        The condition violated: ``"finite"``, ``"mass >= 0"``, ``"moment >= 0"``,
        ``"positive semi-definite"``, ``"triangle inequality"``, ``"unit axis"``,
        ``"present"``.
    detail : str
        What is wrong, with the offending numbers (SI units).
    refused : bool
        Whether it refuses the model (else it warns).
    """

    where: str
    condition: str
    detail: str
    refused: bool

    def __str__(self) -> str:
        return f"{self.where}: {self.detail}"


def _g(x: float) -> str:
    return f"{x:.4g}"


def _moments(e: np.ndarray) -> str:
    return "(" + ", ".join(_g(float(x)) for x in e) + ") kg.m^2"


def _band(refused: bool, limit: float) -> str:
    """Say where a defect sits relative to the refusal limit (kg.m^2)."""
    if refused:
        return f"beyond the tolerance {_g(limit)} kg.m^2 (rounding to 2 digits)"
    return f"within the tolerance {_g(limit)} kg.m^2 but beyond rounding to 6 digits"


def inertia_scale(mass: float, moments: np.ndarray) -> float:
    """``s = |I1| + |I2| + |I3| + max(m, 0) l^2`` (kg.m^2), the scale of the tolerances."""
    moments = as_vector("moments", moments, 3, finite=False)
    m = float(as_vector("mass", mass, 1, finite=False)[0])
    return float(np.abs(moments).sum()) + max(m, 0.0) * POINT_MASS_LENGTH**2


def _defects(inertia: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Principal moments, ``-I1`` and ``I3 - I1 - I2`` of a symmetric 3x3 inertia."""
    e = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    return e, float(-e[0]), float(e[2] - e[0] - e[1])


def rigid_body_violations(where: str, mass: float, inertia: np.ndarray) -> list[Violation]:
    """Check one rigid body: mass (kg) and rotational inertia about its CoM (kg.m^2, 3x3).

    Returns the violations of the module's rules (empty if consistent to 6 digits); a
    non-finite number, a negative mass or a negative diagonal moment is refused, the
    positive semi-definiteness and the triangle inequality are refused beyond
    :data:`ROUNDING_REFUSED` and warned beyond :data:`ROUNDING_SILENT` (relative to
    :func:`inertia_scale`).
    """
    mass = float(as_vector("mass", mass, 1, finite=False)[0])
    inertia = as_real_array("inertia", inertia, (3, 3))
    if inertia.shape != (3, 3):
        raise ShapeError("inertia", (3, 3), inertia.shape)
    if not (math.isfinite(mass) and np.all(np.isfinite(inertia))):
        return [
            Violation(where, "finite", f"non-finite mass or inertia (mass {mass!r} kg)", True)
        ]
    out = []
    if mass < 0.0:
        out.append(Violation(where, "mass >= 0", f"mass {_g(mass)} kg < 0", True))
    e, psd, tri = _defects(inertia)
    s = inertia_scale(mass, e)
    diag = np.diag(inertia)
    if diag.min() < -ROUNDING_SILENT * s:
        k = int(np.argmin(diag))
        out.append(
            Violation(
                where,
                "moment >= 0",
                f"moment I{'xyz'[k] * 2} = {_g(float(diag[k]))} kg.m^2 < 0 (principal "
                f"moments {_moments(e)}; a moment of inertia is an integral of squares, "
                "rounding never changes its sign)",
                True,
            )
        )
    elif psd > ROUNDING_SILENT * s:
        refused = psd > ROUNDING_REFUSED * s
        out.append(
            Violation(
                where,
                "positive semi-definite",
                f"inertia not positive semi-definite: principal moments {_moments(e)}, "
                f"I1 = {_g(-psd)} < 0, {_band(refused, ROUNDING_REFUSED * s)}",
                refused,
            )
        )
    if not out and tri > 3.0 * ROUNDING_SILENT * s:
        refused = tri > 3.0 * ROUNDING_REFUSED * s
        out.append(
            Violation(
                where,
                "triangle inequality",
                f"principal moments {_moments(e)} violate the triangle inequality "
                f"I1 + I2 >= I3 by {_g(tri)} kg.m^2, "
                f"{_band(refused, 3.0 * ROUNDING_REFUSED * s)}",
                refused,
            )
        )
    return out


#: The conditions refused at any link, whatever it is welded to.
_HARD_CONDITIONS = ("finite", "present", "mass >= 0", "moment >= 0", "unit axis")


def _hard(found: list[Violation]) -> list[Violation]:
    return [v for v in found if v.condition in _HARD_CONDITIONS]


# --- the URDF text ------------------------------------------------------------------------
def _numbers(text: str | None, count: int) -> list[float] | None:
    """``count`` finite decimals separated by spaces, or None."""
    if text is None:
        return None
    parts = text.split()
    if len(parts) != count or not all(_NUMBER.fullmatch(p) for p in parts):
        return None
    values = [float(p) for p in parts]
    return values if all(math.isfinite(v) for v in values) else None


def _inertial_values(
    link: str, inertial: ET.Element
) -> tuple[float, np.ndarray] | list[Violation]:
    """Mass and 3x3 inertia of a URDF ``<inertial>``, or the reasons they cannot be read."""
    where = f"link {link!r}"
    bad: list[Violation] = []
    # what urdfdom does instead of refusing (measured with Pinocchio 4 / urdfdom 4)
    dropped = " (urdfdom drops the whole <inertial>: the link would load massless)"
    zeroed = " (urdfdom keeps the mass with a zero inertia)"

    def number(
        el: ET.Element, attr: str, what: str, count: int, effect: str
    ) -> list[float] | None:
        raw = el.get(attr)
        values = _numbers(raw, count)
        if values is None and raw is not None:
            n = "a finite number" if count == 1 else f"{count} finite numbers"
            bad.append(Violation(where, "finite", f"{what} {raw!r} is not {n}{effect}", True))
        elif raw is None and count == 1:
            bad.append(Violation(where, "present", f"{what} is missing{effect}", True))
        return values

    origin = inertial.find("origin")
    if origin is not None:
        for attr in ("xyz", "rpy"):
            number(origin, attr, f"<inertial><origin {attr}>", 3, dropped)
    mass_el = inertial.find("mass")
    mass = None
    if mass_el is None:
        bad.append(Violation(where, "present", f"<inertial> has no <mass>{dropped}", True))
    else:
        got = number(mass_el, "value", "<mass value>", 1, dropped)
        mass = None if got is None else got[0]
    inertia_el = inertial.find("inertia")
    entries: dict[str, float] = {}
    if inertia_el is None:
        bad.append(Violation(where, "present", f"<inertial> has no <inertia>{zeroed}", True))
    else:
        for key in _INERTIA_KEYS:
            got = number(inertia_el, key, f"<inertia {key}>", 1, zeroed)
            if got is not None:
                entries[key] = got[0]
    if bad or mass is None:
        if mass is not None and mass < 0.0:  # reported with the unreadable entries
            bad.append(Violation(where, "mass >= 0", f"mass {_g(mass)} kg < 0", True))
        return bad
    e = entries
    inertia = np.array(
        [
            [e["ixx"], e["ixy"], e["ixz"]],
            [e["ixy"], e["iyy"], e["iyz"]],
            [e["ixz"], e["iyz"], e["izz"]],
        ]
    )
    return mass, inertia


def urdf_violations(root: ET.Element) -> list[Violation]:
    """Return what refuses a URDF before it is parsed (urdfdom would hide it).

    Every top-level ``<link>``'s ``<inertial>``: origin, mass and the six inertia
    entries are finite decimals, the mass and the diagonal moments are ``>= 0``; every
    top-level revolute, continuous, prismatic or planar ``<joint>``'s ``<axis xyz>`` is
    three finite decimals of norm at least :data:`MIN_AXIS_NORM`. All refused.
    """
    out: list[Violation] = []
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        name = link.get("name", "<unnamed>")
        values = _inertial_values(name, inertial)
        if isinstance(values, list):
            out += values
            continue
        mass, inertia = values
        out += _hard(rigid_body_violations(f"link {name!r}", mass, inertia))
    for joint in root.findall("joint"):
        if joint.get("type") not in _AXIS_JOINTS:
            continue
        axis = joint.find("axis")
        if axis is None or axis.get("xyz") is None:
            continue  # urdfdom's default (1, 0, 0)
        out += _axis_violations(f"joint {joint.get('name', '<unnamed>')!r}", axis.get("xyz"))
    return out


def _axis_violations(where: str, text: str | None) -> list[Violation]:
    xyz = _numbers(text, 3)
    if xyz is None:
        return [Violation(where, "finite", f"axis {text!r} is not 3 finite numbers", True)]
    norm = math.hypot(*xyz)
    if norm < MIN_AXIS_NORM:
        return [
            Violation(
                where,
                "unit axis",
                f"axis {text!r} has norm {_g(norm)} < {MIN_AXIS_NORM:g}: a zero axis (it "
                "moves nothing, or normalising it turns rounding noise into a direction)",
                True,
            )
        ]
    return []


def mjcf_violations(root: ET.Element) -> list[Violation]:
    """Return the MJCF counterpart of :func:`urdf_violations` (Pinocchio hides them).

    Every ``<inertial>``'s ``mass``, ``pos``, ``diaginertia``/``fullinertia`` are finite,
    mass and diagonal moments ``>= 0`` (the rest is judged on the bodies Pinocchio
    builds, :func:`model_violations`); every hinge/slide ``<joint axis>`` has norm at
    least :data:`MIN_AXIS_NORM`.
    """
    out: list[Violation] = []
    for body in root.iter("body"):
        inertial = body.find("inertial")
        if inertial is None:
            continue
        where = f"body {body.get('name', '<unnamed>')!r}"
        mass = _numbers(inertial.get("mass", "0"), 1)
        diag = _numbers(inertial.get("diaginertia"), 3)
        full = _numbers(inertial.get("fullinertia"), 6)
        given = [
            (a, inertial.get(a), n)
            for a, n in (("mass", 1), ("pos", 3), ("diaginertia", 3), ("fullinertia", 6))
            if inertial.get(a) is not None
        ]
        bad = [
            Violation(
                where,
                "finite",
                f"<inertial {a}={raw!r}> is not "
                + ("a finite number" if n == 1 else f"{n} finite numbers"),
                True,
            )
            for a, raw, n in given
            if _numbers(raw, n) is None
        ]
        if bad:
            out += bad
            continue
        if mass is None:
            continue
        if full is not None:
            ixx, iyy, izz, ixy, ixz, iyz = full
            inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        elif diag is not None:
            inertia = np.diag(diag)
        else:
            continue
        out += _hard(rigid_body_violations(where, mass[0], inertia))
    for joint in root.iter("joint"):
        if joint.get("type", "hinge") in ("hinge", "slide") and joint.get("axis") is not None:
            out += _axis_violations(
                f"joint {joint.get('name', '<unnamed>')!r}", joint.get("axis")
            )
    return out


# --- a Pinocchio model ----------------------------------------------------------------------
def _links_by_body(model: pin.Model) -> dict[int, list[str]]:
    """Joint index -> names of the links (BODY frames) welded to that joint's body."""
    out: dict[int, list[str]] = {}
    for frame in model.frames:
        if frame.type == pin.FrameType.BODY:
            out.setdefault(int(frame.parentJoint), []).append(frame.name)
    return out


def _body_label(body: str, links: Sequence[str]) -> str:
    others = [n for n in links if n != body]
    if not others:
        return f"link {body!r}"
    return f"link {body!r} (with {format_names(others, 4)} welded to it)"


def model_violations(model: pin.Model, root: ET.Element | None = None) -> list[Violation]:
    """Check the bodies of a Pinocchio model, and the links of its URDF ``root``.

    Each moving body (``model.inertias[j]``, the links welded to joint ``j`` merged) by
    :func:`rigid_body_violations`; each unaligned joint axis by norm. With the URDF's
    ``<robot>`` element, a link whose own inertia violates a condition beyond the silent
    band of the body it is welded into is reported (a warning) if the body itself is
    consistent; links welded to the world are not judged on their inertia.
    """
    if not isinstance(model, pin.Model):
        raise ModelError(f"expected a pinocchio.Model, got {type(model).__name__}")
    names = body_names(model)
    links = _links_by_body(model)
    out: list[Violation] = []
    consistent: dict[int, float] = {}
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        found = rigid_body_violations(
            _body_label(names[j - 1], links.get(j, [])),
            float(inertia.mass),
            np.array(inertia.inertia),
        )
        if not np.all(np.isfinite(inertia.lever)):
            found.append(
                Violation(
                    f"link {names[j - 1]!r}", "finite", "non-finite centre of mass", True
                )
            )
        out += found
        if not found:
            e = np.linalg.eigvalsh(np.array(inertia.inertia))
            consistent[j] = inertia_scale(float(inertia.mass), e)
        axis = getattr(model.joints[j].extract(), "axis", None)  # unaligned joints
        if axis is not None:
            norm = float(np.linalg.norm(axis))
            if not (math.isfinite(norm) and norm >= MIN_AXIS_NORM):
                out.append(
                    Violation(
                        f"joint {model.names[j]!r}",
                        "unit axis",
                        f"axis {format_names(np.asarray(axis).tolist())} has norm {_g(norm)} "
                        f"(a zero axis: below {MIN_AXIS_NORM:g})",
                        True,
                    )
                )
    if root is not None:
        out += _welded_link_warnings(model, root, consistent)
    return out


def _welded_link_warnings(
    model: pin.Model, root: ET.Element, consistent: dict[int, float]
) -> list[Violation]:
    body_of = {
        f.name: int(f.parentJoint) for f in model.frames if f.type == pin.FrameType.BODY
    }
    names = body_names(model)
    out = []
    for link in root.findall("link"):
        inertial = link.find("inertial")
        name = link.get("name", "")
        j = body_of.get(name, 0)
        if inertial is None or j not in consistent:
            continue
        values = _inertial_values(name, inertial)
        if isinstance(values, list):
            continue
        mass, inertia = values
        if not rigid_body_violations("", mass, inertia):
            continue
        e, psd, tri = _defects(inertia)
        s_body = consistent[j]
        if psd <= ROUNDING_SILENT * s_body and tri <= 3.0 * ROUNDING_SILENT * s_body:
            continue
        what = (
            f"inertia not positive semi-definite (I1 = {_g(-psd)})"
            if psd > 0.0 and psd > ROUNDING_SILENT * inertia_scale(mass, e)
            else f"triangle inequality I1 + I2 >= I3 violated by {_g(tri)} kg.m^2"
        )
        out.append(
            Violation(
                f"link {name!r}",
                "welded link",
                f"principal moments {_moments(e)}: {what}; welded into the body of "
                f"link {names[j - 1]!r} (s = {_g(s_body)} kg.m^2), which is consistent: "
                "the model is used",
                False,
            )
        )
    return out


def parameter_violations(pi: np.ndarray, bodies: Sequence[str]) -> list[Violation]:
    """Check stacked 10-vectors ``[m, m c, I_O]`` (about each joint origin), shape ``(10 N,)``.

    ``I_c = I_O - m (|c|^2 1 - c c^T)`` with ``c = h / m`` (parallel-axis theorem); a body
    with ``m == 0`` is left to :func:`.inertial.set_model_inertial_parameters`.
    """
    out: list[Violation] = []
    bodies = [str(b) for b in bodies]
    pi = as_vector("pi", pi, 10 * len(bodies))
    for k, body in enumerate(bodies):
        m, h = float(pi[10 * k]), pi[10 * k + 1 : 10 * k + 4]
        ixx, ixy, iyy, ixz, iyz, izz = pi[10 * k + 4 : 10 * k + 10]
        I_O = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        where = f"link {body!r}"
        if m < 0.0:
            out.append(Violation(where, "mass >= 0", f"mass {_g(m)} kg < 0", True))
            continue
        if m == 0.0:
            continue
        c = h / m
        I_c = I_O - m * (float(c @ c) * np.eye(3) - np.outer(c, c))
        out += rigid_body_violations(where, m, I_c)
    return out


# --- raising and warning ---------------------------------------------------------------------
def enforce(violations: Sequence[Violation], source: str) -> None:
    """Raise for the refused violations, else warn about the others (one warning).

    Raises
    ------
    PhysicalConsistencyError
        If any violation is refused (the message lists the refused ones).
    """
    refused = [v for v in violations if v.refused]
    if refused:
        raise PhysicalConsistencyError(source, refused)
    if violations:
        warn_user(PhysicalConsistencyWarning(source, violations))


def check_xml(root: ET.Element, source: str, *, kind: str = "urdf") -> None:
    """Refuse a URDF (``kind="mjcf"``: an MJCF) document before parsing it.

    See :func:`urdf_violations` and :func:`mjcf_violations`.
    """
    if not isinstance(root, ET.Element) or kind not in ("urdf", "mjcf"):
        raise InvalidInputError(
            f"check_xml needs an XML element and kind 'urdf' or 'mjcf', got "
            f"{type(root).__name__} and {kind!r}"
        )
    found = urdf_violations(root) if kind == "urdf" else mjcf_violations(root)
    enforce(found, source)


def check_model(model: pin.Model, source: str, root: ET.Element | None = None) -> None:
    """Refuse or warn about a model's bodies (and its URDF's welded links); see the module."""
    enforce(model_violations(model, root), source)


def check_parameters(pi: np.ndarray, bodies: Sequence[str], source: str) -> None:
    """Refuse or warn about stacked 10-vectors; see :func:`parameter_violations`."""
    enforce(parameter_violations(pi, bodies), source)
