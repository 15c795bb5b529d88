"""A plot preset with broken mathtext is a clean, one-line error (issue 16 item 3).

'$\\frac{1$' is invalid mathtext (an unfinished \\frac), which matplotlib's parser
rejects; '$x_1$' is valid. The preset is checked where it enters: a file's `plots:`,
`register_preset`, and a result file's stored presets (`blocksim plot --preset`).
"""

import pytest

import blocksim
from blocksim import BlocksimError, simulate
from blocksim.cli import main
from blocksim.files.loader import DiagramFileError
from blocksim.present.plotting import register_preset
from engine_helpers import first_order_lag_loop

BROKEN = r"$\frac{1$"


def test_broken_mathtext_in_a_file_is_refused_at_its_line(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("blocks:\n  c: {type: Constant, value: 1.0}\nplots:\n"
                    f"  bad: {{panels: [{{signals: [c.out], ylabel: '{BROKEN}'}}]}}\n")
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(path)
    assert err.value.line == 4
    assert err.value.reason.startswith(f"plot preset 'bad': {BROKEN!r} is not valid mathtext: ")


def test_valid_mathtext_is_kept(monkeypatch):
    monkeypatch.setattr("blocksim.present.plotting.PRESETS", {})      # leave the real registry alone
    spec = {"title": "$x_1$ [m]", "panels": [{"signals": ["y.out"], "labels": ["$\\alpha$"]}]}
    assert register_preset("valid_mathtext", spec) is spec
    with pytest.raises(BlocksimError, match="is not valid mathtext"):
        register_preset("broken_mathtext", {"title": BROKEN, "panels": [{"signals": ["y.out"]}]})


def test_blocksim_plot_with_a_stored_broken_preset_prints_one_line(tmp_path, capsys):
    result = simulate(first_order_lag_loop(), t_final=0.5, solver="rk4", dt=0.1)
    result.meta["plot_presets"] = {"bad": {"title": BROKEN, "panels": [{"signals": ["y.out"]}]}}
    result.save(tmp_path / "r.npz")
    assert main(["plot", str(tmp_path / "r.npz"), "--preset", "bad", "-o",
                 str(tmp_path / "r.png")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is not valid mathtext" in err
    assert not (tmp_path / "r.png").exists()
