"""The report of the case study (regressor_ctrl.case_study.report): findings, JSON, table.

On the session's one run of the default case study (``case_study_results``, conftest.py).
"""

from __future__ import annotations

import json

import pytest

from regressor_ctrl.case_study import (
    LARGE_LOAD_MASS,
    CaseStudyConfig,
    run_case_study,
)


@pytest.fixture
def results(case_study_results):
    """The session's one run of the default case study (tests/conftest.py)."""
    return case_study_results


def test_all_paper_findings_hold(results):
    findings = results.findings()
    assert findings == dict.fromkeys(findings, True), results.table()
    assert results.plant.startswith("reduced closed-chain")


def test_results_json_has_the_issue_shape(results, tmp_path):
    paths = results.save(tmp_path)
    data = json.loads((tmp_path / "results.json").read_text())
    assert list(data["scenarios"]) == ["no_load", "large_load", "large_load_warm"]
    for runs in data["scenarios"].values():
        assert list(runs) == ["pd", "computed_torque", "adaptive"]
        for run in runs.values():
            assert {"max_error_deg", "max_error_deg_after_0.5s", "final_error_deg",
                    "a_hat_final", "a_true"} <= set(run)  # fmt: skip
    assert data["scenarios"]["no_load"]["pd"]["a_hat_final"] == []  # PD has no parameters
    assert data["load"]["mass_kg"] == LARGE_LOAD_MASS
    assert len(paths) == 10 and all(p.stat().st_size > 0 for p in paths)
    table = results.table()
    assert "large_load_warm" in table and "a_true" in table
    assert "max|e| 0-0.5s" in table and "max|e| 0.5-1s" in table  # the config's windows


def test_table_headers_follow_the_configured_windows():
    config = CaseStudyConfig(plant="closed_form", motion_time=0.4, duration=0.8)
    results = run_case_study(config, scenarios=["no_load"])
    table = results.table()
    assert "max|e| 0-0.4s" in table and "max|e| 0.4-0.8s" in table
    assert "0.5" not in table.splitlines()[1]
    # the JSON names the regulation window by where it starts, and says what each is
    data = results.to_dict()
    run = data["scenarios"]["no_load"]["adaptive"]
    assert "max_error_deg_after_0.4s" in run and "max_error_deg_after_0.5s" not in run
    assert data["windows_s"] == {
        "max_error_deg": [0.0, 0.4],
        "max_error_deg_after_0.4s": [0.4, 0.8],
        "error_end_of_motion_deg": 0.4,
    }
