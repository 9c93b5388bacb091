"""Meshcat visualisation (optional: ``pip install regressor_ctrl[viz]``).

:class:`MeshcatViewer` shows any model (URDF tree, reduced closed chain, raw
``pinocchio.Model``) with a translucent ghost of the desired motion, live during
:func:`regressor_ctrl.simulation.simulate` or replaying a
:class:`~regressor_ctrl.simulation.SimulationLog`. meshcat itself is imported only when a
viewer is created, so importing this package is cheap. The viewer's server listens on the
loopback interface (127.0.0.1) unless ``MeshcatViewer(host=...)`` says otherwise.
"""

from __future__ import annotations

from .geometry import build_visual_model, stick_figure
from .meshcat_viewer import DEFAULT_GHOST_COLOR, DEFAULT_HOST, MeshcatViewer

__all__ = [
    "DEFAULT_GHOST_COLOR",
    "DEFAULT_HOST",
    "MeshcatViewer",
    "build_visual_model",
    "stick_figure",
]
