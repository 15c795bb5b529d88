"""The test FMUs (tests/fmus/), compiled once per session into a session tmp folder.

`fmu(model, fmi, interfaces, directional)` returns the path of the built FMU; a test that
needs one skips with a one-line reason where there is no C compiler or no FMPy.
"""

import pytest

from tests.fmus.build import build_fmu, compiler


@pytest.fixture(scope="session")
def fmu(tmp_path_factory):
    pytest.importorskip("fmpy", reason="FMPy is not installed (pip install blocksim[fmu])")
    if compiler() is None:
        pytest.skip("no C compiler (cc/gcc) to build the test FMUs")
    folder = tmp_path_factory.mktemp("fmus")

    def build(model, fmi=3, interfaces=("me",), directional=True):
        return build_fmu(model, fmi, tuple(interfaces), str(folder), directional)
    return build
