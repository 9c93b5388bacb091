"""Optional extra parameter columns: rotor inertia and friction per degree of freedom.

With extra columns the linear-in-parameters identity becomes

    Y(q, v, vr, ar) pi = H(q) ar + C(q, v) vr + g(q)
                         + armature * ar + fv * v + fc * phi(v)        (elementwise)

where, per degree of freedom k,

- ``armature[k]`` is the reflected rotor inertia (kg.m^2 or kg), Pinocchio's
  ``model.armature`` (it is part of ``H(q)`` returned by :meth:`RobotModel.mass_matrix`);
- ``fv[k]`` is the viscous friction coefficient (N.m.s/rad or N.s/m), the URDF
  ``<dynamics damping>`` (Pinocchio's ``model.damping``);
- ``fc[k]`` is the Coulomb friction level (N.m or N), the URDF ``<dynamics friction>``
  (Pinocchio's ``model.friction``).

Coulomb model: ``phi(v) = tanh(v / eps)`` with ``eps = COULOMB_EPS = 1e-3`` (rad/s or m/s),
a smooth sign: ``phi(0) = 0``, and ``|phi(v) - sign(v)| < 1e-8`` for ``|v| > 0.01``.
It is smooth so that simulators integrating the model do not chatter.

The friction terms depend on the measured velocity ``v`` only (not on ``vr``), which is
what a friction-compensating adaptive controller needs: ``Y`` stays linear in
``(fv, fc)`` and the Lyapunov argument is unchanged (friction is dissipative).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from .._validation import as_names
from ..exceptions import InvalidInputError

__all__ = [
    "COULOMB_EPS",
    "EXTRA_COLUMN_KINDS",
    "coulomb_phi",
    "extra_parameter_names",
    "normalize_extra_columns",
]

#: Velocity scale (rad/s or m/s) of the smooth Coulomb model ``tanh(v / eps)``.
COULOMB_EPS = 1e-3
#: The accepted kinds of extra columns, in the order they are stacked.
EXTRA_COLUMN_KINDS: tuple[str, ...] = ("armature", "viscous", "coulomb")


def coulomb_phi(v: np.ndarray) -> np.ndarray:
    """Smooth sign ``phi(v) = tanh(v / COULOMB_EPS)``, elementwise; ``phi(0) = 0``.

    Parameters
    ----------
    v : array_like, any shape (typically ``(nv,)``)
        Joint velocities (rad/s or m/s).

    Returns
    -------
    numpy.ndarray, same shape as ``v``
        Dimensionless values in ``(-1, 1)``; the Coulomb torque is ``fc * phi(v)`` (N.m
        or N). ``|phi(v) - sign(v)| < 1e-8`` for ``|v| > 0.01`` (``COULOMB_EPS = 1e-3``).
    """
    return np.tanh(np.asarray(v, dtype=np.float64) * (1.0 / COULOMB_EPS))


def normalize_extra_columns(extra: Iterable[str] | str) -> tuple[str, ...]:
    """Check the requested kinds and return them in canonical order.

    Raises
    ------
    InvalidInputError
        On an unknown kind (the message lists the accepted ones).
    """
    requested = list(as_names("extra_columns", extra, "column kind"))
    for kind in requested:
        if kind not in EXTRA_COLUMN_KINDS:
            raise InvalidInputError(
                f"unknown extra column kind {kind!r}; choose among {list(EXTRA_COLUMN_KINDS)}"
            )
    return tuple(k for k in EXTRA_COLUMN_KINDS if k in requested)


def extra_parameter_names(kinds: Sequence[str], dof_names: Sequence[str]) -> list[str]:
    """``["<dof>.armature", ..., "<dof>.viscous", ..., "<dof>.coulomb", ...]``."""
    return [f"{d}.{k}" for k in kinds for d in dof_names]
