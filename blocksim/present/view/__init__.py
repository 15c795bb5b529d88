"""The browser view: one self-contained, offline HTML page over a diagram, its
subsystems, a result's signals or a study (docs/view.md).

    blocksim.view("diagrams/hat.yaml", result="hat.npz")   # writes hat.html, returns its path

graph.py lays out nothing itself: it builds the ELK graph that elkjs lays out in the
page (and, for `blocksim draw`, in V8 through layout.py); page_data.py gathers what the
page shows; page.py writes it with view.js, view.css and the vendored libraries inlined;
live.py serves it with a Run button (`blocksim view --serve`).
"""

from __future__ import annotations

import html
import os


class PagePath(str):
    """The written page's path; in Jupyter it shows the page inline."""

    def _repr_html_(self):
        with open(self, encoding="utf-8") as f:
            text = f.read()
        return (f'<iframe srcdoc="{html.escape(text, quote=True)}" '
                'style="width:100%;height:720px;border:1px solid #ccc"></iframe>')


def load_inputs(diagram_or_path, result=None, study=None, overrides=None,
                allow_outside=False):
    """(diagram, model, result, study) from objects or file names."""
    from ...compiler.model import Model
    from ...diagram.builders import Diagram
    from ...errors import BlocksimError
    if isinstance(diagram_or_path, Model):          # compiled already: its units and rates
        model, diagram = diagram_or_path, diagram_or_path.diagram
    else:
        if isinstance(diagram_or_path, Diagram):
            diagram = diagram_or_path
        else:
            from ...files.loader import load
            diagram = load(diagram_or_path, overrides or {}, allow_outside=allow_outside)
        model = diagram.compile()
    if result is not None and not hasattr(result, "layout"):
        from ...run.result import Result
        result = Result.load(result)
    if study is not None:
        from .study_data import load_study
        study = load_study(study)
    if result is not None and study is not None:
        raise BlocksimError("view: give a result or a study, not both")
    return diagram, model, result, study


def view(diagram_or_path, result=None, study=None, path=None) -> PagePath:
    """Write the page of a diagram (a Diagram, a compiled Model or a file name) with an
    optional result (a Result or a .npz/.csv name) or study (a study folder), to `path`
    (default: the diagram's name with .html, in the current folder); returns the path."""
    from ...run.outputs import check_output
    from .page import page_data, write_page
    diagram, model, result, study = load_inputs(diagram_or_path, result, study)
    out = check_output(path or f"{diagram.name}.html", (".html", ".htm"), "path")
    write_page(out, page_data(diagram, model, result, study))
    return PagePath(os.fspath(out))
