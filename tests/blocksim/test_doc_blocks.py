"""Every ```sh, ```console and ```python block of README.md and docs/**/*.md runs as pasted
from the repository's root with `.venv` active, and a console block prints what it shows
(tests/doc_blocks.py says how blocks are found and marked `no-run` or `slow`).

Each page runs in a fresh copy of the repository, its blocks in order in one process
(tests/doc_session.py), `.venv` linked to the environment running the suite. In the fast
tier each page's first command goes through bash as written and the page's later plain
`.venv/bin/blocksim ...` commands run in-process through `blocksim.cli.main` (a Python
start-up saved per command); the slow tier also runs the `slow` blocks and every command
in bash. Expected outputs are the pages' console blocks: lines up to a `...`, any
`wall time N s` matching any number.
"""

import json
import os
import re
import shlex
import shutil
import subprocess
import sys

import doc_blocks
import pytest

from blocksim.cli import _parser

ROOT = doc_blocks.ROOT
SESSION = os.path.join(ROOT, "tests", "doc_session.py")
COPY_IGNORE = shutil.ignore_patterns(".git", ".venv", ".pytest_cache", "__pycache__",
                                     "*.egg-info", ".doc-blocks", "out", "build")
BLOCKS = doc_blocks.all_blocks()


def runnable(slow):
    return [b for b in BLOCKS if b.mark != "no-run" and (slow or b.mark != "slow")]


def pages_with(blocks):
    return sorted({b.page for b in blocks}, key=doc_blocks.pages().index)


def scratch_copy(tmp_path):
    """A copy of the repository whose `.venv` is the environment running this suite."""
    root = tmp_path / "repo"
    shutil.copytree(ROOT, root, ignore=COPY_IGNORE, symlinks=True)
    if sys.prefix != sys.base_prefix:           # a venv (the Makefile's .venv): link it
        os.symlink(sys.prefix, root / ".venv")
    else:                   # the suite runs in another environment: the same commands
        bin_ = root / ".venv" / "bin"
        bin_.mkdir(parents=True)
        os.symlink(sys.executable, bin_ / "python")
        shim = bin_ / "blocksim"
        shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m blocksim.cli "$@"\n')
        shim.chmod(0o755)
    return root


def check_output(command, expected, stdout):
    """The page's output lines, up to a `...`, with any wall time."""
    if expected is None:
        return
    assert expected, f"{command}: a console block shows the output of each command"
    marks = [i for i, e in enumerate(expected) if e.strip() == "..."]
    shown = expected[:marks[0]] if marks else expected
    actual = stdout.splitlines()
    if not marks:
        assert len(actual) == len(shown), (command, stdout)
    for want, got in zip(shown, actual):
        wall = r"wall time [0-9.]+ s"
        pattern = wall.join(re.escape(part) for part in re.split(wall, want))
        assert re.fullmatch(pattern, got), (command, want, got)


def run_page(page, tmp_path, slow):
    """Run the page's blocks of the tier; fail naming the first block that failed."""
    root = scratch_copy(tmp_path)
    chosen = [b for b in runnable(slow) if b.page == page]
    plan, first = [], True
    for b in chosen:
        commands = []
        for command, _ in b.commands():
            argv = None if (slow or first) else doc_blocks.blocksim_argv(command)
            commands.append([command, argv is not None])
            first = False
        plan.append({"where": b.where, "lang": b.lang, "text": b.text, "commands": commands})
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    results_file = tmp_path / "results.json"
    proc = subprocess.run([sys.executable, SESSION, str(tmp_path / "plan.json"),
                           str(results_file)], cwd=root, capture_output=True, text=True,
                          timeout=3600)
    log = proc.stdout[-4000:] + proc.stderr[-4000:]
    results = json.loads(results_file.read_text()) if results_file.exists() else []
    assert proc.returncode == 0 and len(results) == len(chosen), log
    for b, result in zip(chosen, results):
        assert result["ok"], f"{b.where} ({b.lang}) fails:\n{result['error']}\n{log}"
        for (command, expected), stdout in zip(b.commands(), result["stdout"]):
            check_output(command, expected, stdout)
    return root


