"""Executed notebooks made deterministic: volatile metadata stripped, streams merged, widgets dropped.

Imports nothing of prr3; :mod:`prr3.reproduce` cleans what it writes and the article
reads the same marks.
"""
from __future__ import annotations

__all__ = ["WIDGET_VIEW", "coalesce_streams", "clean_notebook"]


def coalesce_streams(outputs) -> list:
    """Merge consecutive stream outputs of the same stream (stdout/stderr) into one.

    The kernel flushes stdout on a timer, so where one cell's printed text is cut
    into separate outputs depends on timing; merging makes the file deterministic
    (nbval merges them the same way before comparing).
    """
    merged = []
    for out in outputs:
        if (out.get("output_type") == "stream" and merged
                and merged[-1].get("output_type") == "stream" and merged[-1].get("name") == out.get("name")):
            prev = merged[-1]
            prev["text"] = "".join(prev["text"]) + "".join(out["text"])
        else:
            merged.append(out)
    return merged


#: MIME type of a live widget's view in a notebook output (holds a random model id).
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def clean_notebook(nb):
    """Strip volatile metadata (papermill timestamps, paths, durations; execution times),
    merge split stream outputs (see :func:`coalesce_streams`) and drop live widgets.

    Live widgets are kept only as their text/plain description: the widget
    view (a random model id) and the saved widget state (random ids, PNG
    bytes) are dropped, so that two runs give the same file; the widgets come
    back when the notebook is run in JupyterLab.
    """
    nb.metadata.pop("papermill", None)
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("papermill", None)
        cell.metadata.pop("execution", None)
        if cell.cell_type == "code":
            cell["outputs"] = coalesce_streams(cell.get("outputs", []))
            for out in cell.get("outputs", []):
                out.get("metadata", {}).pop("papermill", None)
                data = out.get("data")
                if data is not None and WIDGET_VIEW in data:
                    data.pop(WIDGET_VIEW)
                    data["text/plain"] = "(interactive explorer: run this notebook in JupyterLab to use it)"
    return nb
