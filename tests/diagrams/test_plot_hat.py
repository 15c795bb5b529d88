"""examples/plot_hat.py: figures named after their input, titled with the case, legends
clear of the data (issue 11 items 2 and 6). Expected names and titles are the ones the
script documents; the placement is checked with matplotlib's rendered extents."""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from blocksim import Result  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "examples"))
import plot_hat  # noqa: E402

T = np.linspace(0.0, 20.0, 101)


def hat_like(sea_on, hand_on):
    force = np.column_stack([0.3 * np.sin(T), 0.2 * np.cos(T), 22.24 + np.sin(0.5 * T)])
    tip = np.column_stack([1.88 + 0.004 * np.sin(T), 0.003 * np.sin(T), 1.2 + 0.01 * np.sin(T)])
    return Result(T, np.hstack([force, tip]), {"human.force": (0, (3,)), "arm.tip": (3, (3,))},
                  parameters={"sea_state_on": float(sea_on), "hand_motion_on": float(hand_on),
                              "sea_state_code": 5.0})


@pytest.mark.parametrize("sea, hand, case", [
    (1, 1, "sea state 5 and the hand's sines"), (1, 0, "sea state 5 alone"),
    (0, 1, "the hand's sines alone"), (0, 0, "calm water, the hand still")])
def test_the_case_comes_from_the_runs_parameters(sea, hand, case):
    assert plot_hat.case_of(hat_like(sea, hand)) == case


def test_figures_are_named_after_the_input(tmp_path, capsys):
    path = tmp_path / "hat_sea.npz"
    hat_like(1, 0).save(path)
    plot_hat.main([str(path), "-o", str(tmp_path / "figs")])
    assert sorted(os.listdir(tmp_path / "figs")) == ["hat_sea_human_force.png", "hat_sea_tip.png"]
    assert f"wrote {tmp_path / 'figs' / 'hat_sea_tip.png'}" in capsys.readouterr().out


def test_title_names_the_case_and_the_legend_covers_no_axis():
    fig = plot_hat._figure(hat_like(1, 0), "arm.tip", "tip\nsea state 5 alone (hat_sea.npz)",
                           "m", plot_hat.PUBLISHED_TIP)
    assert fig._suptitle.get_text() == "tip\nsea state 5 alone (hat_sea.npz)"
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (legend,) = fig.legends
    box = legend.get_window_extent(renderer)
    assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1 and fig.bbox.y0 <= box.y0
    for ax in fig.axes:
        for other in (ax.get_window_extent(renderer), ax.xaxis.get_tightbbox(renderer),
                      ax.yaxis.get_tightbbox(renderer)):
            assert other is None or not box.overlaps(other)
    assert not box.overlaps(fig._suptitle.get_window_extent(renderer))
    plt.close(fig)
