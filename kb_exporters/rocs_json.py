"""The published RoCS knowledge layout: ``object_concept_knowledge.json`` and
``object_instance_knowledge.json`` in one directory."""

from __future__ import annotations

import json
from pathlib import Path

from kb_exporters.base import ExportOptions, ExportSource

CONCEPT_FILE = "object_concept_knowledge.json"
INSTANCE_FILE = "object_instance_knowledge.json"
PROVENANCE_FILE = "provenance.json"


def _write(path: Path, payload: dict) -> None:
    path.write_text(json.dumps(payload, indent=1, sort_keys=True, ensure_ascii=False) + "\n", encoding="utf-8")


class RocsJsonExporter:
    name = "rocs-json"
    description = "object_concept_knowledge.json ({class: {quality: proportion}}) and object_instance_knowledge.json into a directory"

    def export(self, source: ExportSource, out: Path, options: ExportOptions) -> dict:
        kb = source.kb
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        # The published files carry no provenance field; it goes beside them.
        _write(out / CONCEPT_FILE, kb.concept_json())
        written = [CONCEPT_FILE]
        if options.with_instances:
            _write(out / INSTANCE_FILE, kb.instance_json())
            written.append(INSTANCE_FILE)
        _write(out / PROVENANCE_FILE, kb.provenance)
        written.append(PROVENANCE_FILE)
        return {"directory": str(out), "files": written, "classes": len(kb.memberships), "instances": len(kb.holds) if options.with_instances else 0}
