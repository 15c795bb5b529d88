"""Result plots: one axis per signal group, components labelled, units and presets."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import blocks  # noqa: E402
from blocksim import BlocksimError, Diagram, Result, simulate  # noqa: E402
from blocksim.present.plotting import (PRESETS, plot_result, register_preset, signal_groups,  # noqa: E402
                               signal_metadata)


@pytest.fixture(scope="module")
def result():
    """A vector signal (c.out, 3 components), scalars (s.out, g.out) and a held one (z.out)."""
    d = Diagram("plots")
    d.add("c", blocks.Constant([1.0, 2.0, 3.0]))
    d.add("s", blocks.Sine(amplitude=2.0))
    d.add("g", blocks.Gain(0.5))
    d.add("z", blocks.ZeroOrderHold(sample_time=0.5))
    d.add("t1", blocks.Terminator())
    d.add("t2", blocks.Terminator())
    d.connect("c", "t1")
    d.connect("s", "g", "z")
    d.connect("g", "t2")
    model = d.compile()
    r = simulate(model, t_final=2.0, solver="rk4", dt=0.05)
    r.meta["signals"] = signal_metadata(model)
    r.meta["signals"]["s.out"]["unit"] = "V"          # as a block with port units would say
    return r


def test_groups_split_vectors_and_group_scalars_by_block(result):
    panels = signal_groups(result)
    by_title = {p["title"]: p for p in panels}
    assert by_title["c.out"]["labels"] == ["c.out[0]", "c.out[1]", "c.out[2]"]
    assert by_title["s"]["unit"] == "V" and by_title["s"]["signals"] == ["s.out"]
    assert [p["title"] for p in signal_groups(result, ["g.out", "s.out"])] == ["g", "s"]


def test_plot_draws_each_component_and_puts_units_on_the_axes(result):
    fig = plot_result(result)
    axes = {ax.get_title(loc="left"): ax for ax in fig.axes}
    assert set(axes) == {"c.out", "s", "g", "z"}
    lines = axes["c.out"].get_lines()
    assert [l.get_label() for l in lines] == ["c.out[0]", "c.out[1]", "c.out[2]"]
    np.testing.assert_array_equal(lines[2].get_ydata(), 3.0)
    assert axes["s"].get_ylabel() == "[V]"
    # the panels without a unit are named once, under the time axis, not as '[any]'
    assert fig.axes[-1].get_xlabel() == ("time [s]\nno unit known for c.out, g, z (a block's "
                                         "`unit:` in the file gives one)")
    # the ZOH output is held between hits: drawn as steps, the sine as a line
    assert axes["z"].get_lines()[0].get_drawstyle() == "steps-post"
    assert axes["s"].get_lines()[0].get_drawstyle() == "default"
    np.testing.assert_allclose(axes["s"].get_lines()[0].get_ydata(), 2 * np.sin(result.t))
    plt.close(fig)


def test_presets_are_data_and_may_come_from_the_result(result, tmp_path):
    spec = {"title": "shaped", "panels": [
        {"signals": ["s.out", "g.out"], "title": "sine and half", "ylabel": "u", "unit": "V",
         "labels": ["u", "u/2"]}]}
    r = Result(result.t, result.values, result.layout, meta={"plot_presets": {"mine": spec}})
    fig = plot_result(r, preset="mine", path=tmp_path / "p.png")
    (ax,) = fig.axes
    assert ax.get_ylabel() == "u [V]" and ax.get_title(loc="left") == "sine and half"
    assert [l.get_label() for l in ax.get_lines()] == ["u", "u/2"]
    assert fig._suptitle.get_text() == "shaped"
    assert (tmp_path / "p.png").stat().st_size > 5000
    plt.close(fig)
    register_preset("test_only", spec)
    assert PRESETS["test_only"] is spec
    with pytest.raises(BlocksimError, match="unknown plot preset 'mien'. Did you mean 'mine'"):
        plot_result(r, preset="mien")
    with pytest.raises(BlocksimError, match="must be"):
        register_preset("bad", {"panels": [{"signals": []}]})


def test_unknown_signal_names_the_nearest(result):
    with pytest.raises(BlocksimError, match=r"no signal 'g.uot' in the result. Did you mean 'g.out'"):
        plot_result(result, signals=["g.uot"])
