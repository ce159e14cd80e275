"""Conceptual knowledge (paper section 4.4, the ERSATZ figure, panels a and b): class x quality memberships."""

from __future__ import annotations

import numpy as np

from rocs.evaluation.table import Table
from rocs.knowledge import KnowledgeBase
from rocs.properties import FUNCTIONAL, PHYSICAL


def membership_table(kb: KnowledgeBase, kind: str) -> Table | None:
    """Proportions of shape (classes, qualities) for the ``"physical"`` or ``"functional"``
    properties, qualities grouped by property in canonical order; ``None`` when the
    knowledge base has none of that kind."""
    props = PHYSICAL if kind == "physical" else FUNCTIONAL
    labels = [q.label for p in kb.properties if p in props for q in kb.qualities_of(p)]
    if not labels:
        return None
    classes = kb.classes
    values = np.zeros((len(classes), len(labels)))
    col = {q: j for j, q in enumerate(labels)}
    for i, cls in enumerate(classes):
        for label, m in kb.memberships.get(cls, {}).items():
            if label in col:
                values[i, col[label]] = m.proportion
    return Table(f"conceptual_{kind}", f"Class membership of each {kind} quality (proportion of the class's instances holding it)", "class", tuple(classes), tuple(labels), values, digits=2)
