"""The published RoCS property layout: one CSV per property (see :mod:`rocs.dataset`)."""

from __future__ import annotations

from pathlib import Path

from kb_exporters.base import ExportOptions, ExportSource
from rocs.dataset import write_rocs_dir


class RocsCsvExporter:
    name = "rocs-csv"
    description = "measured values in the RoCS dataset layout (one CSV per property) into a directory"

    def export(self, source: ExportSource, out: Path, options: ExportOptions) -> dict:
        return {"directory": str(out), "rows": write_rocs_dir(source.store, Path(out))}
