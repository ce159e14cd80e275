"""Joint frequency distributions of qualities (paper section 3, conceptualization)."""

from __future__ import annotations

import numpy as np

from rocs.core.errors import RocsError
from rocs.knowledge.kb import KnowledgeBase


def class_quality_table(kb: KnowledgeBase, prop: str) -> tuple[list[str], list[str], np.ndarray]:
    """The bivariate joint frequency distribution of class and one property's qualities.

    Returns:
        ``(classes, qualities, counts)`` with ``counts`` of shape (n_classes, n_qualities),
        ``counts[c, q]`` the number of instances of class ``c`` that hold quality ``q``.
    """
    qualities = [q.label for q in kb.qualities_of(prop)]
    if not qualities:
        raise RocsError(f"no qualities for property {prop!r}; properties: {', '.join(kb.properties)}")
    classes = kb.classes
    counts = np.zeros((len(classes), len(qualities)), dtype=int)
    col = {q: j for j, q in enumerate(qualities)}
    row = {c: i for i, c in enumerate(classes)}
    for instance, cls in kb.instances.items():
        label = kb.holds[instance].get(prop)
        if label is not None:
            counts[row[cls], col[label]] += 1
    return classes, qualities, counts


def pair_table(kb: KnowledgeBase, cls: str, prop_a: str, prop_b: str) -> tuple[list[str], list[str], np.ndarray]:
    """Joint counts of two properties' qualities among the instances of one class.

    Returns:
        ``(qualities_a, qualities_b, counts)``, ``counts[i, j]`` the number of instances of
        ``cls`` holding both ``qualities_a[i]`` and ``qualities_b[j]``.
    """
    members = kb.instances_of(cls)
    if not members:
        raise RocsError(f"unknown class {cls!r}; known classes: {', '.join(kb.classes)}")
    qa = [q.label for q in kb.qualities_of(prop_a)]
    qb = [q.label for q in kb.qualities_of(prop_b)]
    for prop, qs in ((prop_a, qa), (prop_b, qb)):
        if not qs:
            raise RocsError(f"no qualities for property {prop!r}; properties: {', '.join(kb.properties)}")
    counts = np.zeros((len(qa), len(qb)), dtype=int)
    for instance in members:
        a, b = kb.holds[instance].get(prop_a), kb.holds[instance].get(prop_b)
        if a is not None and b is not None:
            counts[qa.index(a), qb.index(b)] += 1
    return qa, qb, counts
