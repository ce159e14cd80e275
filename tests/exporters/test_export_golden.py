"""The real dataset's knowledge, in every export format, is what it was before the
architecture work (commit 36ab152): the same classes, qualities, memberships, holds and
measured values, byte for byte once provenance (which names the software) is left out."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "data" / "golden"))

from export_digests import digests  # noqa: E402

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "golden" / "real_exports.json"


def test_real_exports_equal_the_digests_made_before_the_architecture_work(real_run):
    expected = json.loads(GOLDEN.read_text())
    got = digests(real_run)
    assert sorted(got) == sorted(expected)
    assert [name for name in expected if got[name] != expected[name]] == []
