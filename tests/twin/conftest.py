"""The twin backend shared by the twin tests (one PyBullet client per module)."""

from __future__ import annotations

import pytest

from acquisition.twin.backend import TwinBackend
from acquisition.twin.catalog import load_catalog
from rocs.config import AcquisitionConfig
from rocs_testing import CATALOG


@pytest.fixture(scope="module")
def twin():
    backend = TwinBackend(load_catalog(CATALOG), AcquisitionConfig().twin)
    yield backend
    backend.close()
