"""Running a sweep: backends, the journal of written rows, resume, progress, the outputs.

:func:`run_sweep` expands the spec, skips the runs already in the journal when resuming,
sends the others to a backend (:mod:`regressor_ctrl.sweep.backends`) and appends each row
to ``OUT/rows.jsonl`` as soon as it arrives (one JSON object per line, flushed; floats are
written with ``repr`` so they read back bit for bit). At the end it writes

- ``results.parquet`` and ``results.csv``: the tidy table, one row per run sorted by
  ``run_id`` (columns: :mod:`regressor_ctrl.sweep.runs`);
- ``paired.csv`` and ``summary.json``: the paired statistics
  (:func:`regressor_ctrl.sweep.report.paired_statistics`);
- ``spec.json``: the parsed spec, every default written out;
- figures ``errors_by_controller.png`` and ``estimate_error_vs_mass.png`` (with
  matplotlib).

An interrupted sweep (Ctrl-C, a killed job, a lost machine) keeps every row written to the
journal; ``run_sweep(..., resume=True)`` (``--resume``) checks that the journal belongs to
the same spec (its digest) and runs only the missing runs.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from ..exceptions import SweepError
from .backends import map_tasks
from .runs import expand, run_task
from .spec import SweepSpec

__all__ = ["JOURNAL", "ProgressBar", "SweepResults", "read_journal", "run_sweep"]

#: File name of the journal of written rows.
JOURNAL = "rows.jsonl"


class ProgressBar:
    """``runs done / total``, percentage, elapsed time and ETA on one line of ``stream``.

    On a terminal the line is redrawn in place (at most 10 times a second); otherwise a
    line is printed at every 10 % and at the end. The ETA is the mean time per run done in
    this session times the runs left.
    """

    def __init__(
        self, total: int, *, done: int = 0, stream: TextIO | None = None, label: str = "sweep"
    ) -> None:
        self.total, self.done, self.label = total, done, label
        self.stream = sys.stderr if stream is None else stream
        self._start_done = done
        self._t0 = time.perf_counter()
        self._last_draw = -math.inf
        self._last_decile = -1
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    @staticmethod
    def _clock(seconds: float) -> str:
        if not math.isfinite(seconds):
            return "--:--"
        s = round(seconds)
        return (
            f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
            if s >= 3600
            else f"{s // 60:02d}:{s % 60:02d}"
        )

    def text(self) -> str:
        """Return the current progress line."""
        elapsed = time.perf_counter() - self._t0
        new = self.done - self._start_done
        left = self.total - self.done
        eta = elapsed / new * left if new > 0 else math.inf
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * round(20 * frac)
        return (
            f"{self.label} [{bar:<20}] {self.done}/{self.total} runs {100 * frac:3.0f}% "
            f"elapsed {self._clock(elapsed)} ETA {self._clock(eta if left else 0.0)}"
        )

    def update(self, n: int = 1) -> None:
        """Count ``n`` more runs done and redraw if due."""
        self.done += n
        now = time.perf_counter()
        if self._tty:
            if now - self._last_draw >= 0.1 or self.done >= self.total:
                self.stream.write("\r" + self.text())
                self.stream.flush()
                self._last_draw = now
        else:
            decile = int(10 * self.done / self.total) if self.total else 10
            if decile > self._last_decile or self.done >= self.total:
                self._last_decile = decile
                self.stream.write(self.text() + "\n")
                self.stream.flush()

    def close(self) -> None:
        """End the line (terminal)."""
        if self._tty:
            self.stream.write("\r" + self.text() + "\n")
            self.stream.flush()


@dataclass
class SweepResults:
    """The outcome of :func:`run_sweep`.

    Attributes
    ----------
    spec : SweepSpec
    table : pandas.DataFrame
        One row per run, sorted by ``run_id``.
    paired : pandas.DataFrame
        Paired differences per scenario group (see
        :func:`~regressor_ctrl.sweep.report.paired_statistics`).
    summary : dict
        Totals, timings and the pooled paired statistics.
    files : list of Path
        Files written (empty without ``out``).
    """

    spec: SweepSpec
    table: Any
    paired: Any
    summary: dict[str, Any]
    files: list[Path] = field(default_factory=list)


def _dumps(row: dict[str, Any]) -> str:
    return json.dumps(row, allow_nan=True, separators=(",", ":"))


def read_journal(path: str | os.PathLike) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Return ``(header, rows)`` of a journal; a truncated last line is ignored."""
    header: dict[str, Any] = {}
    rows: list[dict[str, Any]] = []
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
        except json.JSONDecodeError:
            if i >= len(lines) - 2:  # the line being written when the sweep stopped
                continue
            raise SweepError(f"{path}: line {i + 1} is not valid JSON") from None
        if i == 0 and "sweep_digest" in obj:
            header = obj
        else:
            rows.append(obj)
    return header, rows


def _table(rows: list[dict[str, Any]]) -> Any:
    import pandas as pd

    table = pd.DataFrame(rows)
    if not table.empty:
        table = table.sort_values("run_id", kind="stable").reset_index(drop=True)
    return table


