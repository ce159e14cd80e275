"""``python -m acquisition.twin.calibrate``: fit the twin's repetition-to-repetition
variation to the real robot's Table 2 (``--compare RUN``: a twin run against the real one).

The tool lives beside the twin, where its name says, but it runs the whole acquisition
and extraction pipeline and the evaluation's stability table, which sit above the twin:
its implementation is :mod:`rocs.twin_calibration` (the one import from this package
upwards, allowed by name in ``.importlinter``).
"""

from __future__ import annotations

import sys

from rocs.twin_calibration import main

if __name__ == "__main__":
    sys.exit(main())
