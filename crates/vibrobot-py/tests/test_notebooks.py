"""The example notebooks (examples/python/*.ipynb) run top to bottom in a fresh Jupyter kernel,
with matplotlib's non-interactive backend (Agg): a cell that raises fails the test. They are
stored without outputs."""

import pytest
from conftest import ROOT

nbclient = pytest.importorskip("nbclient")
nbformat = pytest.importorskip("nbformat")
pytest.importorskip("ipykernel")
pytest.importorskip("matplotlib")

EXAMPLES = ROOT / "examples" / "python"


@pytest.mark.parametrize("name", ["quickstart.ipynb", "design_study.ipynb"])
def test_a_notebook_runs_from_a_clean_state(name, monkeypatch):
    path = EXAMPLES / name
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.outputs == [] and c.execution_count is None for c in code), "stored with outputs"
    monkeypatch.setenv("MPLBACKEND", "Agg")
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(EXAMPLES)}}
    )  # timeout: a hang ceiling per cell, no time limit
    client.execute()
    shown = [o for c in code for o in c.outputs if "image/png" in o.get("data", {})]
    assert not shown, "figures drawn by Agg are not shown: the backend was not Agg"
