"""The published RoCS knowledge layout: ``object_concept_knowledge.json`` and
``object_instance_knowledge.json`` in one directory."""

from __future__ import annotations

from pathlib import Path

from kb_exporters.base import PROVENANCE_FILE, ExportOptions, ExportSource, write_json

CONCEPT_FILE = "object_concept_knowledge.json"
INSTANCE_FILE = "object_instance_knowledge.json"


class RocsJsonExporter:
    name = "rocs-json"
    description = "object_concept_knowledge.json ({class: {quality: proportion}}) and object_instance_knowledge.json into a directory"

    def export(self, source: ExportSource, out: Path, options: ExportOptions) -> dict:
        kb = source.kb
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        # The published files carry no provenance field; it goes beside them.
        write_json(out / CONCEPT_FILE, kb.concept_json())
        written = [CONCEPT_FILE]
        if options.with_instances:
            write_json(out / INSTANCE_FILE, kb.instance_json())
            written.append(INSTANCE_FILE)
        write_json(out / PROVENANCE_FILE, kb.provenance)
        written.append(PROVENANCE_FILE)
        return {"directory": str(out), "files": written, "classes": len(kb.memberships), "instances": len(kb.holds) if options.with_instances else 0}
