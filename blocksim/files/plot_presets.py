"""A plot preset's form (a file's `plots:` section, `register_preset`), checked where it
is read: the file stage checks it, the plotting (present/plotting.py) draws it."""

from __future__ import annotations

from ..errors import BlocksimError


def check_preset(name, spec) -> dict:
    """`spec` if it is a valid preset, else a BlocksimError saying the expected form."""
    ok = isinstance(spec, dict) and isinstance(spec.get("panels"), list) and all(
        isinstance(p, dict) and isinstance(p.get("signals"), list) and p["signals"]
        for p in spec["panels"])
    if not ok:
        raise BlocksimError(f"plot preset '{name}' must be {{'panels': [{{'signals': [...], "
                            f"'title', 'ylabel', 'unit', 'labels'}}, ...]}}")
    for text in _texts(spec):
        _check_mathtext(name, text)
    return spec


def _texts(spec):
    yield spec.get("title")
    for panel in spec["panels"]:
        yield from (panel.get("title"), panel.get("ylabel"), panel.get("unit"))
        labels = panel.get("labels")
        yield from (labels if isinstance(labels, list) else [labels])


def _check_mathtext(name, text):
    """Refuse text that matplotlib would parse as mathtext ($...$) and fail on."""
    if not isinstance(text, str) or text.count("$") < 2:
        return
    from matplotlib import cbook
    from matplotlib.mathtext import MathTextParser
    if not cbook.is_math_text(text):
        return
    try:
        MathTextParser("path").parse(text)
    except ValueError as exc:
        why = str(exc).strip().splitlines()[-1] if str(exc).strip() else "a syntax error"
        shown = text if len(text) <= 60 else text[:57] + "..."
        raise BlocksimError(f"plot preset '{name}': {shown!r} is not valid mathtext: "
                            f"{why}") from None
