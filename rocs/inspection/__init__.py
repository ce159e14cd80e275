"""Looking at what the extractors saw: segmented point clouds of kept raw observations as
PLY files (``rocs inspect``). See :mod:`rocs.inspection.visual` for the files."""

from rocs.inspection.ply import write_ply
from rocs.inspection.visual import inspect_instance, segment_visual

__all__ = ["inspect_instance", "segment_visual", "write_ply"]
