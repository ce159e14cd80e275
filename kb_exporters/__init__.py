"""Export formats, one module per format behind one interface (:class:`~kb_exporters.base.Exporter`).

:data:`FORMATS` says where each format's exporter lives, so that listing the formats (the
CLI's help) imports none of them: rdflib, the knowledge layer and the store come in only
when a format is used. :func:`exporter_for` builds one exporter; :data:`EXPORTERS` all.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

from rocs.core.errors import RocsError

if TYPE_CHECKING:
    from kb_exporters.base import Exporter, ExportOptions, ExportSource  # noqa: F401

# format name -> (module, factory); a factory is called with the format name
FORMATS: dict[str, tuple[str, str]] = {
    "asp": ("kb_exporters.asp", "AspExporter"),
    "ttl": ("kb_exporters.owl", "rdf_exporter"),
    "nt": ("kb_exporters.owl", "rdf_exporter"),
    "jsonld": ("kb_exporters.owl", "rdf_exporter"),
    "owl": ("kb_exporters.owl", "rdf_exporter"),
    "tuples": ("kb_exporters.tuples", "TuplesExporter"),
    "rocs-json": ("kb_exporters.rocs_json", "RocsJsonExporter"),
    "rocs-csv": ("kb_exporters.rocs_csv", "RocsCsvExporter"),
}

_BASE_NAMES = ("ExportOptions", "ExportSource", "Exporter")


def exporter_for(name: str) -> "Exporter":
    """The exporter of format ``name``; a :class:`RocsError` naming the formats if unknown."""
    where = FORMATS.get(name)
    if where is None:
        raise RocsError(f"unknown export format {name!r}; expected one of {', '.join(sorted(FORMATS))}")
    module, factory = where
    made = getattr(import_module(module), factory)
    return made(name) if factory == "rdf_exporter" else made()


def __getattr__(name: str):
    if name == "EXPORTERS":
        return {fmt: exporter_for(fmt) for fmt in FORMATS}
    if name in _BASE_NAMES:
        return getattr(import_module("kb_exporters.base"), name)
    raise AttributeError(f"module 'kb_exporters' has no attribute {name!r}")


__all__ = ["EXPORTERS", "FORMATS", "ExportOptions", "ExportSource", "Exporter", "exporter_for"]
