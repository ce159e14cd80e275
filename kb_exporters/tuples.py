"""Fuzzy tuples ``<class, quality, membership>`` as CSV or JSON (by the file's suffix).

The JSON file carries the provenance of the build; a CSV file gets it in
``<stem>.provenance.json`` beside it.
"""

from __future__ import annotations

from pathlib import Path

from kb_exporters.base import ExportOptions, ExportSource, write_json
from rocs.dataset import write_csv
from rocs.core.errors import RocsError


def tuples(kb) -> list[tuple[str, str, float]]:
    """Every stored membership as ``(class, quality, proportion)``, sorted."""
    return [(cls, label, m.proportion) for cls, qs in sorted(kb.memberships.items()) for label, m in sorted(qs.items())]


class TuplesExporter:
    name = "tuples"
    description = "fuzzy tuples <class, quality, membership> as CSV (class,quality,membership) or JSON, by suffix"

    def export(self, source: ExportSource, out: Path, options: ExportOptions) -> dict:
        rows = tuples(source.kb)
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)
        suffix = out.suffix.lower()
        if suffix == ".csv":
            write_csv(out, ["class", "quality", "membership"], ([c, q, repr(m)] for c, q, m in rows))
            # CSV has no place for it, and a comment line would break CSV readers: the
            # provenance goes beside the file.
            sidecar = out.with_name(out.stem + ".provenance.json")
            write_json(sidecar, source.kb.provenance)
            return {"file": str(out), "provenance": str(sidecar), "tuples": len(rows)}
        elif suffix == ".json":
            payload = {"provenance": source.kb.provenance, "tuples": [{"class": c, "quality": q, "membership": m} for c, q, m in rows]}
            write_json(out, payload)
        else:
            raise RocsError(f"{out}: tuples are written as .csv or .json, not {suffix or 'a file without suffix'}")
        return {"file": str(out), "tuples": len(rows)}
