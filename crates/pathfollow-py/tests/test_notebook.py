"""The example notebook executes (nbclient): examples/python/panda_mujoco.ipynb."""

from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("mujoco")
pytest.importorskip("pathfollow._native")

NOTEBOOK = Path(__file__).resolve().parents[3] / "examples" / "python" / "panda_mujoco.ipynb"


def test_the_panda_mujoco_notebook_executes(tmp_path):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    # The kernel talks to this process over IPC sockets in a temporary folder: no network.
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOK.parent)}}
    )
    client.km = client.kernel_manager_class(kernel_name="python3", transport="ipc", ip=str(tmp_path / "kernel"))
    client.execute()
    outputs = [o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert any("steady cross-track RMS" in text for text in outputs)
    images = [o for c in nb.cells for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    assert len(images) >= 2
