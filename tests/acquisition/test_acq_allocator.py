"""rocs.allocator: with the worker's malloc settings, freeing and allocating a repetition's
big arrays again no longer faults in fresh pages (counted by the kernel, not timed)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

LOOP = """
import resource, sys
import numpy as np
if sys.argv[1] == "keep":
    from rocs.allocator import keep_freed_memory
    assert keep_freed_memory()
np.ones(921_600)  # warm up: the first array's pages are fresh either way
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(40):
    # Three 7.4 MB arrays (a top cloud's size) at once, as a repetition holds several:
    # by default their 22 MB, freed, are more than glibc keeps at the heap's top.
    arrays = [np.ones((480, 640, 3)) for _ in range(3)]
    del arrays
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


def _faults(mode: str) -> int:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", LOOP, mode], capture_output=True, text=True, env=env, timeout=120, check=True)
    return int(out.stdout.strip())


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_big_arrays_reuse_freed_memory_instead_of_faulting_in_fresh_pages():
    pages = 480 * 640 * 3 * 8 // 4096
    assert _faults("default") > 20 * pages  # fresh pages in most rounds
    assert _faults("keep") < 4 * pages  # the first round's only
