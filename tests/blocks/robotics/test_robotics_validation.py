"""Bad arguments fail in the constructor (or at the call) with messages naming the parameter."""

import numpy as np
import pytest

from blocks.robotics import Link, Payload, SerialArm, hat_arm


@pytest.mark.parametrize("kwargs, message", [
    ({"mass": -1}, "Link: parameter 'mass' must be >= 0, got -1"),
    ({"joint": "spherical"}, "Link: parameter 'joint' must be one of"),
    ({"a": float("nan")}, "Link: parameter 'a' must be finite"),
    ({"alpha": "90"}, "Link: parameter 'alpha' must be a real number"),
    ({"com": (0, 0)}, "Link: parameter 'com' must be 3 finite numbers"),
    ({"inertia": np.eye(2)}, "Link: parameter 'inertia' must be a finite 3x3 matrix"),
    ({"inertia": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]}, "Link: parameter 'inertia' must be symmetric"),
    ({"inertia": np.diag([1.0, -1.0, 1.0])}, "Link: parameter 'inertia' must be positive semi-definite"),
])
def test_link_rejects(kwargs, message):
    params = dict(a=1.0, alpha=0.0, d=0.0)
    params.update(kwargs)
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        Link(**params)


def test_serial_arm_rejects():
    link = Link(a=1.0, alpha=0.0, d=0.0, mass=1.0)
    with pytest.raises(ValueError, match="parameter 'links'"):
        SerialArm([])
    with pytest.raises(ValueError, match="parameter 'method'"):
        SerialArm([link], method="fast")
    with pytest.raises(ValueError, match="parameter 'mount' must have a proper rotation"):
        SerialArm([link], mount=np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="parameter 'tool' must be a finite 4x4"):
        SerialArm([link], tool=np.eye(3))
    with pytest.raises(ValueError, match="parameter 'gravity'"):
        SerialArm([link], gravity=(0, -9.81))
    with pytest.raises(ValueError, match="Payload: parameter 'mass' must be >= 0"):
        SerialArm([link], payload=-2.0)
    with pytest.raises(ValueError, match="parameter 'payload'"):
        SerialArm([link], payload="heavy")
    with pytest.raises(ValueError, match="Payload: parameter 'inertia'"):
        Payload(1.0, inertia=np.ones((3, 3)) * -1)


@pytest.mark.parametrize("method", ["numeric", "symbolic"])
def test_calls_check_sizes(method, hat_pair):
    arm = hat_pair[0] if method == "symbolic" else hat_pair[1]
    z = np.zeros(3)
    with pytest.raises(ValueError, match="q must have 3 numbers"):
        arm.forward_dynamics([0.0, 0.0], z, z)
    with pytest.raises(ValueError, match="sea state must have 18 numbers"):
        arm.forward_dynamics(z, z, z, sea=np.zeros(6))
    with pytest.raises(ValueError, match="f_ext must have 3"):
        arm.inverse_dynamics(z, z, z, f_ext=np.zeros(4))


def test_accepts_lists_tuples_and_arrays(hat_pair):
    arm = hat_pair[0]
    ref = arm.forward_dynamics(np.array([0.1, 0.9, -1.2]), np.zeros(3), np.zeros(3))
    assert arm.forward_dynamics([0.1, 0.9, -1.2], (0, 0, 0), [0, 0, 0]) == pytest.approx(ref)
    assert hat_arm().forward_dynamics((0.1, 0.9, -1.2), [0, 0, 0], np.zeros(3)) == pytest.approx(ref)
