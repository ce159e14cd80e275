"""The published RoCS property layout: one CSV per property (see :mod:`rocs.dataset`)."""

from __future__ import annotations

from pathlib import Path

from kb_exporters.base import PROVENANCE_FILE, ExportOptions, ExportSource, write_json
from rocs.dataset import write_rocs_dir


class RocsCsvExporter:
    name = "rocs-csv"
    description = "measured values in the RoCS dataset layout (one CSV per property) into a directory"

    def export(self, source: ExportSource, out: Path, options: ExportOptions) -> dict:
        out = Path(out)
        rows = write_rocs_dir(source.store, out)
        # The layout has no place for provenance; import-rocs reads only the CSV files, so
        # a JSON file beside them keeps the directory importable. Start times are left out
        # so that the same runs give the same bytes.
        runs = [
            {"id": r.id, "kind": r.kind, "config_hash": r.config_hash, "versions": r.versions, "seeds": r.seeds}
            for r in source.store.runs()
            if r.kind != "build-kb"
        ]
        write_json(out / PROVENANCE_FILE, {"runs": runs})
        return {"directory": str(out), "rows": rows, "provenance": str(out / PROVENANCE_FILE)}
