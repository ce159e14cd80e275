"""Knowledge generation: sub-categorization, attribution, conceptualization."""

from rocs.knowledge.generation import build_kb, generate, instance_values
from rocs.knowledge.joint import class_quality_table, pair_table
from rocs.knowledge.kb import KnowledgeBase, Membership, Quality, load_kb
from rocs.knowledge.subcategorization import SubCategorizer

__all__ = [
    "KnowledgeBase",
    "Membership",
    "Quality",
    "SubCategorizer",
    "build_kb",
    "class_quality_table",
    "generate",
    "instance_values",
    "load_kb",
    "pair_table",
]
