"""The twin backend shared by the twin tests (one PyBullet client per module)."""

from __future__ import annotations

from pathlib import Path

import pytest

from acquisition.twin.backend import TwinBackend
from acquisition.twin.catalog import load_catalog
from rocs.config import AcquisitionConfig

CATALOG = Path(__file__).resolve().parents[2] / "config" / "catalog" / "household.yaml"


@pytest.fixture(scope="module")
def twin():
    backend = TwinBackend(load_catalog(CATALOG), AcquisitionConfig().twin)
    yield backend
    backend.close()
