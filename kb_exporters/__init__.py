"""Exporters: one module per format behind one interface (:mod:`kb_exporters.base`)."""

from kb_exporters.asp import AspExporter
from kb_exporters.base import ExportOptions, Exporter, ExportSource
from kb_exporters.owl import rdf_exporters
from kb_exporters.rocs_csv import RocsCsvExporter
from kb_exporters.rocs_json import RocsJsonExporter
from kb_exporters.tuples import TuplesExporter

EXPORTERS: dict[str, Exporter] = {e.name: e for e in (AspExporter(), *rdf_exporters(), TuplesExporter(), RocsJsonExporter(), RocsCsvExporter())}

__all__ = ["EXPORTERS", "ExportOptions", "ExportSource", "Exporter"]
