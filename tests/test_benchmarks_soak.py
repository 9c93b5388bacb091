"""A shortened soak (benchmarks/soak.py): the same runs, seconds instead of hours."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

SOAK = Path(__file__).parents[1] / "benchmarks" / "soak.py"


@pytest.fixture(scope="module")
def soak():
    spec = importlib.util.spec_from_file_location("soak", SOAK)
    module = importlib.util.module_from_spec(spec)
    sys.modules["soak"] = module  # its dataclass looks its module up
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        del sys.modules["soak"]


def test_short_mit_arm_periodic_soak_stays_bounded(soak):
    fig = soak.soak("mit_periodic", 10.0)
    # Measured (10 s, every imperfection on, robust default): no NaN, no saturation, the
    # estimates at most 0.27x the largest true parameter, the worst error 0.22 deg in any
    # tenth; the full hour (README, "Reliability") stays within the same bounds.
    assert fig["nan_count"] == 0 and fig["diverged"] is None
    assert fig["saturated_share"] == 0.0 and fig["warnings"] == []
    assert max(d["growth"] for d in fig["deciles"]) < 0.5
    assert max(d["worst_error_deg"] for d in fig["deciles"]) < 0.3
    # the log is preallocated: 42 kB per simulated second for 2 joints and 4 parameters
    assert fig["log_bytes_per_sim_s"] == pytest.approx(42_000, rel=0.05)


def test_short_panda_payload_soak_stays_bounded(soak):
    fig = soak.soak("panda_payload", 1.0)
    # Measured (1 s at 1 kHz, from the 1 kg sphere prior): no NaN, no warning, the
    # estimates at most 1.22x the payload's 2 kg, the worst error 0.50 deg while learning
    assert fig["nan_count"] == 0 and fig["diverged"] is None and fig["warnings"] == []
    assert max(d["growth"] for d in fig["deciles"]) < 2.0
    assert max(d["worst_error_deg"] for d in fig["deciles"]) < 1.0
