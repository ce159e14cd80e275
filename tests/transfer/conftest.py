"""Small robots for the transfer tests: a synthetic run A and toy monotone distortions of it."""

from __future__ import annotations

import math

import pytest

from rocs.dataset import import_rocs
from rocs.knowledge import build_kb
from rocs.store import Store
from rocs.synthetic import generate_rocs_dataset

from transfer_toy import distorted_copy

CLASSES = ["cup", "plate", "sponge", "tray"]

# Monotone, strongly non-linear: a saturating press, a square-root scale, a shrunk and
# shifted extent, a convex ramp. Nearest-centroid attribution of the raw values is wrong
# for many objects; a monotone map can undo all of them.
DISTORTION = {
    ("rigidity", "rigidity"): lambda v: 1 - (1 - v) ** 3,
    ("heaviness", "weight"): lambda v: math.sqrt(v),
    ("size", "width"): lambda v: 0.6 * v + 0.3,
    ("roughness", "roughness"): lambda v: v ** 2,
    ("flatness", "flatness"): lambda v: 0.5 * v,
}


def _built(run_dir, config):
    # Ten restarts find these small, well-separated partitions; the default hundred only cost time.
    knowledge = config.knowledge.model_copy(update={"n_init": 10})
    with Store(run_dir) as store:
        build_kb(store, knowledge, config_json=config.model_dump(mode="json"), config_hash=config.digest())
    return run_dir


@pytest.fixture(scope="session")
def robot_a(tmp_path_factory, rocs_config):
    """A synthetic run: 4 classes x 6 instances x 2 repetitions, with a KB."""
    root = tmp_path_factory.mktemp("robot_a")
    data = generate_rocs_dataset(root / "data", CLASSES, 6, 2, seed=3)
    with Store(root / "run", create=True) as store:
        import_rocs(data, store, config_json={}, config_hash="synthetic")
    return _built(root / "run", rocs_config)


@pytest.fixture(scope="session")
def robot_b(tmp_path_factory, robot_a, rocs_config):
    """Robot A's measurements through :data:`DISTORTION`, with a KB of its own."""
    return _built(distorted_copy(robot_a, tmp_path_factory.mktemp("robot_b") / "run", DISTORTION), rocs_config)


@pytest.fixture(scope="session")
def robot_b_without_trays(tmp_path_factory, robot_a, rocs_config):
    """Like robot B, but it never measured a tray."""
    drop = {f"tray_{n}" for n in range(1, 7)}
    return _built(distorted_copy(robot_a, tmp_path_factory.mktemp("robot_b_nt") / "run", DISTORTION, drop=drop), rocs_config)
