"""The shell commands of README.md, docs/index.md and docs/cli.md work when pasted in
order into a fresh clone after the README's set-up, and print what the pages show.

Commands are the lines of ```sh/```bash blocks and the `$ ` lines of ```console blocks
(whose other lines are the expected output; `...` ends a shortened listing, and wall
times differ from run to run). All of them, in order in one temporary copy, run in the
slow tier (1-2 min); the fast tier parses every command and runs the tutorial's `check`.
"""

import os
import re
import shlex
import shutil
import subprocess
import sys

import pytest

from blocksim.cli import _parser

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
PAGES = ["README.md", "docs/index.md", "docs/cli.md"]
BLOCK = re.compile(r"```(sh|bash|console)\n(.*?)```", flags=re.S)
SETUP = ["make demo", "make test"]      # the README's set-up: what the commands come after


def commands(page):
    """[(command, expected output lines or None)] of one page, in order."""
    text = open(os.path.join(ROOT, page), encoding="utf-8").read()
    out = []
    for lang, body in BLOCK.findall(text):
        if lang != "console":
            out += [(line.strip(), None) for line in body.splitlines()
                    if line.strip() and not line.strip().startswith("#")]
            continue
        for line in body.splitlines():
            if line.startswith("$ "):
                out.append((line[2:].strip(), []))
            else:
                out[-1][1].append(line)
    return out


def all_commands():
    found = [(page, cmd, expected) for page in PAGES for cmd, expected in commands(page)]
    setup = [cmd.split("#")[0].strip() for page, cmd, _ in found if cmd.startswith("make ")]
    assert setup == SETUP        # nothing but the set-up is left out
    return [c for c in found if not c[1].startswith("make ")]


def workspace(tmp_path):
    """A fresh clone's working folder: the diagrams, and .venv/bin/blocksim."""
    shutil.copytree(os.path.join(ROOT, "diagrams"), tmp_path / "diagrams")
    real = os.path.join(ROOT, ".venv", "bin", "blocksim")
    (tmp_path / ".venv" / "bin").mkdir(parents=True)
    if os.path.exists(real):
        os.symlink(real, tmp_path / ".venv" / "bin" / "blocksim")
    else:           # the suite runs in another environment: the same command, from it
        shim = tmp_path / ".venv" / "bin" / "blocksim"
        shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m blocksim.cli "$@"\n')
        shim.chmod(0o755)
    return tmp_path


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


def run(command, cwd):
    proc = subprocess.run(command, shell=True, executable="/bin/bash", cwd=cwd,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, (command, proc.stderr)
    return proc.stdout


def test_every_command_is_the_installed_blocksim_with_valid_arguments():
    found = all_commands()
    assert len(found) >= 15
    parser = _parser()
    for page, command, _ in found:
        argv = shlex.split(command, comments=True)
        assert argv[0] == ".venv/bin/blocksim", (page, command)
        parser.parse_args(argv[1:])          # exits (fails the test) on a usage error


def test_each_tutorial_step_writes_its_own_files():
    """No file name is written twice on the tutorial page (commands and Python snippets)."""
    text = open(os.path.join(ROOT, "docs", "index.md"), encoding="utf-8").read()
    names = []
    for command, _ in commands("docs/index.md"):
        argv = shlex.split(command)
        names += [argv[i + 1] for i, a in enumerate(argv) if a in ("--out", "--plot", "-o")]
    names += re.findall(r"\.save\(\"([^\"]+)\"\)", text)
    names += re.findall(r"dump\([^,]+, \"([^\"]+)\"\)", text)
    assert len(names) >= 8
    assert len(names) == len(set(names)), sorted(names)


def test_the_tutorials_check_as_pasted(tmp_path):
    cwd = workspace(tmp_path)
    command, expected = next((c, e) for c, e in commands("docs/index.md") if " check " in c)
    assert len(expected) >= 5
    check_output(command, expected, run(command, cwd))


@pytest.mark.slow
def test_all_commands_as_pasted_in_order(tmp_path):
    cwd = workspace(tmp_path)
    for page, command, expected in all_commands():
        check_output(command, expected, run(command, cwd))
    assert not list((cwd / "diagrams").glob("*.svg"))     # draw wrote to the working folder
