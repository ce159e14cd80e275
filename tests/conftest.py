"""Fixtures shared across the test suite."""

from __future__ import annotations

from pathlib import Path

import pytest

from rocs.config import load_config
from rocs.dataset import import_rocs
from rocs.knowledge import build_kb
from rocs.store import Store

from rocs_testing import DEFAULT_CONFIG, REAL_DATASET


@pytest.fixture(scope="session")
def rocs_config():
    return load_config(DEFAULT_CONFIG)


@pytest.fixture(scope="session")
def real_run(tmp_path_factory, rocs_config) -> Path:
    """A run directory holding the real RoCS dataset and a KB built with the defaults.

    Session-scoped because importing and clustering the real data is the slowest common
    set-up; tests must not modify it (copy it first if they need to).
    """
    run_dir = tmp_path_factory.mktemp("real_run")
    with Store(run_dir, create=True) as store:
        import_rocs(REAL_DATASET, store, config_json=rocs_config.model_dump(mode="json"), config_hash=rocs_config.digest())
        build_kb(store, rocs_config.knowledge, config_json=rocs_config.model_dump(mode="json"), config_hash=rocs_config.digest())
    return run_dir
