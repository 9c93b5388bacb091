"""The model interface every controller and the simulator work with.

Anything that has these attributes and methods is a model for regressor_ctrl: the URDF
models (:class:`regressor_ctrl.RobotModel`), the reduced closed-chain models, the paper's
closed-form MIT arm, or a user's own hand-written model. The protocol is structural
(:class:`typing.Protocol`): no inheritance is needed.

Conventions
-----------
- SI units, radians. ``q`` has shape ``(nq,)``, ``v``, ``vr``, ``ar``, ``tau`` have
  shape ``(nv,)``. The controllers require ``nq == nv`` (one coordinate per DoF: revolute,
  continuous (one unbounded angle, see ``docs/coordinates.md``) and prismatic joints, or
  a closed chain reduced to its independent coordinates).
- The dynamics are ``H(q) a + C(q, v) v + g(q) = tau`` with ``C`` skew-consistent:
  ``dH/dt - 2 C`` is skew-symmetric.
- The parameters ``pi`` (shape ``(n_params,)``) enter linearly:
  ``regressor(q, v, vr, ar) @ pi == H(q) ar + C(q, v) vr + g(q)`` (+ any friction terms
  the model declares, which depend on ``v`` only).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["DynamicsModel", "KinematicModel", "implements"]


@runtime_checkable
class DynamicsModel(Protocol):
    """Linear-in-parameters rigid-body dynamics (see the module docstring)."""

    @property
    def nq(self) -> int:
        """Size of the configuration vector ``q``."""
        ...

    @property
    def nv(self) -> int:
        """Number of degrees of freedom (size of ``v``)."""
        ...

    @property
    def n_params(self) -> int:
        """Number of dynamic parameters, ``p``."""
        ...

    @property
    def parameters(self) -> np.ndarray:
        """Nominal parameter vector ``pi``, shape ``(p,)`` (SI units)."""
        ...

    @property
    def parameter_names(self) -> list[str]:
        """One readable name per entry of :attr:`parameters`."""
        ...

    def regressor(
        self, q: np.ndarray, v: np.ndarray, vr: np.ndarray, ar: np.ndarray
    ) -> np.ndarray:
        """Slotine-Li regressor ``Y(q, v, vr, ar)``, shape ``(nv, p)``.

        ``Y @ pi == H(q) ar + C(q, v) vr + g(q)``.
        """
        ...

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Inertia matrix ``H(q)``, shape ``(nv, nv)``, symmetric positive definite."""
        ...

    def coriolis_matrix(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Skew-consistent Coriolis matrix ``C(q, v)``, shape ``(nv, nv)``."""
        ...

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torque ``g(q)``, shape ``(nv,)`` (N.m or N)."""
        ...

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Joint acceleration ``a = H^-1 (tau - C v - g)``, shape ``(nv,)``."""
        ...


@runtime_checkable
class KinematicModel(Protocol):
    """A model that can place and differentiate a named frame (for Cartesian control)."""

    def frame_position(self, q: np.ndarray, frame: str) -> np.ndarray:
        """World position of ``frame``, shape ``(3,)`` (m)."""
        ...

    def frame_jacobian(self, q: np.ndarray, frame: str) -> np.ndarray:
        """Linear-velocity Jacobian of ``frame`` in world axes, shape ``(3, nv)``."""
        ...

    def frame_jacobian_dot_v(self, q: np.ndarray, v: np.ndarray, frame: str) -> np.ndarray:
        """``dJ/dt @ v`` for :meth:`frame_jacobian`, shape ``(3,)`` (m/s^2)."""
        ...


def implements(obj: object, protocol: type) -> bool:
    """Whether ``obj`` has every public member of ``protocol``, as :func:`hasattr` sees them.

    ``isinstance(obj, DynamicsModel)`` answers differently across Python versions for an
    object that provides members through ``__getattr__`` (a wrapper delegating to a
    model): from Python 3.12 on, ``isinstance`` looks protocol members up statically and
    no longer sees them. The library checks its inputs with this function so that the
    same object is accepted on every supported Python.

    Parameters
    ----------
    obj : object
        The candidate model.
    protocol : type
        :class:`DynamicsModel`, :class:`KinematicModel` or another protocol class.

    Returns
    -------
    bool
        ``True`` when every public attribute the protocol declares is present on ``obj``.
    """
    members = [name for name in vars(protocol) if not name.startswith("_")]
    return all(hasattr(obj, name) for name in members)
