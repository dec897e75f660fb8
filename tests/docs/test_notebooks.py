"""Execute every notebook in ``benchmarks/`` and fail on any cell error.

The notebooks (the paper's three object types, the cost against resolution, and the cross family)
are kept without outputs; here each one runs top to bottom in a fresh kernel of this interpreter
(the project's venv), with ``benchmarks/`` as the working directory. Together they take about
two minutes.
"""

import json
import os
import sys

import nbformat
import pytest
from nbclient import NotebookClient

from tests.helpers import REPO

NOTEBOOKS = sorted((REPO / "benchmarks").glob("*.ipynb"))
KERNEL_NAME = "caging-verifier-tests"
CELL_TIMEOUT_S = 300

pytestmark = [
    # Older jupyter_core 5.x releases warn that their paths move to platformdirs (not seen with
    # jupyter_core 5.9; nbclient and jupyter_client raise no warning here). Nothing to act on.
    pytest.mark.filterwarnings("ignore:Jupyter is migrating its paths:DeprecationWarning"),
]


@pytest.fixture(scope="module")
def kernel_name(tmp_path_factory):
    """A kernelspec that runs this interpreter, found first on ``JUPYTER_PATH``.

    A ``python3`` kernelspec elsewhere (the user's, the system's) could run another Python;
    this one runs ``sys.executable``, so the notebooks see the packages under test.
    """
    data = tmp_path_factory.mktemp("jupyter")
    spec = data / "kernels" / KERNEL_NAME
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(
        json.dumps(
            {
                "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
                "display_name": f"Python ({sys.executable})",
                "language": "python",
            }
        )
    )
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("JUPYTER_PATH", os.pathsep.join(filter(None, [str(data), os.environ.get("JUPYTER_PATH")])))
        yield KERNEL_NAME


def test_notebooks_found():
    """The glob finds the benchmark notebooks (an empty parametrisation would pass silently)."""
    assert {p.name for p in NOTEBOOKS} >= {
        "cross.ipynb",
        "four_bar.ipynb",
        "cuboids.ipynb",
        "cost.ipynb",
        "cross_family.ipynb",
    }


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_stored_without_outputs(path):
    """Notebooks are kept diff-friendly: no outputs, no execution counts."""
    nb = nbformat.read(path, as_version=4)
    dirty = [
        i for i, c in enumerate(nb.cells) if c.cell_type == "code" and (c.outputs or c.execution_count is not None)
    ]
    assert not dirty, f"{path.name}: cells {dirty} have outputs or execution counts; clear them before committing"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_executes(path, kernel_name):
    """Every cell runs without error (``CellExecutionError`` names the cell and the traceback)."""
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb, timeout=CELL_TIMEOUT_S, kernel_name=kernel_name, resources={"metadata": {"path": str(path.parent)}}
    )
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors, f"{path.name}: {errors[0].ename}: {errors[0].evalue}"
