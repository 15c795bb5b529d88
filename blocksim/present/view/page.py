"""The page: template.html with the vendored libraries, view.js, view.css and the data
inlined, so the file needs no network (vendor/VERSIONS names the libraries)."""

from __future__ import annotations

import json
import os

from ...atomic import write_atomic
from .layout import HERE, vendor_text
from .page_data import block_details, legend, levels, resolve_signals, result_data


def _own(name: str) -> str:
    with open(os.path.join(HERE, name), encoding="utf-8") as f:
        return f.read()


def _script_safe(text: str) -> str:
    """Text inside <script>: no '</script' can end it early."""
    return text.replace("</", "<\\/")


def page_data(diagram, model=None, result=None, study=None, live=None) -> dict:
    level_map = levels(diagram)
    resolve_signals(diagram, level_map)
    details = block_details(diagram, model)
    data = {"name": diagram.name, "description": diagram.description, "levels": level_map,
            "blocks": details, "legend": legend(details), "result": None, "study": None,
            "live": live}
    if result is not None:
        units = {}
        if model is not None:
            for sig in model.signals:
                cb = model.blocks[sig.block]
                units[sig.name] = cb.block.output_ports[sig.port].unit or ""
        data["result"] = result_data(result, units)
    if study is not None:
        from .study_data import study_data
        data["study"] = study_data(*study)
    return data


def render(data: dict) -> str:
    """The whole HTML text of a page showing `data`."""
    css = _own("view.css") + "\n" + vendor_text("uPlot.min.css")
    scripts = "\n".join(f"<script>{_script_safe(vendor_text(n))}</script>"
                        for n in ("elk.bundled.js", "uPlot.iife.min.js"))
    payload = _script_safe(json.dumps(data, separators=(",", ":"), allow_nan=False))
    return (_own("template.html")
            .replace("/*STYLE*/", css)
            .replace("<!--TITLE-->", _escape(data["name"]))
            .replace("<!--LIBRARIES-->", scripts)
            .replace("/*DATA*/", payload)
            .replace("/*VIEW*/", _script_safe(_own("view.js"))))


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_page(path, data) -> str:
    raw = render(data).encode("utf-8")
    write_atomic(os.fspath(path), lambda f: f.write(raw), binary=True)
    return os.fspath(path)
