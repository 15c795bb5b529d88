"""Bad parameters: errors name the parameter, the expected and the found value."""
import math

import numpy as np
import pytest

from blocks.marine import (ParametricRAO, ShipMotion, ShipMotionTable, TabulatedRAO,
                           WaveSpectrum, encounter_frequency, jonswap, sea_state)


@pytest.mark.parametrize("kwargs, message", [
    (dict(hs=-1.0), r"ShipMotion: hs must be a finite number >= 0 \(m\), got -1.0"),
    (dict(t0=0.0), r"ShipMotion: t0 must be a finite number > 0 \(s\), got 0.0"),
    (dict(t0=float("nan")), r"t0 must be a finite number > 0 \(s\), got nan"),
    (dict(spectrum="PM"), r"ShipMotion: spectrum must be one of 'ITTC', 'JONSWAP', got 'PM'"),
    (dict(spectrum="JONSWAP", gamma=0.5), r"gamma must be a finite number >= 1 and <= 10"),
    (dict(speed=-2.0), r"ShipMotion: speed must be a finite number >= 0 \(m/s\), got -2.0"),
    (dict(heading="head"), r"ShipMotion: heading must be a finite number \(rad\), got 'head'"),
    (dict(n_components=0), r"ShipMotion: n_components must be an integer >= 1, got 0"),
    (dict(n_components=10.5), r"n_components must be an integer >= 1, got 10.5"),
    (dict(seed=-3), r"ShipMotion: seed must be a non-negative integer or None, got -3"),
    (dict(omega_range=(2.0, 1.0)), r"omega_range must satisfy 0 < low < high < inf rad/s, "
                                   r"got \(2, 1\)"),
    (dict(omega_range=3.0), r"omega_range must be a pair \(low, high\) in rad/s, got 3.0"),
    (dict(raos={"heaves": None}), r"raos has unknown DOF 'heaves'; expected names from roll"),
    (dict(raos={"heave": 1.0}), r"raos\['heave'\] must have a response\(omega, omega_e, "
                                r"heading\) method, got float"),
    (dict(raos=[1, 2]), r"raos must be a mapping from DOF name to RAO, got list"),
])
def test_ship_motion_parameters(kwargs, message):
    args = dict(hs=3.25, t0=9.7)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        ShipMotion(**args)


def test_rao_returning_wrong_shape():
    class Bad:
        def response(self, omega, omega_e, heading):
            return np.ones(3)
    with pytest.raises(ValueError, match=r"raos\['roll'\].response must return 100 finite "
                                         r"values, got shape \(3,\)"):
        ShipMotion(3.25, 9.7, raos={"roll": Bad()})


def test_sea_state_errors():
    with pytest.raises(ValueError, match=r"sea_state: code must be an integer >= 0 and <= 9, "
                                         r"got 10"):
        sea_state(10)
    with pytest.raises(ValueError, match=r"sea state 1 has no tabulated modal period; pass t0"):
        ShipMotion.from_sea_state(1)
    assert ShipMotion.from_sea_state(1, t0=3.0).spectrum.hs == 0.05


def test_spectrum_function_errors():
    with pytest.raises(ValueError, match=r"WaveSpectrum: kind must be one of 'ITTC', 'JONSWAP'"):
        WaveSpectrum(3.0, 9.0, kind="Bretschneider")
    with pytest.raises(ValueError, match=r"jonswap: gamma must be a finite number >= 1 and "
                                         r"<= 10, got 12"):
        jonswap(1.0, 3.0, 9.0, gamma=12)
    with pytest.raises(ValueError, match=r"n = 4 needs a finite upper frequency"):
        WaveSpectrum(3.0, 9.0).moment(4)
    with pytest.raises(ValueError, match=r"encounter_frequency: speed must be a finite number "
                                         r"\(m/s\), got nan"):
        encounter_frequency(1.0, float("nan"), math.pi)


@pytest.mark.parametrize("make, message", [
    (lambda: ParametricRAO("heaving"), r"ParametricRAO: excitation must be one of 'roll'"),
    (lambda: ParametricRAO("roll", natural_frequency=-1.0),
     r"natural_frequency must be a finite number > 0 \(rad/s\), got -1.0"),
    (lambda: ParametricRAO("roll", natural_frequency=0.6, damping=0.0),
     r"ParametricRAO: damping must be a finite number > 0, got 0.0"),
    (lambda: ParametricRAO("roll", gain=[1, 2], headings=[0.0, 1.0, 2.0]),
     r"gain must have one value per heading \(3\), got 2"),
    (lambda: ParametricRAO("roll", gain=[1, 2], headings=[0.0, 4.0]),
     r"headings must lie within \[0, π\] rad"),
    (lambda: TabulatedRAO([0.1, 0.5, 1.0], [1.0, 0.5], [0, 0, 0]),
     r"TabulatedRAO: amplitude must have 3 values along its last axis \(one per omega\), got 2"),
    (lambda: TabulatedRAO([0.5, 0.1], [1.0, 0.5], [0, 0]),
     r"TabulatedRAO: omega must be strictly increasing"),
    (lambda: TabulatedRAO([0.1, 0.5], [[1.0, 0.5]], [[0, 0]], headings=[0.0, 1.0]),
     r"amplitude and phase must have 2 rows \(one per heading\), got 1 and 1"),
])
def test_rao_parameters(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_table_parameters():
    t = np.arange(5.0)
    with pytest.raises(ValueError, match=r"values must have shape \(5, 6\) or \(5, 18\), "
                                         r"got \(5, 7\)"):
        ShipMotionTable(t, np.zeros((5, 7)))
    with pytest.raises(ValueError, match=r"out_of_range must be one of 'error', 'hold', "
                                         r"got 'wrap'"):
        ShipMotionTable(t, np.zeros((5, 6)), out_of_range="wrap")
    with pytest.raises(ValueError, match=r"time must be strictly increasing"):
        ShipMotionTable(t[::-1], np.zeros((5, 6)))
