"""The published flatness values are counted over both cameras' views (rocs.properties.flatness).

A box l deep along the side camera's axis, w wide and h high shows the top camera its top
and the side camera (21 deg above the table) its top foreshortened and its front face:
``fl = l / (l + 0.684 h)``. The real robot's instance means follow that with no parameter
fitted; from the top camera alone every one of them would be 1.
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np

from acquisition.twin.rig import SIDE_CAMERA_EYE, SIDE_CAMERA_TARGET
from rocs.dataset import read_rocs_dir
from rocs_testing import REAL_DATASET

FLAT_TOPPED = ("book", "metal_box", "paper_box", "plastic_box", "sponge", "tray")
# The twin's side camera, placed as the paper's set-up places it.
_VIEW = np.subtract(SIDE_CAMERA_TARGET, SIDE_CAMERA_EYE)
SIDE_ELEVATION = math.atan2(-_VIEW[2], math.hypot(_VIEW[0], _VIEW[1]))


def _instance_means():
    """``(flatness, size length, size height)`` per instance, means over its repetitions."""
    by_instance = defaultdict(list)
    for record in read_rocs_dir(REAL_DATASET).records:
        if record.instance.rsplit("_", 1)[0] in FLAT_TOPPED and ("flatness", "flatness") in record.values:
            v = record.values
            by_instance[record.instance].append((v[("flatness", "flatness")][0], v[("size", "length")][0], v[("size", "height")][0]))
    rows = []
    for reps in by_instance.values():
        reps = np.array(reps)
        # A rejected plane reads 0 (the sanitizing rule); the level is that of the accepted ones.
        rows.append((reps[reps[:, 0] > 0, 0].mean(), reps[:, 1].mean(), reps[:, 2].mean()))
    return np.array(rows)


def test_two_view_counting_predicts_the_real_flatness():
    means = _instance_means()
    assert len(means) == 60
    flat, length, height = means.T
    c = math.cos(SIDE_ELEVATION) / (1 + math.sin(SIDE_ELEVATION))
    assert abs(c - 0.684) < 0.001
    predicted = length / (length + c * height)
    assert np.corrcoef(predicted, flat)[0, 1] > 0.95
    assert np.mean(np.abs(predicted - flat)) < 0.07
    # The top view alone (every top is the whole object) is far off.
    assert np.mean(np.abs(1.0 - flat)) > 0.2
