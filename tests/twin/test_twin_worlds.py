"""The arm simulated at the press only (``arm_at_press_only``): the same observations to
the bit, an arm that answers at the press only."""

from __future__ import annotations

import numpy as np
import pytest

from acquisition.twin.backend import TwinBackend
from acquisition.twin.catalog import load_catalog
from acquisition.twin.variation import variation_for
from rocs.config import load_config
from rocs.core.errors import RocsError
from rocs.repetition import run_repetition
from rocs_testing import CATALOG, DEFAULT_CONFIG


def _repetition(arm_at_press_only: bool, instance: str, cls: str):
    cfg = load_config(DEFAULT_CONFIG)
    catalog = load_catalog(CATALOG)
    twin = TwinBackend(catalog, cfg.acquisition.twin, variation=variation_for(CATALOG, set(catalog.classes)), arm_at_press_only=arm_at_press_only)
    try:
        # Two repetitions: the second restores the worlds the first left.
        return [run_repetition(twin, cfg, instance, cls, rep) for rep in (1, 2)]
    finally:
        twin.close()


@pytest.mark.parametrize("instance, cls", [("book_2", "book"), ("cup_1", "cup")])
def test_a_world_without_the_arm_measures_what_the_world_with_it_does(instance, cls):
    one = _repetition(False, instance, cls)
    two = _repetition(True, instance, cls)
    for a, b in zip(one, two):
        assert [r.values for r in a.records] == [r.values for r in b.records]
        assert [(r.quantity, r.value) for r in a.truth] == [(r.quantity, r.value) for r in b.truth]
        assert all(np.isfinite(r.value) for r in b.truth)


def test_the_arm_answers_at_the_press_only():
    catalog = load_catalog(CATALOG)
    twin = TwinBackend(catalog, load_config(DEFAULT_CONFIG).acquisition.twin, arm_at_press_only=True)
    try:
        twin.place("cup_1", 1, 0, "ramp")
        for ask in (twin.tool_height, twin.joint_state, lambda: twin.move_tool(0.2, 0.1)):
            with pytest.raises(RocsError, match="arm at the press station only"):
                ask()
        twin.place("cup_1", 1, 0, "press")
        assert twin.tool_height() == pytest.approx(twin.rig.params.ready_height, abs=1e-3)
        names, q, effort = twin.joint_state()
        assert len(names) == len(q) == len(effort) == 7
    finally:
        twin.close()
