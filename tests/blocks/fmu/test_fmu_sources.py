"""The test FMUs themselves, checked by FMPy (the reference FMI library) before blocksim
uses them: its validation accepts each model description, and its own solver reproduces
the analytic solutions."""

import math

import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.validation import validate_fmu  # noqa: E402

BUILDS = [("msd", 2, ("me", "cs")), ("msd", 3, ("me", "cs")), ("msd", 2, ("cs",)),
          ("msd", 3, ("cs",)), ("bouncing_ball", 2, ("me",)), ("bouncing_ball", 3, ("me",)),
          ("vanderpol", 2, ("me",)), ("vanderpol", 3, ("me",)), ("timer", 2, ("me",)),
          ("timer", 3, ("me",))]


@pytest.mark.parametrize("model,fmi,interfaces", BUILDS)
def test_fmpy_validates_the_test_fmu(fmu, model, fmi, interfaces):
    assert validate_fmu(fmu(model, fmi, interfaces)) == []


@pytest.mark.parametrize("fmi", [2, 3])
def test_msd_under_fmpy_matches_the_analytic_free_response(fmu, fmi):
    # x(t) = e^{-ζωt}(cos ω_d t + ζω/ω_d sin ω_d t) for x(0) = 1, v(0) = 0 (m = 1, k = 40, c = 0.8)
    result = fmpy.simulate_fmu(fmu("msd", fmi, ("me", "cs")), fmi_type="ModelExchange",
                               solver="CVode", relative_tolerance=1e-8, stop_time=1.0,
                               output=["y"])
    s, wd = 0.4, math.sqrt(40 - 0.16)
    expected = math.exp(-s) * (math.cos(wd) + s / wd * math.sin(wd))
    assert result["y"][-1] == pytest.approx(expected, abs=1e-5)


@pytest.mark.parametrize("fmi", [2, 3])
def test_timer_under_fmpy_flips_its_slope_at_its_time_events(fmu, fmi):
    # x' = +1 on [0, 0.3), −1 on [0.3, 0.6), +1 on [0.6, 0.9), −1 after: x(1) = 0.2 m
    result = fmpy.simulate_fmu(fmu("timer", fmi), fmi_type="ModelExchange", stop_time=1.0,
                               output=["y"])
    assert result["y"][-1] == pytest.approx(0.2, abs=1e-6)
