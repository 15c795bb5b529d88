"""Checks that the accelerated mode gives the normal mode's Result (issue 17): the normal
mode is the reference, which the other tests check against analytic values."""

import numpy as np

from blocksim import simulate


def both(diagram_or_model, **options):
    """(normal, accelerated) Results of one diagram with the same options."""
    return (simulate(diagram_or_model, **options),
            simulate(diagram_or_model, mode="accelerated", **options))


def assert_same(normal, accelerated, rtol=1e-10, counts=False):
    """The same times, signals and states to `rtol`; with `counts` the same steps, RHS
    evaluations (the dense output's minor passes included) and events."""
    np.testing.assert_array_equal(accelerated.t, normal.t)
    assert accelerated.names == normal.names
    for name in normal.names:
        np.testing.assert_allclose(accelerated[name], normal[name], rtol=rtol, atol=1e-300,
                                   err_msg=name)
    np.testing.assert_allclose(accelerated.states, normal.states, rtol=rtol, atol=1e-300)
    if counts:
        for key in ("steps", "rhs_evaluations", "events"):
            assert accelerated.stats[key] == normal.stats[key], key
