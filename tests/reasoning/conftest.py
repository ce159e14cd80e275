"""Fixtures of the reasoning tests."""

from __future__ import annotations

import pytest

from reasoning_kbs import kb_from_instances


@pytest.fixture
def make_kb():
    return kb_from_instances
