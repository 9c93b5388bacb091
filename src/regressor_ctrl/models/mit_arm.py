"""The paper's MIT arm in closed form (Slotine & Li 1988, section 3.2).

A 2-DoF planar arm in the horizontal plane: motor 1 turns link 1 (``q1``), motor 2, at the
base, turns link 2 through a parallelogram four-bar, so ``q2`` is the ABSOLUTE angle of
link 2 and the relative (elbow) angle is ``q2 - q1`` (39..139 deg on the real arm).

With ``c = cos(q2 - q1)``, ``s = sin(q2 - q1)``, ``h = a3 c + a4 s`` and
``h' = dh/d(q2 - q1) = -a3 s + a4 c``::

    H(q)    = [[a1, h], [h, a2]]
    C(q, v) = [[0, h' v2], [-h' v1, 0]]          (Christoffel symbols of H)
    g(q)    = 0                                  (horizontal plane)
    Y(q, v, vr, ar) = [[ar1, 0,   c ar2 - s v2 vr2, s ar2 + c v2 vr2],
                       [0,   ar2, c ar1 + s v1 vr1, s ar1 - c v1 vr1]]

so that ``Y @ a == H ar + C(q, v) vr``. The parameters are
``a = [a1, a2, a3, a4]`` (kg.m^2), see :func:`paper_parameters`.

Sign errors of the printed paper (the derivation from H wins, ``docs/derivations.md``,
section 2; ``tests/test_models_mit_arm.py``
pins the derived form against the Christoffel symbols, ``dH/dt - 2C`` skew-symmetry and a
finite-difference Euler-Lagrange check):

- ``Y14`` is printed ``s ar2 - c v2 vr2``; the derivation gives ``s ar2 + c v2 vr2``.
- ``Y23`` is printed ``c ar1 - s v1 vr1``; the derivation gives ``c ar1 + s v1 vr1``.
- the second dynamics row is printed with ``+ a4 c21 q1dot^2``; it is ``- a4 c21 q1dot^2``
  (and the first row's ``+ a4 c21 q2dot^2`` is right).
The printed C(1,2) and C(2,1) agree with the derivation.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import as_vector
from ..exceptions import InvalidInputError, ModelError, UnknownNameError

__all__ = [
    "DRAWING_PARAMETERS",
    "ELBOW_RANGE_DEG",
    "LINK_LENGTHS",
    "MIT_ARM_URDF",
    "SHOULDER_RANGE_DEG",
    "PaperArmModel",
    "mit_arm_urdf_path",
    "paper_parameter_map",
    "paper_parameters",
    "paper_parameters_of",
]

#: Parameters ``[a1, a2, a3, a4]`` (kg.m^2) the paper computed from the engineering
#: drawings (section 4.2).
DRAWING_PARAMETERS: np.ndarray = np.array([0.11, 0.0285, 0.033, 0.0])
DRAWING_PARAMETERS.setflags(write=False)

#: Link lengths ``(l1, l2)`` in m (paper, section 3.1).
LINK_LENGTHS: tuple[float, float] = (0.37, 0.34)

#: Range of the relative (elbow) angle ``q2 - q1`` in degrees (paper, section 3.1).
ELBOW_RANGE_DEG: tuple[float, float] = (39.0, 139.0)

#: Range of the shoulder angle ``q1`` in degrees. The paper gives none; this is the
#: shoulder joint's limit in ``mit_arm.urdf`` (chosen, see docs/urdf.md).
SHOULDER_RANGE_DEG: tuple[float, float] = (-90.0, 180.0)

_PARAMETER_NAMES = ["a1", "a2", "a3", "a4"]


_FRAMES = ("end_effector", "elbow")


def mit_arm_urdf_path() -> Path:
    """Return the MIT arm URDF's path (package data ``regressor_ctrl/data/mit_arm.urdf``).

    Found through :mod:`importlib.resources` (the one copy; documented in ``docs/urdf.md``).
    """
    return Path(str(resources.files("regressor_ctrl") / "data" / "mit_arm.urdf"))


#: Path of the MIT arm's URDF (the four-bar declared as a ``<loop_closure>``).
MIT_ARM_URDF: Path = mit_arm_urdf_path()


def paper_parameters(
    J1: float,
    J2: float,
    Ja: float,
    Jb: float,
    m2: float,
    ma: float,
    l1: float,
    h2: float,
    ha: float,
    ra: float,
    delta: float,
) -> np.ndarray:
    """Compute the paper's parameters ``a = [a1, a2, a3, a4]`` from physical quantities.

    ``a1 = J1 + Ja + m2 l1^2 + ma ha^2``, ``a2 = J2 + Jb + m2 h2^2 + ma ra^2``,
    ``a3 = m2 h2 l1 cos(delta) - ma ha ra``, ``a4 = m2 h2 l1 sin(delta)``.

    Parameters
    ----------
    J1 : float
        Inertia of link 1 about the shoulder axis (kg.m^2), including anything that turns
        rigidly with ``q1`` (motor 1's rotor) except the coupler's ``ma ha^2``.
    J2 : float
        Inertia of link 2 about its own centre of mass (kg.m^2).
    Ja : float
        Inertia of the coupler ("a", parallel to link 1) about its centre of mass (kg.m^2).
    Jb : float
        Inertia of the crank ("b", turning with ``q2``) about the base axis (kg.m^2),
        including motor 2's rotor.
    m2, ma : float
        Masses of link 2 (with any load) and of the coupler (kg).
    l1 : float
        Length of link 1 (m).
    h2 : float
        Distance from the elbow to link 2's centre of mass (m).
    ha : float
        Distance from the coupler's pivot on the crank to its centre of mass (m).
    ra : float
        Crank length = length of link 2's rear extension (m).
    delta : float
        Angle of link 2's centre of mass from the link's axis (rad).

    Returns
    -------
    numpy.ndarray
        ``[a1, a2, a3, a4]``, shape ``(4,)`` (kg.m^2).
    """
    values = np.array([J1, J2, Ja, Jb, m2, ma, l1, h2, ha, ra, delta], dtype=np.float64)
    if not np.all(np.isfinite(values)):
        raise InvalidInputError("paper_parameters: all arguments must be finite numbers")
    return np.array(
        [
            J1 + Ja + m2 * l1**2 + ma * ha**2,
            J2 + Jb + m2 * h2**2 + ma * ra**2,
            m2 * h2 * l1 * np.cos(delta) - ma * ha * ra,
            m2 * h2 * l1 * np.sin(delta),
        ]
    )


def paper_parameter_map(model: Any) -> np.ndarray:
    """Linear map ``A`` with ``a = A @ pi`` from the MIT-arm URDF model's parameters.

    The paper's formulas (:func:`paper_parameters`) written for the 10-vectors of the
    URDF's bodies (inertia about each joint's origin, all joint axes along z)::

        a1 = link1.Izz + l1^2 link2.m + coupler.Izz   (+ shoulder.armature)
        a2 = link2.Izz + crank.Izz + r^2 coupler.m     (+ crank.armature)
        a3 = l1 link2.mcx - r coupler.mcx
        a4 = -l1 link2.mcy - r coupler.mcy

    with ``l1`` the elbow's offset on link 1 and ``r`` the crank length. ``link2.Izz`` about
    the elbow is ``J2 + m2 h2^2``, ``coupler.Izz`` about its pivot ``Ja + ma ha^2``; the
    paper's ``delta`` is measured clockwise (``link2.mcy = -m2 h2 sin(delta)``). Rotors
    fixed to link 1 / the crank are part of those bodies; rotor inertia as armature columns
    of the actuated joints adds to ``a1`` / ``a2``.

    Parameters
    ----------
    model : ClosedChainModel or RobotModel
        Built from ``mit_arm.urdf`` (bodies ``link1``, ``link2``, ``crank``,
        ``coupler``; joints ``shoulder``, ``elbow``, ``crank``, ``coupler``), possibly with
        other inertial values or a payload merged into ``link2``.

    Returns
    -------
    numpy.ndarray
        ``A``, shape ``(4, model.n_params)``.

    Raises
    ------
    UnknownNameError
        A required joint (elbow, coupler) or body parameter is missing.
    ModelError
        Armature on a passive joint (elbow, coupler): a rotor turning with a relative
        angle is not of the paper's 4-parameter form.
    """
    names = list(model.parameter_names)
    index = {n: i for i, n in enumerate(names)}
    pm = model.pinocchio_model
    offsets = {}
    for joint in ("elbow", "coupler"):
        if not pm.existJointName(joint):
            raise UnknownNameError("joint", joint, list(pm.names)[1:])
        offsets[joint] = float(
            np.linalg.norm(pm.jointPlacements[pm.getJointId(joint)].translation)
        )
    l1, r = offsets["elbow"], offsets["coupler"]
    A = np.zeros((4, len(names)))
    rows = {
        0: {"link1.Izz": 1.0, "link2.m": l1**2, "coupler.Izz": 1.0},
        1: {"link2.Izz": 1.0, "crank.Izz": 1.0, "coupler.m": r**2},
        2: {"link2.mcx": l1, "coupler.mcx": -r},
        3: {"link2.mcy": -l1, "coupler.mcy": -r},
    }
    for row, terms in rows.items():
        for name, coef in terms.items():
            if name not in index:
                raise UnknownNameError("parameter", name, names)
            A[row, index[name]] = coef
    for row, joint in ((0, "shoulder"), (1, "crank")):
        if f"{joint}.armature" in index:
            A[row, index[f"{joint}.armature"]] = 1.0
    pi = np.asarray(model.parameters)
    for joint in ("elbow", "coupler"):
        i = index.get(f"{joint}.armature")
        if i is not None and pi[i] != 0.0:
            raise ModelError(
                f"armature {pi[i]!r} on the passive joint {joint!r} has no place in the "
                "paper's 4-parameter model; put rotor inertia on shoulder/crank only"
            )
    return A


def paper_parameters_of(model: Any) -> np.ndarray:
    """Return ``a = paper_parameter_map(model) @ model.parameters``, shape ``(4,)``."""
    return paper_parameter_map(model) @ np.asarray(model.parameters)


class PaperArmModel:
    """The MIT arm's closed-form model with parameters ``a = [a1, a2, a3, a4]``.

    Satisfies :class:`regressor_ctrl.protocol.DynamicsModel` and
    :class:`regressor_ctrl.protocol.KinematicModel`; see the module docstring for the
    formulas and the sign corrections to the printed paper.

    Parameters
    ----------
    parameters : array_like, shape (4,), optional
        ``[a1, a2, a3, a4]`` in kg.m^2; default :data:`DRAWING_PARAMETERS`.
    link_lengths : tuple of float, optional
        ``(l1, l2)`` in m for the kinematics (default the paper's 0.37 m, 0.34 m).

    Notes
    -----
    Coordinates: ``q = [q1, q2]`` with ``q2`` the ABSOLUTE angle of link 2 from the base
    x axis (rad). Frames: ``"end_effector"`` (tip of link 2, at
    ``l1 e(q1) + l2 e(q2)`` with ``e(t) = (cos t, sin t, 0)``) and ``"elbow"``.
    """

    nq: int = 2
    nv: int = 2
    n_params: int = 4
    joint_names: tuple[str, str] = ("shoulder", "crank")
    extra_columns: tuple = ()

    def __init__(
        self,
        parameters: np.ndarray | None = None,
        *,
        link_lengths: tuple[float, float] = LINK_LENGTHS,
    ) -> None:
        a = DRAWING_PARAMETERS if parameters is None else parameters
        self._a = as_vector("parameters", a, 4).copy()
        self._a.setflags(write=False)
        lengths = as_vector("link_lengths", link_lengths, 2, positive=True)  # m
        self.l1, self.l2 = float(lengths[0]), float(lengths[1])
        self.name = "mit_arm_closed_form"

    def __repr__(self) -> str:
        return f"PaperArmModel(parameters={self._a.tolist()})"

    # --- parameters ---------------------------------------------------------------
    @property
    def parameters(self) -> np.ndarray:
        """``[a1, a2, a3, a4]`` (kg.m^2), read-only, shape ``(4,)``."""
        return self._a

    @property
    def parameter_names(self) -> list[str]:
        """``["a1", "a2", "a3", "a4"]``."""
        return list(_PARAMETER_NAMES)

    def with_parameters(self, parameters: np.ndarray) -> PaperArmModel:
        """Return a copy of this model with ``a = parameters`` (shape ``(4,)``)."""
        return PaperArmModel(parameters, link_lengths=(self.l1, self.l2))

    # --- dynamics -----------------------------------------------------------------
    def _q(self, q: np.ndarray) -> np.ndarray:
        return as_vector("q", q, 2)

    @staticmethod
    def _cs(q: Any) -> tuple[float, float]:
        q1, q2 = as_vector("q", q, 2).tolist()
        return math.cos(q2 - q1), math.sin(q2 - q1)

    def regressor(
        self, q: np.ndarray, v: np.ndarray, vr: np.ndarray, ar: np.ndarray
    ) -> np.ndarray:
        """Slotine-Li regressor ``Y(q, v, vr, ar)``, shape ``(2, 4)``.

        ``Y @ a == H(q) ar + C(q, v) vr`` (derived signs; see the module docstring).
        """
        c, s = self._cs(q)
        v1, v2 = as_vector("v", v, 2).tolist()
        vr1, vr2 = as_vector("vr", vr, 2).tolist()
        ar1, ar2 = as_vector("ar", ar, 2).tolist()
        # Printed paper: Y14 = s ar2 - c v2 vr2 and Y23 = c ar1 - s v1 vr1 (wrong signs).
        return np.array(
            [
                [ar1, 0.0, c * ar2 - s * v2 * vr2, s * ar2 + c * v2 * vr2],
                [0.0, ar2, c * ar1 + s * v1 * vr1, s * ar1 - c * v1 * vr1],
            ]
        )

    def regressor_unchecked(
        self, q: np.ndarray, v: np.ndarray, vr: np.ndarray, ar: np.ndarray
    ) -> np.ndarray:
        """:meth:`regressor` without input validation (the controllers' inner kernel).

        ``q``, ``v``, ``vr``, ``ar`` must be finite float64 arrays of shape ``(2,)``; the
        result is bit for bit :meth:`regressor`'s.
        """
        q1, q2 = q.tolist()
        c, s = math.cos(q2 - q1), math.sin(q2 - q1)
        v1, v2 = v.tolist()
        vr1, vr2 = vr.tolist()
        ar1, ar2 = ar.tolist()
        return np.array(
            [
                [ar1, 0.0, c * ar2 - s * v2 * vr2, s * ar2 + c * v2 * vr2],
                [0.0, ar2, c * ar1 + s * v1 * vr1, s * ar1 - c * v1 * vr1],
            ]
        )

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """``H(q) = [[a1, h], [h, a2]]``, ``h = a3 cos(q2-q1) + a4 sin(q2-q1)``; (2, 2)."""
        c, s = self._cs(q)
        a1, a2, a3, a4 = self._a
        h = a3 * c + a4 * s
        return np.array([[a1, h], [h, a2]])

    def coriolis_matrix(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Christoffel ``C(q, v) = [[0, h' v2], [-h' v1, 0]]``, shape ``(2, 2)``."""
        c, s = self._cs(q)
        v1, v2 = as_vector("v", v, 2).tolist()
        _, _, a3, a4 = self._a
        hp = -a3 * s + a4 * c
        return np.array([[0.0, hp * v2], [-hp * v1, 0.0]])

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Zero: the arm moves in the horizontal plane. Shape ``(2,)``."""
        self._q(q)
        return np.zeros(2)

    def potential_energy_regressor(self, q: np.ndarray) -> np.ndarray:
        """Zero row ``u`` with ``U = u @ a = 0`` (horizontal plane), shape ``(4,)`` (J)."""
        self._q(q)
        return np.zeros(4)

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``tau = H(q) a + C(q, v) v`` (N.m), shape ``(2,)``."""
        return self.regressor(q, v, v, a) @ self._a

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Return ``a = H(q)^-1 (tau - C(q, v) v)`` (rad/s^2), shape ``(2,)``."""
        tau = as_vector("tau", tau, 2)
        rhs = tau - self.coriolis_matrix(q, v) @ as_vector("v", v, 2)
        return np.linalg.solve(self.mass_matrix(q), rhs)

    def forward_dynamics_unchecked(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        """:meth:`forward_dynamics` for float64 ``(2,)`` arrays, not validated.

        The same ``H a = tau - C v`` solved by Cramer's rule, ``det H = a1 a2 - h^2 > 0``
        (the simulator's inner loop; equal to :meth:`forward_dynamics` to rounding).
        """
        q1, q2 = q.tolist()
        v1, v2 = v.tolist()
        t1, t2 = tau.tolist()
        c, s = math.cos(q2 - q1), math.sin(q2 - q1)
        a1, a2, a3, a4 = self._a.tolist()
        h = a3 * c + a4 * s
        hp = -a3 * s + a4 * c
        r1 = t1 - hp * v2 * v2  # tau - C v, C v = [h' v2^2, -h' v1^2]
        r2 = t2 + hp * v1 * v1
        det = a1 * a2 - h * h
        return np.array([(a2 * r1 - h * r2) / det, (a1 * r2 - h * r1) / det])

    # --- configurations -----------------------------------------------------------
    def neutral_configuration(self) -> np.ndarray:
        """``q = [0, 90 deg]``: elbow at a right angle (inside the linkage's range)."""
        return np.array([0.0, np.pi / 2])

    def random_configuration(self, rng: np.random.Generator | None = None) -> np.ndarray:
        """Random ``q`` with ``q1`` in the shoulder range and ``q2 - q1`` in 39..139 deg."""
        rng = np.random.default_rng() if rng is None else rng
        q1 = rng.uniform(*np.deg2rad(SHOULDER_RANGE_DEG))
        return np.array([q1, q1 + rng.uniform(*np.deg2rad(ELBOW_RANGE_DEG))])

    # --- kinematics ---------------------------------------------------------------
    def _check_frame(self, frame: str) -> None:
        if frame not in _FRAMES:
            raise UnknownNameError("frame", frame, list(_FRAMES))

    def frame_position(self, q: np.ndarray, frame: str = "end_effector") -> np.ndarray:
        """World position (m) of ``"end_effector"`` or ``"elbow"``, shape ``(3,)``."""
        self._check_frame(frame)
        q1, q2 = self._q(q)
        p = self.l1 * np.array([np.cos(q1), np.sin(q1), 0.0])
        if frame == "end_effector":
            p = p + self.l2 * np.array([np.cos(q2), np.sin(q2), 0.0])
        return p

    def frame_jacobian(self, q: np.ndarray, frame: str = "end_effector") -> np.ndarray:
        """Linear-velocity Jacobian in world axes, shape ``(3, 2)`` (m/rad)."""
        self._check_frame(frame)
        q1, q2 = self._q(q)
        J = np.zeros((3, 2))
        J[:2, 0] = self.l1 * np.array([-np.sin(q1), np.cos(q1)])
        if frame == "end_effector":
            J[:2, 1] = self.l2 * np.array([-np.sin(q2), np.cos(q2)])
        return J

    def frame_jacobian_dot_v(
        self, q: np.ndarray, v: np.ndarray, frame: str = "end_effector"
    ) -> np.ndarray:
        """``dJ/dt v`` (m/s^2), shape ``(3,)``: the point's acceleration at zero ``a``."""
        self._check_frame(frame)
        q1, q2 = self._q(q)
        v1, v2 = as_vector("v", v, 2)
        out = -self.l1 * v1**2 * np.array([np.cos(q1), np.sin(q1), 0.0])
        if frame == "end_effector":
            out = out - self.l2 * v2**2 * np.array([np.cos(q2), np.sin(q2), 0.0])
        return out
