"""Runs one page's code blocks in order, as a reader pastes them, in one process.

    python tests/doc_session.py PLAN.json RESULTS.json     (cwd: a copy of the repository)

PLAN is a list of {"where", "lang", "text", "commands"}; `commands` are
[command, in_process] pairs of an sh/console block. A python block runs as a script
from the root (`runpy.run_path(..., run_name="__main__")`: its own `__main__`, so a
`spawn`ed worker process imports it again as it would a script, and its
`if __name__ == "__main__":` matters). A command runs in bash with `.venv/bin` first on
PATH, or, when `in_process` (a plain `.venv/bin/blocksim ...`: the fast tier's cheap
variant), as `blocksim.cli.main(argv)` here, which saves a Python start-up a command.
RESULTS gets, per block, whether it passed, its error, and each command's stdout.
"""

import contextlib
import io
import json
import os
import runpy
import shlex
import subprocess
import sys
import traceback

ROOT = os.getcwd()
sys.path[0] = ROOT          # as `python FILE` from the root, or a REPL there


def shell_env():
    env = dict(os.environ)
    venv = os.path.join(ROOT, ".venv")
    env["VIRTUAL_ENV"] = venv
    env["PATH"] = os.path.join(venv, "bin") + os.pathsep + env.get("PATH", "")
    env.pop("PYTHONHOME", None)
    return env


def run_python(block, index):
    folder = os.path.join(ROOT, ".doc-blocks")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f"block{index}.py")
    with open(path, "w", encoding="utf-8") as f:
        f.write(block["text"])
    try:
        runpy.run_path(path, run_name="__main__")
    finally:
        os.chdir(ROOT)
        if "matplotlib.pyplot" in sys.modules:      # a block's figures, not the next's
            sys.modules["matplotlib.pyplot"].close("all")


def run_in_process(argv):
    from blocksim.cli import main
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            code = main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    finally:
        os.chdir(ROOT)
    return code, out.getvalue(), ""


def run_shell(command):
    proc = subprocess.run(command, shell=True, executable="/bin/bash", cwd=ROOT,
                          env=shell_env(), capture_output=True, text=True, timeout=1800)
    return proc.returncode, proc.stdout, proc.stderr


def run_block(block, index):
    result = {"where": block["where"], "ok": True, "error": "", "stdout": []}
    if block["lang"] == "python":
        try:
            run_python(block, index)
        except BaseException:   # noqa: BLE001 - reported to the test, which fails
            result.update(ok=False, error=traceback.format_exc())
        return result
    for command, in_process in block["commands"]:
        if in_process:
            code, stdout, stderr = run_in_process(shlex.split(command, comments=True)[1:])
        else:
            code, stdout, stderr = run_shell(command)
        sys.stdout.write(stdout)
        sys.stderr.write(stderr)
        result["stdout"].append(stdout)
        if code != 0:
            result.update(ok=False, error=f"`{command}` exited with {code}:\n{stderr}")
            break
    return result


def main():
    plan_file, results_file = sys.argv[1:3]
    with open(plan_file, encoding="utf-8") as f:
        plan = json.load(f)
    results = []
    for index, block in enumerate(plan):
        print(f"--- {block['where']}", flush=True)
        results.append(run_block(block, index))
        with open(results_file, "w", encoding="utf-8") as f:     # so far, if killed
            json.dump(results, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
