"""The one exporter interface: every format is an :class:`Exporter` selected by name."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Protocol

from rocs.config import ExportConfig
from rocs.knowledge import KnowledgeBase, load_kb
from rocs.store import Store

# Directory exports write their provenance beside the published files, under this name.
PROVENANCE_FILE = "provenance.json"


def write_json(path: Path, payload) -> None:
    """``payload`` as the JSON every exporter writes: sorted keys, so that the same
    knowledge gives the same bytes, and non-ASCII names left readable."""
    path.write_text(json.dumps(payload, indent=1, sort_keys=True, ensure_ascii=False) + "\n", encoding="utf-8")


@dataclass(frozen=True)
class ExportOptions:
    """What goes into an export.

    Attributes:
        instances: include instances and their ``holds`` facts.
        measurements: include measured values (formats that can carry them).
        classes_only: only classes and their memberships (overrides ``instances``).
        base_iri: base IRI of RDF exports.
        fuzzy: RDF exports also carry each membership as a Fuzzy OWL 2 degree.
        align: RDF exports aligned with an upper ontology: ``"none"`` or ``"soma"``
            (:mod:`kb_exporters.soma`).
        offline_imports: with ``align="soma"``, also write SOMA's ontologies and an XML
            catalog beside the export so that its ``owl:imports`` resolve offline.
    """

    instances: bool = True
    measurements: bool = False
    classes_only: bool = False
    base_iri: str = ExportConfig().base_iri
    fuzzy: bool = False
    align: str = "none"
    offline_imports: bool = False

    @property
    def with_instances(self) -> bool:
        return self.instances and not self.classes_only


class ExportSource:
    """What an exporter reads: the store and, loaded on first use unless given, its knowledge base."""

    def __init__(self, store: Store, kb: KnowledgeBase | None = None):
        self.store = store
        if kb is not None:
            # Pre-fills the cached property, so that load_kb never runs.
            self.__dict__["kb"] = kb

    @cached_property
    def kb(self) -> KnowledgeBase:
        return load_kb(self.store)


class Exporter(Protocol):
    """A format. ``export`` writes ``out`` and returns a summary for the CLI's report."""

    name: str
    description: str

    def export(self, source: ExportSource, out: Path, options: ExportOptions) -> dict: ...
