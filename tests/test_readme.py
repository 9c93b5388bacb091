"""The README's promises: its Python tour runs, its quick start is what CI runs."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def python_blocks(text: str) -> list[str]:
    """Code blocks fenced as ```python (```py blocks are illustrations, not run)."""
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_readme_python_tour_runs_in_order():
    blocks = python_blocks(README)
    assert len(blocks) >= 4, "the API tour lost its code blocks"
    namespace: dict = {}
    for i, block in enumerate(blocks):
        exec(compile(block, f"README.md python block {i}", "exec"), namespace)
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
