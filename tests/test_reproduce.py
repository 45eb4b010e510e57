import nbformat
from nbformat.v4 import new_code_cell, new_notebook, new_output

from prr3.reproduce import clean_notebook, coalesce_streams


def test_coalesce_streams_merges_split_stdout():
    outs = [new_output("stream", name="stdout", text="a\n"), new_output("stream", name="stdout", text="b\n"),
            new_output("stream", name="stderr", text="w\n"), new_output("stream", name="stdout", text="c\n")]
    merged = coalesce_streams(outs)
    assert [(o["name"], o["text"]) for o in merged] == [("stdout", "a\nb\n"), ("stderr", "w\n"), ("stdout", "c\n")]


def test_clean_notebook_is_independent_of_stream_chunking():
    def nb_with(chunks):
        nb = new_notebook()
        cell = new_code_cell("print(1)")
        cell.id = "c0"
        cell.outputs = [new_output("stream", name="stdout", text=t) for t in chunks]
        cell.metadata["execution"] = {"iopub.status.busy": "2026-01-01T00:00:00"}
        nb.cells = [cell]
        nb.metadata["papermill"] = {"duration": 1.0}
        return nbformat.writes(clean_notebook(nb))
    assert nb_with(["x\ny\n", "z\n"]) == nb_with(["x\n", "y\nz\n"])
    assert "papermill" not in nb_with(["x\n"]) and "iopub" not in nb_with(["x\n"])
