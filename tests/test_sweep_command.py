from __future__ import annotations

import json

import pandas as pd
import pytest

from regressor_ctrl.cli import main
from sweep_support import small_sweep


def _toml(data: dict) -> str:
    """A tiny TOML writer for the test specs (tables, arrays of tables, inline tables)."""

    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + "}"
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    lines, tables = [], []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append(f"[{k}]\n" + "\n".join(f"{a} = {value(b)}" for a, b in v.items()))
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                body = "\n".join(f"{a} = {value(b)}" for a, b in item.items())
                tables.append(f"[[{k}]]\n{body}")
        else:
            lines.append(f"{k} = {value(v)}")
    return "\n".join(lines) + "\n\n" + "\n\n".join(tables) + "\n"


@pytest.fixture
def spec_file(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(_toml(small_sweep()), encoding="utf-8")
    return path


def test_sweep_command_writes_the_table_and_prints_progress(spec_file, tmp_path, capsys):
    out = tmp_path / "out"
    status = main(
        ["sweep", str(spec_file), "--out", str(out), "--backend", "serial", "--no-figures"]
    )
    assert status == 0
    captured = capsys.readouterr()
    # not a terminal: one progress line per tenth of the runs, the last one complete
    progress = [line for line in captured.err.splitlines() if "runs" in line]
    assert progress[-1].startswith("small [####################] 12/12 runs 100%")
    assert "ETA 00:00" in progress[-1]
    assert "paired max error adaptive - pd" in captured.out
    table = pd.read_parquet(out / "results.parquet")
    assert len(table) == 12 and set(table["controller"]) == {"pd", "ct", "adaptive"}
    # rerun on the same folder: needs --resume, which finds nothing left to run
    assert main(["sweep", str(spec_file), "--out", str(out), "--backend", "serial"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--resume" in err[0]
    assert (
        main(
            [
                "sweep",
                str(spec_file),
                "--out",
                str(out),
                "--backend",
                "serial",
                "--resume",
                "--quiet",
                "--no-figures",
            ]
        )
        == 0
    )
    assert pd.read_parquet(out / "results.parquet").equals(table)


@pytest.mark.parametrize(
    ("change", "key"),
    [
        ({"duration": "long"}, "sweep spec: duration: must be a positive finite number"),
        (
            {"controllers": [{"kind": "pd", "Kp": 40.0}]},
            "sweep spec: controllers[0].Kd: missing",
        ),
        ({"seeds": {"count": 2, "values": [1]}}, "sweep spec: seeds: give exactly one of"),
    ],
)
def test_bad_spec_is_one_line_naming_the_key(tmp_path, capsys, change, key):
    path = tmp_path / "bad.toml"
    path.write_text(_toml(small_sweep(**change)), encoding="utf-8")
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("regressor-ctrl: error: ") and key in err[0]


def test_conflicting_backend_options(spec_file, tmp_path, capsys):
    argv = [
        "sweep",
        str(spec_file),
        "--out",
        str(tmp_path / "o"),
        "--backend",
        "ray",
        "--scheduler",
        "tcp://127.0.0.1:1",
    ]
    assert main(argv) == 1
    assert "--scheduler is a Dask option" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        main(["sweep", str(spec_file)])  # --out is required
    assert info.value.code == 2
