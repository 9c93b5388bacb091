"""Monte-Carlo sweeps: payloads x controllers x seeds, on a laptop or a cluster.

A sweep is described by a TOML file or a dictionary (:mod:`regressor_ctrl.sweep.spec`),
expanded into paired runs (:mod:`regressor_ctrl.sweep.runs`), executed by a plain loop,
local processes, Dask distributed or Ray (:mod:`regressor_ctrl.sweep.backends`), journaled
and resumable (:mod:`regressor_ctrl.sweep.engine`), and summarised with paired statistics
and figures (:mod:`regressor_ctrl.sweep.report`). Needs the ``sweep`` extra (pandas,
pyarrow, scipy; ``tomli`` on Python 3.10); Dask and Ray are the extras ``dask`` and ``ray``.

Usage::

    from regressor_ctrl.sweep import load_spec, run_sweep

    spec = load_spec("examples/sweeps/mit_arm_payloads.toml")
    results = run_sweep(spec, "out", progress=True)      # local processes
    results.table                                         # one row per run
"""

from __future__ import annotations

from .backends import BACKENDS, map_tasks
from .engine import ProgressBar, SweepResults, read_journal, run_sweep
from .report import paired_statistics, save_figures, summarize
from .runs import RunTask, Scenario, expand, run_task, scenarios
from .spec import (
    ADAPTATION_OPTION_DEFAULTS,
    ControllerSpec,
    Distribution,
    ImperfectionsSpec,
    PayloadSpec,
    RobotSpec,
    SweepSpec,
    TrajectorySpec,
    load_spec,
)

__all__ = [
    "ADAPTATION_OPTION_DEFAULTS",
    "BACKENDS",
    "ControllerSpec",
    "Distribution",
    "ImperfectionsSpec",
    "PayloadSpec",
    "ProgressBar",
    "RobotSpec",
    "RunTask",
    "Scenario",
    "SweepResults",
    "SweepSpec",
    "TrajectorySpec",
    "expand",
    "load_spec",
    "map_tasks",
    "paired_statistics",
    "read_journal",
    "run_sweep",
    "run_task",
    "save_figures",
    "scenarios",
    "summarize",
]
