"""The fenced code blocks of README.md and docs/**/*.md: what a reader pastes.

A block is fenced as ```sh (or ```bash), ```console (its `$ ` lines are commands, the
lines after each the output the page shows; `...` ends a shortened listing) or
```python. Every block runs as pasted, from the repository's root, with `.venv` active
(tests/blocksim/test_doc_blocks.py). A block that must not run, or runs only in the
slow tier, says so and why, in an HTML comment on the line before its fence (invisible
on the rendered page) or after its fence's language:

    <!-- no-run: a fragment of examples/linearize_hat.py (`model` is made there) -->
    ```python no-run: generated code, for reading
    <!-- slow: the flagship over 120 s (about a minute) -->

`no-run` blocks are never run; `slow` blocks run in `make validate` (pytest -m slow),
the others in `make test` too. Other fences (```yaml, ```text, a bare ```) are not code
to run.
"""

from __future__ import annotations

import glob
import os
import re
import shlex
from dataclasses import dataclass, field

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), ".."))
LANGUAGES = {"sh": "sh", "bash": "sh", "console": "console", "python": "python"}
MARKS = ("no-run", "slow")
FENCE = re.compile(r"^(?P<indent>[ \t]*)(?P<ticks>`{3,}|~{3,})\s*(?P<info>.*)$")
MARK = re.compile(r"^(?P<mark>[a-z-]+)\s*:?\s*(?P<why>.*)$")
COMMENT = re.compile(r"^\s*<!--\s*(?P<body>.*?)\s*-->\s*$")


@dataclass
class Block:
    """One fenced block of a page: `lang` is "sh", "console" or "python"."""
    page: str           # relative to the repository's root
    line: int           # the opening fence's line, from 1
    lang: str
    text: str
    mark: str | None = None     # "no-run", "slow" or None
    why: str = ""
    problems: list = field(default_factory=list)   # a mark that names no reason, ...

    @property
    def where(self) -> str:
        return f"{self.page}:{self.line}"

    def commands(self) -> list[tuple[str, list[str] | None]]:
        """[(command, the output lines the page shows or None)] of an sh/console block.
        An sh block's lines ending in a backslash continue on the next; blank lines and
        comment lines are no commands."""
        out: list = []
        if self.lang == "console":
            for line in self.text.splitlines():
                if line.startswith("$ "):
                    out.append((line[2:].strip(), []))
                elif out:
                    out[-1][1].append(line)
            return out
        pending = ""
        for line in self.text.splitlines():
            if line.rstrip().endswith("\\"):
                pending += line.rstrip()[:-1] + " "
                continue
            command = (pending + line).strip()
            pending = ""
            if command and not command.startswith("#"):
                out.append((command, None))
        return out


def pages() -> list[str]:
    """README.md and every page under docs/, relative to the root, in a fixed order."""
    found = sorted(glob.glob(os.path.join(ROOT, "docs", "**", "*.md"), recursive=True))
    return ["README.md"] + [os.path.relpath(p, ROOT) for p in found]


def _mark(text: str) -> tuple[str | None, str] | None:
    """(mark, reason) of a mark's text ("no-run: why"), or None if it is no mark."""
    m = MARK.match(text.strip())
    if not m or m.group("mark") not in MARKS:
        return None
    return m.group("mark"), m.group("why").strip()


def blocks(page: str) -> list[Block]:
    """The runnable-language blocks of one page, in order, with their marks."""
    lines = open(os.path.join(ROOT, page), encoding="utf-8").read().splitlines()
    found, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, ticks = m.group("indent"), m.group("ticks")
        lang, _, rest = m.group("info").partition(" ")
        body, j = [], i + 1
        while j < len(lines) and not (lines[j].strip().startswith(ticks)
                                      and not lines[j].strip().strip(ticks[0])):
            body.append(lines[j][len(indent):] if lines[j].startswith(indent) else lines[j])
            j += 1
        lang = LANGUAGES.get(lang.strip().lower())
        if lang is not None:
            block = Block(page, i + 1, lang, "\n".join(body) + "\n")
            marks = []
            if rest.strip():
                marks.append(_mark(rest) or (None, rest.strip()))
            k = i - 1
            while k >= 0 and not lines[k].strip():
                k -= 1
            comment = COMMENT.match(lines[k]) if k >= 0 else None
            if comment and _mark(comment.group("body")):
                marks.append(_mark(comment.group("body")))
            for mark, why in marks:
                if mark is None:
                    block.problems.append(f"unknown fence info {why!r} (marks: {MARKS})")
                elif not why:
                    block.problems.append(f"`{mark}` without a reason")
                block.mark, block.why = mark or block.mark, why or block.why
            if len(marks) > 1:
                block.problems.append("two marks: give one, before the fence or after it")
            found.append(block)
        i = j + 1
    return found


def all_blocks() -> list[Block]:
    return [b for page in pages() for b in blocks(page)]


def blocksim_argv(command: str) -> list[str] | None:
    """The arguments of a plain `.venv/bin/blocksim ...` command (no pipe, redirection,
    `;`, `&&`, variable or subshell), which can run in-process; else None."""
    lexer = shlex.shlex(command, posix=True, punctuation_chars=True)
    lexer.whitespace_split = True
    lexer.commenters = "#"
    try:
        argv = list(lexer)
    except ValueError:
        return None
    plain = all(not set(a) <= set("();<>|&") for a in argv) and "$" not in command \
        and "`" not in command
    if not argv or argv[0] != ".venv/bin/blocksim" or not plain:
        return None
    return argv[1:]
