"""One compute thread per process for the acquisition loop.

OpenBLAS (numpy's, scipy's and OpenCV's own copies) and OpenCV's thread pool each start a
thread per core. The extractors' parallel sections are too short to gain from them:
measured on this 2-core machine, one (instance, repetition) took the same wall time with
one thread as with two (0.97 s against 1.00 s) but 1.30 CPU-s instead of 0.97, the rest
spent by idle threads spinning. With two workers those spinning threads take the other
worker's core, so the speed-up of 2 workers was 1.39x before this and is near 2x after it
(``benchmarks/bench_twin.py``).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def one_thread() -> Iterator[None]:
    """Limit BLAS, OpenMP and OpenCV to one thread inside the block, then restore them.

    Only libraries already loaded are limited, so the block imports the extractors (and
    with them the OpenBLAS copies of numpy, scipy and OpenCV) first.
    """
    import importlib

    import cv2
    from threadpoolctl import threadpool_limits

    importlib.import_module("rocs.extraction")  # loads numpy's, scipy's and OpenCV's OpenBLAS before the limit is set

    previous = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        with threadpool_limits(limits=1):
            yield
    finally:
        cv2.setNumThreads(previous)