def test_blocks_are_found_and_every_mark_says_why():
    """The counts the issue asked for, and the marks' own rules."""
    assert [b.where for b in BLOCKS if b.problems] == []
    assert all(b.why for b in BLOCKS if b.mark)
    fast, all_ = runnable(slow=False), runnable(slow=True)
    assert len(fast) >= 30 and len(all_) > len(fast)
    assert {"README.md", "docs/index.md", "docs/cli.md", "docs/linearize.md",
            "docs/accelerated.md", "docs/studies.md"} <= set(pages_with(all_))


def test_the_extractor_reads_marks_and_commands(tmp_path, monkeypatch):
    """A page made here: each kind of fence, both ways of marking, a continued line."""
    page = tmp_path / "docs" / "page.md"
    page.parent.mkdir()
    page.write_text("text\n\n<!-- no-run: a fragment -->\n```python\nmodel\n```\n"
                    "```sh slow: a long one\n.venv/bin/blocksim run a.yaml \\\n"
                    "    --t-final 2   # two seconds\n# a comment\n```\n"
                    "```yaml\na: 1\n```\n"
                    "```console\n$ .venv/bin/blocksim check a.yaml\nmodel 'a'\n...\n```\n"
                    "<!-- slow -->\n```bash\nls\n```\n")
    monkeypatch.setattr(doc_blocks, "ROOT", str(tmp_path))
    found = doc_blocks.blocks("docs/page.md")
    assert [(b.line, b.lang, b.mark) for b in found] == [
        (4, "python", "no-run"), (7, "sh", "slow"), (15, "console", None), (21, "sh", "slow")]
    assert found[0].why == "a fragment" and found[1].why == "a long one"
    assert found[1].commands() == [
        (".venv/bin/blocksim run a.yaml      --t-final 2   # two seconds", None)]
    assert found[2].commands() == [(".venv/bin/blocksim check a.yaml", ["model 'a'", "..."])]
    assert found[3].problems == ["`slow` without a reason"]


def test_only_plain_blocksim_commands_run_in_process():
    assert doc_blocks.blocksim_argv(".venv/bin/blocksim run x.yaml --metric m='max(x.out)'") \
        == ["run", "x.yaml", "--metric", "m=max(x.out)"]
    for command in (".venv/bin/blocksim run x.yaml > out.txt", "blocksim run x.yaml",
                    ".venv/bin/blocksim run $FILE", ".venv/bin/python -m blocksim.cli run x",
                    ".venv/bin/blocksim check a.yaml && ls"):
        assert doc_blocks.blocksim_argv(command) is None, command


def test_every_blocksim_command_is_the_installed_one_with_valid_arguments():
    """`blocksim` as the docs write it, .venv/bin/blocksim, and arguments the parser takes
    (every block but no-run ones, slow included)."""
    parser = _parser()
    found = [(b.where, c) for b in runnable(slow=True) for c, _ in b.commands()]
    assert len(found) >= 25
    for where, command in found:
        argv = shlex.split(command, comments=True)
        assert argv[0] != "blocksim", f"{where}: write `.venv/bin/blocksim` ({command})"
        if argv[0] == ".venv/bin/blocksim":
            parser.parse_args(argv[1:])          # exits (fails the test) on a usage error


def test_each_tutorial_step_writes_its_own_files():
    """No file name is written twice on the tutorial page (commands and Python snippets)."""
    page = [b for b in BLOCKS if b.page == "docs/index.md"]
    names = []
    for b in page:
        for command, _ in b.commands():
            argv = shlex.split(command, comments=True)
            names += [argv[i + 1] for i, a in enumerate(argv) if a in ("--out", "--plot", "-o")]
        if b.lang == "python":
            names += re.findall(r"\.save\(\"([^\"]+)\"\)", b.text)
            names += re.findall(r"dump\([^,]+, \"([^\"]+)\"\)", b.text)
    assert len(names) >= 8
    assert len(names) == len(set(names)), sorted(names)


@pytest.mark.parametrize("page", pages_with(runnable(slow=False)))
def test_the_pages_blocks_run_as_pasted(page, tmp_path):
    root = run_page(page, tmp_path, slow=False)
    assert not list((root / "diagrams").glob("*.svg")), "draw wrote beside the diagram"


@pytest.mark.slow
@pytest.mark.parametrize("page", pages_with(runnable(slow=True)))
def test_all_the_pages_blocks_run_in_bash(page, tmp_path):
    run_page(page, tmp_path, slow=True)
