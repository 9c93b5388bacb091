"""Shared by the second-engine checks (tests/test_cross_check_*.py): the files compared."""

from __future__ import annotations

import os
from pathlib import Path

from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

DATA = Path(__file__).parent / "data"

#: The URDFs with a <loop_closure>: name -> path.
CLOSED_CHAINS: dict[str, Path] = {
    "mit_arm": Path(MIT_ARM_URDF),  # parallelogram, horizontal plane
    "skewed_arm": DATA / "skewed_arm.urdf",  # skewed four-bar, vertical plane (gravity)
    "crank_rocker": DATA / "crank_rocker.urdf",
}

#: Open trees of example-robot-data that are compared too.
EXAMPLE_ROBOTS: tuple[str, ...] = ("panda", "ur5")


def example_robot_urdf(name: str) -> Path:
    """Path of the URDF file of an example-robot-data robot."""
    import example_robot_data as erd
    from example_robot_data.utils import getModelPath

    loader = erd.ROBOTS[name]
    rel = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    return Path(getModelPath(rel)) / rel
