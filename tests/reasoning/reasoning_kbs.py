"""Small knowledge bases built from instances, for the reasoning tests."""

from __future__ import annotations

from rocs.knowledge import KnowledgeBase, Membership, Quality
from rocs.properties import KNOWLEDGE


def kb_from_instances(classes: dict[str, list[dict[str, int]]], k: dict[str, int] | None = None) -> KnowledgeBase:
    """A KB from instances given as ``{class: [{property: quality index}, ...]}``.

    Instances are named ``<class>_<n>`` from 1; memberships are count / class size, as
    conceptualization computes them. ``k`` gives each property's number of qualities
    (default: one more than the largest index used).
    """
    props = [p for p in KNOWLEDGE if any(p in inst for insts in classes.values() for inst in insts)]
    k = dict(k or {})
    for p in props:
        k.setdefault(p, 1 + max(inst[p] for insts in classes.values() for inst in insts if p in inst))
    qualities = {f"{p}_{i}": Quality(f"{p}_{i}", p, i, (float(i),)) for p in props for i in range(k[p])}
    instances, holds, memberships = {}, {}, {}
    for cls, insts in classes.items():
        counts: dict[str, int] = {}
        for n, inst in enumerate(insts, 1):
            name = f"{cls}_{n}"
            instances[name] = cls
            holds[name] = {p: f"{p}_{i}" for p, i in inst.items()}
            for label in holds[name].values():
                counts[label] = counts.get(label, 0) + 1
        memberships[cls] = {label: Membership(cls, label, c / len(insts), c, len(insts)) for label, c in counts.items()}
    return KnowledgeBase(instances, qualities, holds, memberships)
