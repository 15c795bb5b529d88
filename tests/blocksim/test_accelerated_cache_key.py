"""The accelerated mode's cache key (issue 17): a kernel's fingerprint changes with the
constants its code reads — numba freezes them into the compiled code, so a changed one
must not load the old machine code — and is the same for the same code and values in
any process (no object addresses in it)."""

import subprocess
import sys
import types

from blocksim.accelerated.kernels import fingerprint

SOURCE = '''
import numpy as np
LIMIT = {limit}
TABLE = np.array([1.0, {last}])
def clipped(t, u, x, d):
    return min(u[0], LIMIT) + TABLE[-1]
'''


def kernel(limit=1.0, last=2.0):
    module = types.ModuleType("kernel_module_for_the_key")
    exec(SOURCE.format(limit=limit, last=last), module.__dict__)  # noqa: S102 - test source
    return module.clipped


def test_a_changed_constant_or_table_is_a_new_key():
    base = fingerprint(kernel())
    assert fingerprint(kernel()) == base
    assert fingerprint(kernel(limit=1.5)) != base
    assert fingerprint(kernel(last=2.5)) != base


def test_the_key_is_the_same_in_another_process():
    source = SOURCE.format(limit=1.0, last=2.0)
    code = ("import types; from blocksim.accelerated.kernels import fingerprint; "
            "m = types.ModuleType('kernel_module_for_the_key'); "
            f"exec({source!r}, m.__dict__); print(fingerprint(m.clipped))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == fingerprint(kernel())