def run_sweep(
    spec: SweepSpec,
    out: str | os.PathLike | None = None,
    *,
    backend: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    ray_address: str | None = None,
    resume: bool = False,
    progress: bool | TextIO = False,
    figures: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
    max_retries: int = 3,
) -> SweepResults:
    """Run every run of ``spec`` and collect the table (see the module docstring).

    Parameters
    ----------
    spec : SweepSpec
        The sweep (:func:`~regressor_ctrl.sweep.load_spec` or ``SweepSpec.from_dict``).
    out : path, optional
        Output folder (created). Without it nothing is written and nothing can be resumed.
    backend, workers, scheduler, ray_address, max_retries
        See :func:`~regressor_ctrl.sweep.backends.map_tasks`.
    resume : bool
        Continue the sweep whose journal is in ``out``; without it, ``out`` must not hold
        a journal already.
    progress : bool or file
        Show a :class:`ProgressBar` (on stderr, or on the given stream).
    figures : bool
        Write the summary figures (needs matplotlib).
    on_row : callable, optional
        Called with each row as it arrives (after it is written to the journal).

    Returns
    -------
    SweepResults

    Raises
    ------
    SweepError
        ``out`` already holds another sweep's journal (or one without ``resume``), a
        backend problem, workers lost more than ``max_retries`` times.
    """
    from .report import paired_statistics, save_figures, summarize

    tasks = expand(spec)
    digest = spec.digest()
    rows: list[dict[str, Any]] = []
    journal_file: TextIO | None = None
    files: list[Path] = []
    if out is not None:
        if not str(out).strip():
            raise SweepError(
                "the output folder name is empty: give a folder (or '.' for the current one)"
            )
        out = Path(out)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise SweepError(f"cannot create the output folder {out}: {err}") from None
        journal = out / JOURNAL
        if journal.exists():
            if not resume:
                raise SweepError(
                    f"{out} already holds a sweep ({JOURNAL}); pass --resume to continue it "
                    "or choose another --out"
                )
            header, rows = read_journal(journal)
            if header.get("sweep_digest") != digest:
                raise SweepError(
                    f"{journal} belongs to another spec (digest "
                    f"{header.get('sweep_digest')!r}, this spec {digest!r}); use another --out"
                )
            # rewrite the journal without a line cut by the interruption, then append
            tmp = journal.with_suffix(".tmp")
            tmp.write_text("".join(_dumps(r) + "\n" for r in [header, *rows]), "utf-8")
            os.replace(tmp, journal)
            journal_file = open(journal, "a", encoding="utf-8")  # noqa: SIM115
        else:
            journal_file = open(journal, "w", encoding="utf-8")  # noqa: SIM115
            journal_file.write(
                _dumps({"sweep_digest": digest, "name": spec.name, "n_runs": len(tasks)})
                + "\n"
            )
            journal_file.flush()
    done_ids = {int(r["run_id"]) for r in rows}
    rows = [r for r in rows if int(r["run_id"]) < len(tasks)]
    todo = [t for t in tasks if t.run_id not in done_ids]
    bar = None
    if progress:
        stream = progress if not isinstance(progress, bool) else None
        bar = ProgressBar(
            len(tasks), done=len(tasks) - len(todo), stream=stream, label=spec.name
        )
    started = time.perf_counter()
    try:
        for row in map_tasks(
            run_task,
            todo,
            backend=backend,
            workers=workers,
            scheduler=scheduler,
            ray_address=ray_address,
            max_retries=max_retries,
        ):
            if journal_file is not None:
                journal_file.write(_dumps(row) + "\n")
                journal_file.flush()
            rows.append(row)
            if bar is not None:
                bar.update()
            if on_row is not None:
                on_row(row)
    finally:
        if journal_file is not None:
            journal_file.close()
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - started
    if out is not None:  # the table always comes from the journal, fresh or resumed
        _, rows = read_journal(Path(out) / JOURNAL)
    table = _table(rows)
    paired = paired_statistics(table)
    summary = summarize(spec, table, paired)
    summary["timing"] = {
        "backend": backend,
        "runs_this_session": len(todo),
        "wall_time_s": wall,
        "resumed_rows": len(tasks) - len(todo),
    }
    if out is not None:
        out = Path(out)
        table.to_parquet(out / "results.parquet", index=False)
        table.to_csv(out / "results.csv", index=False)
        paired.to_csv(out / "paired.csv", index=False)
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", "utf-8")
        (out / "spec.json").write_text(
            json.dumps(spec.to_dict(), indent=2, default=str) + "\n", "utf-8"
        )
        files = [
            out / n
            for n in (
                "results.parquet",
                "results.csv",
                "paired.csv",
                "summary.json",
                "spec.json",
            )
        ]
        if figures:
            files += save_figures(table, out)
    return SweepResults(spec=spec, table=table, paired=paired, summary=summary, files=files)
