from __future__ import annotations

import io
import json

import pandas as pd
import pytest

from regressor_ctrl.exceptions import SweepError
from regressor_ctrl.sweep import ProgressBar, SweepSpec, read_journal, run_sweep
from sweep_support import SMALL_SWEEP_SATURATES, small_sweep, turn_slide_sweep

pytestmark = pytest.mark.filterwarnings(SMALL_SWEEP_SATURATES)


@pytest.fixture(scope="module")
def spec():
    return SweepSpec.from_dict(small_sweep())


@pytest.fixture(scope="module")
def reference(spec, tmp_path_factory):
    """The small sweep run in this process, with its output folder."""
    out = tmp_path_factory.mktemp("sweep") / "ref"
    return run_sweep(spec, out, backend="serial"), out


def test_outputs_and_table(reference, spec):
    results, out = reference
    table = results.table
    assert list(table["run_id"]) == list(range(12))
    for name in (
        "results.parquet",
        "results.csv",
        "paired.csv",
        "summary.json",
        "spec.json",
        "rows.jsonl",
        "errors_by_controller.png",
        "estimate_error_vs_mass.png",
    ):
        assert (out / name).is_file(), name
    assert pd.read_parquet(out / "results.parquet").equals(table)
    csv = pd.read_csv(out / "results.csv", keep_default_na=False, na_values=["NaN", ""])
    assert csv["max_error_deg"].tolist() == pytest.approx(
        table["max_error_deg"].tolist(), rel=1e-15
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_runs"] == 12 and summary["n_scenarios"] == 4
    assert summary["digest"] == spec.digest()
    assert set(summary["controllers"]) == {"pd", "ct", "adaptive"}


def test_in_memory_table_equals_the_journal_table(reference, spec):
    """Rows read back from the JSON journal are bit-identical to the rows computed."""
    results, _ = reference
    again = run_sweep(spec, backend="serial", figures=False)
    assert again.table.equals(results.table)


def test_rerun_identical(reference, spec, tmp_path):
    results, _ = reference
    rerun = run_sweep(spec, tmp_path / "again", backend="serial", figures=False)
    assert rerun.table.equals(results.table)


def test_existing_output_needs_resume(reference, spec):
    _, out = reference
    with pytest.raises(SweepError, match=r"already holds a sweep.*--resume"):
        run_sweep(spec, out, backend="serial")
    other = SweepSpec.from_dict(small_sweep(seed=8))
    with pytest.raises(SweepError, match="belongs to another spec"):
        run_sweep(other, out, backend="serial", resume=True)


def test_interrupted_sweep_resumes_from_the_rows_written(reference, spec, tmp_path):
    results, _ = reference
    out = tmp_path / "cut"
    seen: list[int] = []

    def stop_after_five(row):
        seen.append(row["run_id"])
        if len(seen) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, backend="serial", on_row=stop_after_five)
    header, rows = read_journal(out / "rows.jsonl")
    assert header["sweep_digest"] == spec.digest() and len(rows) == 5
    # a write cut in the middle of a line is ignored on resume
    with open(out / "rows.jsonl", "a", encoding="utf-8") as f:
        f.write('{"run_id": 11, "contr')
    computed: list[int] = []
    resumed = run_sweep(
        spec,
        out,
        backend="serial",
        resume=True,
        figures=False,
        on_row=lambda r: computed.append(r["run_id"]),
    )
    assert sorted(computed) == list(range(5, 12))  # only the missing runs
    assert resumed.summary["timing"]["resumed_rows"] == 5
    assert resumed.table.equals(results.table)


def test_progress_bar_text():
    stream = io.StringIO()
    bar = ProgressBar(40, done=10, stream=stream, label="s")
    assert bar.text().startswith(
        "s [#####               ] 10/40 runs  25% elapsed 00:00 ETA --:--"
    )
    bar.update(2)
    line = stream.getvalue().splitlines()[-1]
    assert "12/40 runs  30%" in line and "ETA --:--" not in line
    assert ProgressBar._clock(3725.0) == "1:02:05" and ProgressBar._clock(65.0) == "01:05"


def test_a_robot_with_a_prismatic_joint_is_swept_in_deg_and_mm(tmp_path):
    """Paired statistics and the summary per unit: deg for the turn, mm for the slide."""
    results = run_sweep(SweepSpec.from_dict(turn_slide_sweep()), tmp_path, backend="serial")
    table = results.table
    assert len(table) == 4 and not table["diverged"].any()
    assert set(results.paired["metric"]) == {
        "max_error_deg",
        "rms_error_deg",
        "max_error_mm",
        "rms_error_mm",
    }
    ad = results.summary["controllers"]["adaptive"]
    assert ad["max_error_mm_median"] == pytest.approx(table["max_error_mm"][1::2].median())
    assert ad["max_error_deg_median"] == pytest.approx(table["max_error_deg"][1::2].median())
    paired = {p["metric"]: p for p in results.summary["paired"]}
    d = table["max_error_mm"][1::2].to_numpy() - table["max_error_mm"][0::2].to_numpy()
    assert paired["max_error_mm"]["mean_diff"] == pytest.approx(d.mean(), rel=1e-12)
    assert (tmp_path / "errors_by_controller.png").is_file()
    assert pd.read_parquet(tmp_path / "results.parquet").equals(table)
