"""A library's warning (numpy's, scipy's, matplotlib's, Dask's) reaches the command line as
one line, 'blocksim COMMAND: warning: ...', never as Python's 'path:line: Category:' with
the source line under it."""

import os

import numpy as np

from blocksim.cli import main
from blocksim.diagram.builders import Diagram

MSD = os.path.join(os.path.dirname(__file__), "..", "..", "diagrams", "msd.yaml")


def test_a_numpy_warning_during_a_command_is_one_line(monkeypatch, capsys):
    compile_ = Diagram.compile

    def compile_with_a_numpy_warning(self, *args, **kwargs):
        with np.errstate(divide="warn"):
            np.log(np.zeros(1))      # numpy's own RuntimeWarning, raised inside numpy
        return compile_(self, *args, **kwargs)
    monkeypatch.setattr(Diagram, "compile", compile_with_a_numpy_warning)
    assert main(["check", MSD]) == 0
    assert capsys.readouterr().err == "blocksim check: warning: divide by zero encountered in log\n"


def test_a_multi_line_warning_is_joined_into_one_line(monkeypatch, capsys):
    import warnings
    compile_ = Diagram.compile

    def compile_with_a_long_warning(self, *args, **kwargs):
        warnings.warn("first part\n  second part", UserWarning)
        return compile_(self, *args, **kwargs)
    monkeypatch.setattr(Diagram, "compile", compile_with_a_long_warning)
    assert main(["check", MSD]) == 0
    assert capsys.readouterr().err == "blocksim check: warning: first part second part\n"
