"""Paths shared by tests (imported by name: pytest puts tests/ on sys.path via the root
conftest; conftest modules themselves must not be imported, their names collide)."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REAL_DATASET = ROOT / "data" / "rocs-dataset"
DEFAULT_CONFIG = ROOT / "config" / "rocs.yaml"
CATALOG = ROOT / "config" / "catalog" / "household.yaml"
