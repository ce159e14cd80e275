"""Keep the C allocator from handing the acquisition loop's big arrays back to the kernel.

A repetition allocates and frees a few hundred arrays of 0.2-7 MB (640x480 images and
clouds, their noise and temporaries). glibc's malloc gives every allocation above its mmap
threshold its own mapping, and shrinks the heap whenever more than its trim threshold is
free at the top, so each such array came back as fresh pages the kernel had to fault in
and zero: 10^4 page faults per repetition, a tenth of a repetition's CPU, most of it
system time (measured: 11 classes x 2 instances x 2 repetitions took 28.4 s user + 3.0 s
system with glibc's defaults, 27.9 + 0.4 with the settings below). Arrays up to
:data:`MMAP_THRESHOLD` now come from the heap, and up to :data:`TRIM_THRESHOLD` of freed
heap stays mapped for the next repetition. No number changes: only where memory comes from.
"""

from __future__ import annotations

import ctypes
import ctypes.util

# glibc's mallopt parameters (malloc.h).
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
MMAP_THRESHOLD = 32 * 2**20  # bytes: glibc's largest (HEAP_MAX_SIZE / 2 on 64-bit)
TRIM_THRESHOLD = 256 * 2**20  # bytes of free heap kept mapped


def keep_freed_memory() -> bool:
    """Set glibc's mmap and trim thresholds for this process (see the module docstring).

    Returns:
        True when both were set; False on a C library without ``mallopt`` (musl, macOS),
        where the allocator is left as it is.
    """
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None)
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    # mallopt returns 1 on success; the mmap threshold first, since setting either one
    # stops glibc from adjusting the other by itself.
    return mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD) == 1 and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD) == 1
