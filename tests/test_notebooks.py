"""Every notebook executes top to bottom (a broken notebook fails CI)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def _kernel_name() -> str:
    """A kernel running this interpreter: its "python3" spec, installed here if needed."""
    from jupyter_client.kernelspec import KernelSpecManager, NoSuchKernel

    try:
        spec = KernelSpecManager().get_kernel_spec("python3")
        argv0 = spec.argv[0]
        if argv0 in ("python", "python3", sys.executable):
            return "python3"
    except NoSuchKernel:
        pass
    from ipykernel.kernelspec import install

    install(user=False, prefix=sys.prefix, kernel_name="python3")
    return "python3"


@pytest.mark.parametrize("path", sorted(NOTEBOOKS.glob("*.ipynb")), ids=lambda p: p.name)
def test_notebook_executes_and_shows_its_figures(path, tmp_path):
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        nb,
        timeout=240,
        kernel_name=_kernel_name(),
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()  # raises CellExecutionError (with the traceback) on a failing cell
    outputs = [out for cell in nb.cells if cell.cell_type == "code" for out in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    if path.name == "case_study.ipynb":
        # 3 tracking-error figures, the estimates and the torques
        assert len(images) >= 5
        text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
        assert "paper findings" in text and "FAIL" not in text
    if path.name == "adaptation_laws.ipynb":
        assert len(images) >= 2  # estimate error vs time per law, both arms


def test_the_case_study_notebook_exists():
    assert (NOTEBOOKS / "case_study.ipynb").is_file()
