"""Paired statistics and summary figures of a sweep's results table.

Paired differences. In each scenario (one payload, trajectory, imperfections and noise
seed) every controller saw the same plant and the same noise, so the difference
``d = m(adaptive) - m(reference)`` of a metric ``m`` (``max_error_deg`` or
``rms_error_deg``, the worst revolute joint, deg; for a robot with prismatic joints also
``max_error_mm`` and ``rms_error_mm``, the worst prismatic joint, mm: see
:func:`metrics_of`) removes the scenario's own difficulty. For each
adaptive controller, each reference (every computed-torque and PD controller) and each
scenario group (the scenario without its seed), :func:`paired_statistics` gives the mean of
``d`` over the seeds and its 95 % confidence interval ``mean +- t_{0.975, n-1} s / sqrt(n)``
(Student t, ``s`` the sample standard deviation, ``n`` seeds; NaN for one seed). Negative
means that the adaptive controller has the smaller error. Pairs where either run diverged
are left out of the means and counted.

:func:`summarize` pools them: the mean of ``d`` over all pairs, a 95 % interval over the
scenario groups (the group means as the sample; over the seeds when there is one group),
the share of pairs where the adaptive controller is better, and the share of groups whose
interval lies below 0.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "METRICS",
    "MM_METRICS",
    "metrics_of",
    "paired_statistics",
    "save_figures",
    "summarize",
]

#: Metrics compared for revolute joints (worst revolute joint, deg).
METRICS: tuple[str, ...] = ("max_error_deg", "rms_error_deg")
#: Metrics compared for prismatic joints (worst prismatic joint, mm).
MM_METRICS: tuple[str, ...] = ("max_error_mm", "rms_error_mm")


def metrics_of(table: Any) -> tuple[str, ...]:
    """Return the compared metrics in ``table``: :data:`METRICS`, then :data:`MM_METRICS`.

    A robot with revolute joints only has :data:`METRICS`, one with prismatic joints
    only :data:`MM_METRICS`, a mixed robot both (never a maximum over deg and mm together).
    """
    return tuple(m for m in (*METRICS, *MM_METRICS) if m in table.columns)


def _units(table: Any) -> list[str]:
    """``"deg"`` and / or ``"mm"``: the units of the worst-joint summaries in ``table``."""
    return [u for u in ("deg", "mm") if f"max_error_{u}" in table.columns]


_GROUP = ["payload_index", "trajectory", "imperfections"]


def _t_interval(values: np.ndarray) -> tuple[float, float, float]:
    """``(mean, low, high)``: the 95 % Student-t interval of the mean (NaN for n < 2)."""
    n = values.size
    if n == 0:
        return math.nan, math.nan, math.nan
    mean = float(values.mean())
    if n < 2:
        return mean, math.nan, math.nan
    from scipy.stats import t as student_t

    half = float(student_t.ppf(0.975, n - 1) * values.std(ddof=1) / math.sqrt(n))
    return mean, mean - half, mean + half


def _pairs(table: Any) -> list[tuple[str, str]]:
    kinds = table.groupby("controller", sort=False)["controller_kind"].first()
    adaptive = [c for c, k in kinds.items() if k == "adaptive"]
    refs = [c for c, k in kinds.items() if k in ("computed_torque", "pd")]
    return [(a, r) for a in adaptive for r in refs]


def paired_statistics(table: Any) -> Any:
    """Paired differences adaptive - reference per scenario group (module docstring).

    Parameters
    ----------
    table : pandas.DataFrame
        The results table of :func:`~regressor_ctrl.sweep.run_sweep`.

    Returns
    -------
    pandas.DataFrame
        Columns ``adaptive``, ``reference``, ``metric``, the group columns
        (``payload_index``, ``trajectory``, ``imperfections``), ``payload_mass``,
        ``n_seeds``, ``n_diverged`` (pairs left out), ``mean_diff``, ``ci_low``,
        ``ci_high`` (in the metric's unit: deg or mm), ``share_adaptive_better``.
    """
    import pandas as pd

    columns = [
        "adaptive",
        "reference",
        "metric",
        *_GROUP,
        "payload_mass",
        "n_seeds",
        "n_diverged",
        "mean_diff",
        "ci_low",
        "ci_high",
        "share_adaptive_better",
    ]
    if table.empty:
        return pd.DataFrame(columns=columns)
    out = []
    metrics = metrics_of(table)
    for a, r in _pairs(table):
        left = table[table["controller"] == a].set_index("scenario_id")
        right = table[table["controller"] == r].set_index("scenario_id")
        both = left.join(right[[*metrics, "diverged"]].add_suffix("_ref"), how="inner")
        for keys, grp in both.groupby(_GROUP, sort=True):
            bad = grp["diverged"] | grp["diverged_ref"]
            ok = grp[~bad]
            for metric in metrics:
                d = (ok[metric] - ok[f"{metric}_ref"]).to_numpy(dtype=float)
                mean, lo, hi = _t_interval(d)
                out.append(
                    {
                        "adaptive": a,
                        "reference": r,
                        "metric": metric,
                        **dict(zip(_GROUP, keys, strict=True)),
                        "payload_mass": float(grp["payload_mass"].iloc[0]),
                        "n_seeds": int(d.size),
                        "n_diverged": int(bad.sum()),
                        "mean_diff": mean,
                        "ci_low": lo,
                        "ci_high": hi,
                        "share_adaptive_better": float(np.mean(d < 0)) if d.size else math.nan,
                    }
                )
    return pd.DataFrame(out, columns=columns)


def summarize(spec: Any, table: Any, paired: Any) -> dict[str, Any]:
    """Totals per controller and the pooled paired statistics (JSON-ready)."""
    out: dict[str, Any] = {
        "name": spec.name,
        "digest": spec.digest(),
        "n_runs": len(table),
        "n_scenarios": int(table["scenario_id"].nunique()) if len(table) else 0,
        "controllers": {},
        "paired": [],
    }
    if table.empty:
        return out
    for name, grp in table.groupby("controller", sort=False):
        ok = grp[~grp["diverged"]]
        entry: dict[str, Any] = {"runs": len(grp), "diverged": int(grp["diverged"].sum())}
        for u in _units(table):
            mx, rms = ok[f"max_error_{u}"], ok[f"rms_error_{u}"]
            entry[f"max_error_{u}_median"] = float(mx.median()) if len(ok) else None
            entry[f"max_error_{u}_p90"] = float(mx.quantile(0.9)) if len(ok) else None
            entry[f"rms_error_{u}_median"] = float(rms.median()) if len(ok) else None
        entry["estimate_error_median"] = (
            float(ok["estimate_error"].median())
            if "estimate_error" in ok and ok["estimate_error"].notna().any()
            else None
        )
        out["controllers"][str(name)] = entry
    metrics = metrics_of(table)
    for a, r in _pairs(table):
        left = table[table["controller"] == a].set_index("scenario_id")
        right = table[table["controller"] == r].set_index("scenario_id")
        both = left.join(right[[*metrics, "diverged"]].add_suffix("_ref"), how="inner")
        ok = both[~(both["diverged"] | both["diverged_ref"])]
        for metric in metrics:
            d = (ok[metric] - ok[f"{metric}_ref"]).to_numpy(dtype=float)
            groups = (ok[metric] - ok[f"{metric}_ref"]).groupby([ok[g] for g in _GROUP]).mean()
            sample = groups.to_numpy(dtype=float) if len(groups) > 1 else d
            _, lo, hi = _t_interval(sample)
            sel = paired[
                (paired["adaptive"] == a)
                & (paired["reference"] == r)
                & (paired["metric"] == metric)
            ]
            out["paired"].append(
                {
                    "adaptive": a,
                    "reference": r,
                    "metric": metric,
                    "n_pairs": int(d.size),
                    "n_groups": len(groups),
                    "mean_diff": float(d.mean()) if d.size else None,
                    "ci_low": _finite(lo),
                    "ci_high": _finite(hi),
                    "interval_over": "scenario groups" if len(groups) > 1 else "seeds",
                    "share_pairs_adaptive_better": float(np.mean(d < 0)) if d.size else None,
                    "share_groups_significantly_better": float(np.mean(sel["ci_high"] < 0))
                    if len(sel) and sel["ci_high"].notna().any()
                    else None,
                    "n_pairs_diverged": int(len(both) - len(ok)),
                }
            )
    return out


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def save_figures(table: Any, folder: str | Path) -> list[Path]:
    """Write ``errors_by_controller.png`` and ``estimate_error_vs_mass.png`` into ``folder``.

    The first shows the distribution over all runs of each controller's worst-joint
    maximum and RMS errors (box plots, log scale, diverged runs counted in the labels; one
    row of two plots per unit: deg for the revolute joints, mm for the prismatic ones);
    the second the adaptive controllers' relative estimate error
    ``||a_hat - a|| / ||a||`` against the payload mass, and the paired difference of the
    maximum error (adaptive - each reference) against the payload mass.
    """
    try:
        from matplotlib.figure import Figure
    except ImportError:
        from ..exceptions import SweepError

        raise SweepError(
            "sweep figures need matplotlib: pip install 'regressor_ctrl[plot]'"
        ) from None
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    if table.empty:
        return paths
    names = list(dict.fromkeys(table["controller"]))
    units = _units(table)
    fig = Figure(figsize=(9.0, 3.6 * len(units)), dpi=100)
    grid = fig.subplots(len(units), 2, squeeze=False)
    panels = [
        (ax, f"{kind}_error_{u}", title, u)
        for row, u in zip(grid, units, strict=True)
        for ax, kind, title in zip(
            row, ("max", "rms"), ("maximum error", "RMS error"), strict=True
        )
    ]
    for ax, metric, title, unit in panels:
        data, labels = [], []
        for n in names:
            grp = table[table["controller"] == n]
            ok = grp.loc[~grp["diverged"], metric].to_numpy(dtype=float)
            data.append(ok if ok.size else np.array([np.nan]))
            nd = int(grp["diverged"].sum())
            labels.append(n.replace("_", " ") + (f"\n({nd} diverged)" if nd else ""))
        ax.boxplot(data, whis=(5, 95), showfliers=True, flierprops={"markersize": 2})
        ax.set_xticks(range(1, len(names) + 1), labels, rotation=20, fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel(f"{title}, worst joint ({unit})")
        ax.set_title(f"{title} per controller ({len(table)} runs)", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    p = folder / "errors_by_controller.png"
    fig.savefig(p)
    paths.append(p)

    adaptive = [
        n
        for n in names
        if (table.loc[table["controller"] == n, "controller_kind"] == "adaptive").all()
    ]
    if adaptive:
        u = units[0]  # the paired difference of the deg metric (mm for a prismatic robot)
        fig = Figure(figsize=(9.0, 3.6), dpi=100)
        axes = fig.subplots(1, 2)
        for n in adaptive:
            grp = table[(table["controller"] == n) & ~table["diverged"]]
            axes[0].scatter(
                grp["payload_mass"],
                grp["estimate_error"],
                s=6,
                alpha=0.6,
                label=n.replace("_", " "),
            )
        axes[0].set_xlabel("payload mass (kg)")
        axes[0].set_ylabel("||a_hat - a|| / ||a|| at the end")
        axes[0].set_title("adaptive estimate error vs payload mass", fontsize=9)
        axes[0].grid(True, alpha=0.3)
        axes[0].legend(fontsize=7)
        for a, r in _pairs(table):
            left = table[table["controller"] == a].set_index("scenario_id")
            right = table[table["controller"] == r].set_index("scenario_id")
            both = left.join(
                right[[f"max_error_{u}", "diverged"]].add_suffix("_ref"), how="inner"
            )
            both = both[~(both["diverged"] | both["diverged_ref"])]
            axes[1].scatter(
                both["payload_mass"],
                both[f"max_error_{u}"] - both[f"max_error_{u}_ref"],
                s=6,
                alpha=0.5,
                label=f"{a} - {r}".replace("_", " "),
            )
        axes[1].axhline(0.0, color="k", lw=0.8)
        axes[1].set_xlabel("payload mass (kg)")
        axes[1].set_ylabel(f"paired difference of max error ({u})")
        axes[1].set_title("paired: adaptive - reference (< 0: adaptive better)", fontsize=9)
        axes[1].grid(True, alpha=0.3)
        axes[1].legend(fontsize=7)
        fig.tight_layout()
        p = folder / "estimate_error_vs_mass.png"
        fig.savefig(p)
        paths.append(p)
    return paths
