"""Ready-made models: the paper's MIT arm in closed form, and its URDF's parameter map."""

from __future__ import annotations

from .mit_arm import (
    DRAWING_PARAMETERS,
    ELBOW_RANGE_DEG,
    LINK_LENGTHS,
    MIT_ARM_URDF,
    SHOULDER_RANGE_DEG,
    PaperArmModel,
    mit_arm_urdf_path,
    paper_parameter_map,
    paper_parameters,
    paper_parameters_of,
)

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
