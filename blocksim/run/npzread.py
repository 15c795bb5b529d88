"""Reading an .npz file within bounds: sizes checked from the zip directory and each
array's header before anything is inflated or allocated.

A zip bomb (a small file that inflates to gigabytes) or a crafted array header (a
shape larger than the data, an object dtype) is refused with a `BlocksimError`.
Limits: MAX_RESULT_BYTES in all, and at most MAX_RESULT_RATIO times the file's size.
"""

from __future__ import annotations

import math
import os
import zipfile

import numpy as np

from ..errors import BlocksimError
from ..limits import MAX_RESULT_BYTES, MAX_RESULT_RATIO

_MIN_ALLOWED = 64 * 1024 * 1024     # a small file may always inflate to this much


def read_npz(path: str) -> dict:
    """{name without '.npy': array} of the .npz file `path` (BlocksimError, OSError,
    zipfile.BadZipFile, ValueError on a damaged file)."""
    size = os.stat(path).st_size
    allowed = min(MAX_RESULT_BYTES, max(_MIN_ALLOWED, MAX_RESULT_RATIO * size))
    with zipfile.ZipFile(path) as z:
        infos = [i for i in z.infolist() if i.filename.endswith(".npy")]
        total = sum(i.file_size for i in infos)
        if total > allowed:
            raise BlocksimError(f"{path}: its arrays would inflate to {total} bytes, more than "
                                f"the {allowed} allowed for a {size}-byte file")
        arrays = {}
        for info in infos:
            with z.open(info) as member:
                _check_header(member, info, path)
            with z.open(info) as member:
                arrays[info.filename[:-4]] = np.lib.format.read_array(member, allow_pickle=False)
        return arrays


def _check_header(member, info, path):
    version = np.lib.format.read_magic(member)
    if version == (1, 0):
        shape, _, dtype = np.lib.format.read_array_header_1_0(member)
    elif version in ((2, 0), (3, 0)):
        shape, _, dtype = np.lib.format.read_array_header_2_0(member)
    else:
        raise ValueError(f"array format version {version}")
    if dtype.hasobject:
        raise BlocksimError(f"{path}: array '{info.filename}' holds Python objects")
    nbytes = math.prod(shape) * dtype.itemsize
    if nbytes > info.file_size:
        raise BlocksimError(f"{path}: array '{info.filename}' claims {nbytes} bytes in "
                            f"{info.file_size}: the file is damaged")
