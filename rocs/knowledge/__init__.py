"""Knowledge generation: sub-categorization, attribution, conceptualization.

The names below are loaded on first use: reading a built KB (:func:`load_kb`, what a
substitution or an export needs) must not pay for scikit-learn, which only generation uses.
"""

from importlib import import_module

_WHERE = {
    "attribute": "attribution",
    "Attribution": "attribution",
    "generate_with_fits": "generation",
    "build_kb": "generation",
    "generate": "generation",
    "instance_values": "generation",
    "subcategorizer": "generation",
    "write_kb": "generation",
    "class_quality_table": "joint",
    "pair_table": "joint",
    "KnowledgeBase": "kb",
    "Membership": "kb",
    "Quality": "kb",
    "load_kb": "kb",
    "SubCategorizer": "subcategorization",
}


def __getattr__(name: str):
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'rocs.knowledge' has no attribute {name!r}")
    return getattr(import_module(f"rocs.knowledge.{module}"), name)


__all__ = sorted(_WHERE)
