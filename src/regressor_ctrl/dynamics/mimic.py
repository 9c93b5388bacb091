r"""Mimic joints: the constant linear coupling ``q_f = m q_l + o`` and its reduction.

A URDF ``<mimic joint="leader" multiplier="m" offset="o"/>`` inside a follower joint is the
linear holonomic constraint ``q_f = m q_l + o`` (rad or m; ``m`` defaults to 1, ``o`` to
0). Pinocchio's regressors do not accept ``JointModelMimic``, so the tree is built with the
followers as ordinary joints (Pinocchio's default) and reduced here: with ``q`` the
coordinates of every joint but the followers (leaders and free joints, in joint order),

.. math::

    q_t = G q + o_t, \qquad v_t = G v, \qquad a_t = G a \qquad (\dot G = 0),

where row ``i`` of ``G`` is the unit row of joint ``i``'s own coordinate for a kept joint
and ``m e_l`` for a follower (a chain, follower of a follower, is resolved to its
ultimate leader: ``m = m_1 m_2``, ``o = m_1 o_2 + o_1``). Since the velocity map is
constant, the virtual-work projection of the tree's dynamics gives

.. math::

    H_r = G^T H_t G,\quad C_r(q, v) = G^T C_t(q_t, G v)\, G,\quad g_r = G^T g_t,\quad
    Y_r(q, v, v_r, a_r) = G^T\, Y_t(q_t, G v, G v_r, G a_r),

with ``Y_r @ pi == H_r a_r + C_r v_r + g_r`` and ``dH_r/dt - 2 C_r = G^T (dH_t/dt -
2 C_t) G`` skew-symmetric; ``C_r`` is again the Christoffel matrix of ``H_r``, so the
regressor's 2-call fast path (its polarisation) holds on the reduced model when it is
evaluated on the tree at the mapped arguments. The reduced torque is ``G^T tau_t``: the
leader's actuator drives its followers (the coupling forces do no work).

``docs/coordinates.md`` has the derivation and the checks.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..exceptions import MimicJointError, UnsupportedJointError, UrdfError

__all__ = ["MimicCoupling", "MimicJoint", "parse_mimic_joints"]


@dataclass(frozen=True)
class MimicJoint:
    """One ``<mimic>`` declaration: ``q_follower = multiplier * q_leader + offset``.

    Attributes
    ----------
    follower, leader : str
        Joint names (the joint carrying ``<mimic>``, and its ``joint`` attribute).
    multiplier : float
        Dimensionless (rad/rad, m/m; m/rad between a prismatic and a revolute joint).
    offset : float
        rad or m (the follower's unit).
    """

    follower: str
    leader: str
    multiplier: float = 1.0
    offset: float = 0.0


def _number(text: str | None, default: float, joint: str, attr: str, source: str) -> float:
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise UrdfError(
            source,
            f"<mimic {attr}={text!r}> of joint {joint!r} is not a finite number",
        )
    return value


def parse_mimic_joints(
    root: ET.Element, source: str = "<xml string>"
) -> tuple[MimicJoint, ...]:
    """Read the ``<mimic>`` elements of a parsed URDF, in file order.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<robot>`` element.
    source : str
        For messages (path or ``"<xml string>"``).

    Raises
    ------
    UrdfError
        A ``<mimic>`` without ``joint``, or a malformed multiplier/offset.
    """
    out = []
    for joint in root.findall("joint"):  # top-level joints only (as urdfdom)
        mimic = joint.find("mimic")
        if mimic is None:
            continue
        name = joint.get("name", "")
        leader = (mimic.get("joint") or "").strip()
        if not leader:
            raise UrdfError(source, f'joint {name!r}: <mimic> needs joint="LEADER"')
        out.append(
            MimicJoint(
                follower=name,
                leader=leader,
                multiplier=_number(mimic.get("multiplier"), 1.0, name, "multiplier", source),
                offset=_number(mimic.get("offset"), 0.0, name, "offset", source),
            )
        )
    return tuple(out)


def resolve_chains(
    mimics: Iterable[MimicJoint], source: str = "<xml string>"
) -> dict[str, MimicJoint]:
    """Map each follower to its ULTIMATE leader (chains composed), ``{follower: joint}``.

    Raises
    ------
    UrdfError
        A cycle (``a`` mimics ``b`` mimics ``a``) or a joint with two ``<mimic>``.
    """
    direct: dict[str, MimicJoint] = {}
    for m in mimics:
        if m.follower in direct:
            raise UrdfError(source, f"joint {m.follower!r} has two <mimic> elements")
        direct[m.follower] = m
    resolved: dict[str, MimicJoint] = {}
    for follower in direct:
        mult, off, seen, cur = 1.0, 0.0, [follower], direct[follower]
        while True:
            # q_f = mult * q_cur_follower + off, q_cur_follower = m q_leader + o
            mult, off = mult * cur.multiplier, mult * cur.offset + off
            if cur.leader not in direct:
                break
            if cur.leader in seen:
                raise UrdfError(
                    source,
                    f"mimic joints form a cycle ({' -> '.join([*seen, cur.leader])}); "
                    "one of them must be an independent joint",
                )
            seen.append(cur.leader)
            cur = direct[cur.leader]
        resolved[follower] = MimicJoint(follower, cur.leader, mult, off)
    return resolved


class MimicCoupling:
    """The constant map ``q_t = G q + o_t``, ``v_t = G v`` of a tree with mimic joints.

    Parameters
    ----------
    model : pinocchio.Model
        The tree with the followers as ordinary joints (continuous joints already angles,
        see :mod:`.coordinates`).
    mimics : sequence of MimicJoint
        Declarations whose follower is a joint of ``model`` (chains allowed).

    Attributes
    ----------
    followers : dict of str to MimicJoint
        Each follower with its ultimate leader, multiplier and offset.
    G_q : numpy.ndarray, shape (model.nq, nq)
        Configuration map (``G_q == G_v`` when every joint is 1-DoF).
    offset_q : numpy.ndarray, shape (model.nq,)
        ``o_t`` (rad or m at the followers' coordinates, 0 elsewhere).
    G_v : numpy.ndarray, shape (model.nv, nv)
        Velocity map ``G``.
    kept_q, kept_v : numpy.ndarray of int
        Indices of the reduced coordinates in ``q_t`` and ``v_t``.
    kept_joints : list of int
        Pinocchio ids of the joints that are not followers, in order.

    Raises
    ------
    UnsupportedJointError
        A follower or a leader that is not a 1-DoF joint with one coordinate.
    MimicJointError
        A follower whose leader is not a joint of the model (e.g. a fixed joint).
    """

    def __init__(
        self, model: pin.Model, mimics: Sequence[MimicJoint], source: str = "<xml string>"
    ) -> None:
        resolved = resolve_chains(mimics, source)
        resolved = {f: m for f, m in resolved.items() if model.existJointName(f)}
        orphans = [m for m in resolved.values() if not model.existJointName(m.leader)]
        if orphans:
            followers = [m.follower for m in orphans]
            leaders = sorted({m.leader for m in orphans})
            raise MimicJointError(
                followers,
                leaders,
                f"mimic joint(s) {', '.join(map(repr, followers))} copy "
                f"{', '.join(map(repr, leaders))}, not a moving joint of the model (absent "
                "from the URDF, fixed, or locked), so the coupling cannot be applied; fix "
                f'the <mimic joint="..."> names, or lock the followers '
                f"(locked_joints={followers!r})",
            )
        for name in {*resolved, *(m.leader for m in resolved.values())}:
            jm = model.joints[model.getJointId(name)]
            if jm.nq != 1 or jm.nv != 1:
                raise UnsupportedJointError(
                    name,
                    jm.shortname(),
                    "mimic couplings are supported between 1-DoF joints (revolute, "
                    "continuous, prismatic, helical)",
                )
        self.followers: dict[str, MimicJoint] = resolved
        nq_t, nv_t = model.nq, model.nv
        kept = [j for j in range(1, model.njoints) if model.names[j] not in resolved]
        self.kept_joints = kept
        kept_q = [
            i for j in kept for i in range(model.idx_qs[j], model.idx_qs[j] + model.nqs[j])
        ]
        kept_v = [
            i for j in kept for i in range(model.idx_vs[j], model.idx_vs[j] + model.nvs[j])
        ]
        self.kept_q = np.array(kept_q, dtype=int)
        self.kept_v = np.array(kept_v, dtype=int)
        self.nq, self.nv = len(kept_q), len(kept_v)
        G_q, G_v = np.zeros((nq_t, self.nq)), np.zeros((nv_t, self.nv))
        G_q[self.kept_q, np.arange(self.nq)] = 1.0
        G_v[self.kept_v, np.arange(self.nv)] = 1.0
        offset = np.zeros(nq_t)
        q_col = {int(i): k for k, i in enumerate(kept_q)}
        v_col = {int(i): k for k, i in enumerate(kept_v)}
        for m in resolved.values():
            jf, jl = model.getJointId(m.follower), model.getJointId(m.leader)
            G_q[model.idx_qs[jf], q_col[model.idx_qs[jl]]] = m.multiplier
            G_v[model.idx_vs[jf], v_col[model.idx_vs[jl]]] = m.multiplier
            offset[model.idx_qs[jf]] = m.offset
        self.G_q, self.G_v, self.offset_q = G_q, G_v, offset
        self.G_vT = np.ascontiguousarray(G_v.T)
        for arr in (G_q, G_v, offset, self.G_vT, self.kept_q, self.kept_v):
            arr.setflags(write=False)

    def tree_configuration(self, q: np.ndarray) -> np.ndarray:
        """``q_t = G_q q + o_t``, shape ``(model.nq,)``."""
        return self.G_q @ q + self.offset_q

    def tree_velocity(self, v: np.ndarray) -> np.ndarray:
        """``v_t = G v``, shape ``(model.nv,)`` (also for accelerations)."""
        return self.G_v @ v

    def reduce_torque(self, tau_t: np.ndarray) -> np.ndarray:
        """``G^T tau_t`` (also for regressor rows), shape ``(nv,)`` or ``(nv, p)``."""
        return self.G_vT @ tau_t

    def reduced_configuration(self, q_t: np.ndarray) -> np.ndarray:
        """Return the kept coordinates of a tree configuration, shape ``(nq,)``."""
        return np.asarray(q_t)[self.kept_q]
