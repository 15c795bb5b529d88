"""Plots people can read (issue 11 item 6): units from the ports on the axes, legends
outside the data and inside the figure, one panel per component when scales differ.

Expected values: the units the ports declare (Clock: s; Derivative: 'in/s', relative, so
none), the panel rule of blocksim/present/plotting.py (ranges within a factor SHARE_RATIO = 10
of the common span), and matplotlib's own rendered extents for the legend's placement."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import blocks  # noqa: E402
from blocksim import Diagram, Result, simulate  # noqa: E402
from blocksim.present.plotting import plot_result, share_panel, signal_groups, signal_metadata  # noqa: E402

T = np.linspace(0.0, 10.0, 201)


def simulated(parts, wires, t_final=1.0):
    d = Diagram("units")
    for name, block in parts.items():
        d.add(name, block)
    for src, dst in wires:
        d.connect(src, dst)
    model = d.compile()
    r = simulate(model, t_final=t_final, solver="rk4", dt=0.1)
    r.meta["signals"] = signal_metadata(model)      # as `blocksim run` stores it
    return r


def test_a_ports_unit_reaches_the_axis_label():
    r = simulated({"clock": blocks.Clock(), "rate": blocks.Derivative(),
                   "sink": blocks.Terminator()}, [("clock", "rate"), ("rate", "sink")])
    fig = plot_result(r)
    labels = {ax.get_title(loc="left"): ax.get_ylabel() for ax in fig.axes}
    # Clock's port declares s; the Derivative's 'in/s' of s is 1 (blocksim/present/units.py)
    assert labels == {"clock": "[s]", "rate": "[1]"}
    plt.close(fig)


def test_a_preset_panel_without_a_unit_takes_the_ports():
    r = simulated({"clock": blocks.Clock(), "sink": blocks.Terminator()}, [("clock", "sink")])
    r.meta["plot_presets"] = {"p": {"panels": [{"signals": ["clock.out"], "ylabel": "time"}]}}
    fig = plot_result(r, preset="p")
    assert fig.axes[0].get_ylabel() == "time [s]"
    plt.close(fig)


@pytest.mark.parametrize("traces, shared", [
    ([np.sin(T), 0.5 * np.sin(T)], True),                        # ranges 2 and 1, span 2
    ([1.88 + 0.005 * np.sin(T), 0.004 * np.sin(T), 1.2 + 0.02 * np.sin(T)], False),  # HAT tip
    ([np.full_like(T, 1.0), np.full_like(T, 2.0), np.full_like(T, 3.0)], True),      # constants
    ([np.sin(T) + 9.0, np.sin(T) - 9.0 + 0.0], False),           # ranges 2, span 20: < 1/10
    ([np.linspace(0, 1, T.size), np.linspace(0, 10, T.size)], True),  # exactly 1/10: shares
    ([np.linspace(0, 0.999, T.size), np.linspace(0, 10, T.size)], False),
])
def test_the_panel_rule(traces, shared):
    assert share_panel(np.column_stack(traces)) is shared


def vector_result(columns):
    values = np.column_stack(columns)
    layout = {"v.out": (0, (values.shape[1],))}
    return Result(T, values, layout)


def test_a_vector_of_different_scales_gets_one_panel_per_component():
    r = vector_result([1.88 + 0.005 * np.sin(T), 0.004 * np.sin(T), 1.2 + 0.02 * np.sin(T)])
    assert [p["signals"] for p in signal_groups(r)] == [["v.out[0]"], ["v.out[1]"], ["v.out[2]"]]
    fig = plot_result(r)
    assert [ax.get_title(loc="left") for ax in fig.axes] == ["v.out[0]", "v.out[1]", "v.out[2]"]
    np.testing.assert_array_equal(fig.axes[1].get_lines()[0].get_ydata(), 0.004 * np.sin(T))
    assert all(ax.get_legend() is None for ax in fig.axes)      # the title names the trace
    plt.close(fig)


def assert_legends_outside_the_data_inside_the_figure(fig):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    page = fig.bbox
    occupied = []
    for ax in fig.axes:
        occupied.append(ax.get_window_extent(renderer))
        for axis in (ax.xaxis, ax.yaxis):
            box = axis.get_tightbbox(renderer)
            if box is not None and box.width > 0:
                occupied.append(box)
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert legends
    for legend in legends:
        box = legend.get_window_extent(renderer)
        assert page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0 and box.y1 <= page.y1
        for other in occupied:
            assert not box.overlaps(other), (box, other)


def test_the_hats_18_entry_legend_stays_inside_the_figure_beside_its_panel():
    """An 18-component signal of one scale (as the HAT's sea-state vector can be) shares a
    panel; its legend must neither cover data or ticks nor leave the figure."""
    r = vector_result([np.sin(T + k) * (1 + 0.05 * k) for k in range(18)])
    fig = plot_result(r)
    (ax,) = fig.axes
    assert len(ax.get_legend().get_texts()) == 18
    assert_legends_outside_the_data_inside_the_figure(fig)
    plt.close(fig)


def test_legends_of_several_panels_stay_clear_of_every_axis():
    d = {"a": [np.sin(T), np.cos(T)], "b": [np.sin(2 * T), 0.5 * np.sin(2 * T), np.cos(T)]}
    values = np.column_stack(d["a"] + d["b"])
    r = Result(T, values, {"a.out": (0, (2,)), "b.out": (2, (3,))})
    fig = plot_result(r)
    assert len(fig.axes) == 2
    assert_legends_outside_the_data_inside_the_figure(fig)
    plt.close(fig)


def test_one_blocks_scalar_outputs_of_different_scales_get_a_panel_each():
    """x.a moves by 2 around 100, x.b by 2 around 0: ranges 2 against a span of 102."""
    values = np.column_stack([100.0 + np.sin(T), np.sin(T)])
    r = Result(T, values, {"x.a": (0, ()), "x.b": (1, ())})
    assert [p["signals"] for p in signal_groups(r)] == [["x.a"], ["x.b"]]
    r = Result(T, np.column_stack([np.sin(T), 0.5 * np.cos(T)]), {"x.a": (0, ()), "x.b": (1, ())})
    assert [p["signals"] for p in signal_groups(r)] == [["x.a", "x.b"]]
