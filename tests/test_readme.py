"""The README's promises: its Python tour runs, its quick start is what CI runs."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


NOT_RUN = re.compile(r"<!-- not run: (\S.*?) -->")


def fenced_blocks(text: str) -> list[tuple[str, str, str]]:
    """Every fenced block of ``text`` as ``(language, body, line before the fence)``."""
    pattern = r"^([ \t]*)```(\w*)\n(.*?)^\1```"
    out = []
    for m in re.finditer(pattern, text, flags=re.S | re.M):
        before = text[: m.start()].rstrip("\n").rsplit("\n", 1)[-1].strip()
        indent = m.group(1)
        body = "\n".join(line.removeprefix(indent) for line in m.group(3).splitlines())
        out.append((m.group(2), body, before))
    return out


def python_blocks(text: str) -> list[str]:
    """The ```python blocks not marked "not run", in order: the API tour, run by the tests."""
    return [
        body
        for lang, body, before in fenced_blocks(text)
        if lang == "python" and not NOT_RUN.fullmatch(before)
    ]


def _shell_commands(body: str) -> list[list[str]]:
    """The commands of a bash block (comments dropped, backslash continuations joined)."""
    joined = re.sub(r"\\\n\s*", " ", body)
    return [shlex.split(line.split(" #")[0]) for line in joined.splitlines() if line.strip()]


def _check_shell_block(body: str) -> None:
    from regressor_ctrl.cli import build_parser

    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    for argv in _shell_commands(body):
        if argv[0] == "make":
            assert re.search(rf"^{argv[1]}:", makefile, flags=re.M), argv
        elif argv[:3] == ["python", "-m", "regressor_ctrl.accel"]:
            from regressor_ctrl.accel.__main__ import build_parser as accel_parser

            accel_parser().parse_args(argv[3:])  # exits 2 on an unknown command
        else:  # regressor-ctrl or .venv/bin/regressor-ctrl: the options must parse
            assert argv[0].endswith("regressor-ctrl"), argv
            try:
                build_parser().parse_args(argv[1:])
            except SystemExit as exc:  # --help prints and exits 0
                assert exc.code == 0, argv


def _check_xml_block(body: str) -> None:
    from regressor_ctrl.closed_chain import parse_loop_closures

    (closure,) = parse_loop_closures(f"<robot name='readme'>{body}</robot>")
    assert closure.name == "fourbar"


def test_every_readme_code_block_runs_in_the_tests_or_says_why_not():
    checked = {"bash": _check_shell_block, "xml": _check_xml_block}
    kinds = []
    for lang, body, before in fenced_blocks(README):
        if NOT_RUN.fullmatch(before):
            kinds.append("marked")
        elif lang == "python":
            kinds.append("python")  # run by test_readme_python_tour_runs_in_order
        else:
            assert lang in checked, f"```{lang} block neither checked nor marked: {body!r}"
            checked[lang](body)
            kinds.append(lang)
    assert kinds.count("python") >= 5 and "bash" in kinds and "xml" in kinds


def test_readme_python_tour_runs_in_order(tmp_path, monkeypatch):
    # The viewer block starts a real (headless) meshcat server and writes scene.html and
    # errors.png: into a temporary folder.
    blocks = python_blocks(README)
    assert len(blocks) >= 5, "the API tour lost its code blocks"
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for i, block in enumerate(blocks):
        exec(compile(block, f"README.md python block {i}", "exec"), namespace)
    assert (tmp_path / "scene.html").stat().st_size > 1000
    assert (tmp_path / "errors.png").stat().st_size > 1000
    # The viewer block's run (the reduced URDF arm, ideal plant): measured max error
    # after the motion 0.020 / 0.018 deg (0.74 / 0.31 deg during it).
    np.testing.assert_allclose(
        namespace["arm_log"].max_error(0.5), [0.0203, 0.0176], rtol=0.05
    )
    # The tour's closed-loop run (measured: mass 2.003 kg, RMS errors 0.012..0.058 deg over
    # the last 2 s). Bounds at ~3x those figures: a regression in the adaptive law or the
    # payload map moves them by orders of magnitude (payload ignored: ~1 deg).
    assert abs(namespace["log"].a_hat[-1][0] - 2.0) < 0.05
    assert namespace["log"].rms_error_deg(t_start=2.0).max() < 0.2


def test_quick_start_is_two_make_commands_and_ci_runs_the_test_one():
    quick = README.split("## Quick start", 1)[1].split("##", 1)[0]
    commands = re.findall(r"^```bash\n(.*?)^```", quick, flags=re.S | re.M)[0]
    lines = [ln.split("#")[0].strip() for ln in commands.strip().splitlines()]
    assert lines == ["make case-study", "make test"]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert re.search(r"^make test$", ci, flags=re.M)
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    assert "regressor-ctrl case-study" in makefile
    assert "-m pytest" in makefile
