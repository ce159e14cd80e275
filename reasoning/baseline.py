"""The substitution formula in plain NumPy: the cross-check of ``ersatz.lp`` and the
baseline its latency is measured against.

Same integers as the clingo program: memberships in per mille as the ASP exporter rounds
them, integer weights, and the adequacy test ``1000 * best >= adequacy_per_mille * self``;
a task's requirements as ``reasoning/tasks.lp`` decides them (a class meets one when the
per mille memberships of the qualities meeting it add up to its share).
"""

from __future__ import annotations

import numpy as np

from kb_exporters.asp import per_mille
from rocs.config import SubstitutionConfig, TaskSpec
from rocs.knowledge import KnowledgeBase

from reasoning.substitution import CLASS, Request, SharedQuality, Substitution, assemble, make_request


def membership_vector(kb: KnowledgeBase, name: str, kind: str, labels: list[str]) -> np.ndarray:
    """Per mille memberships of one class or instance over ``labels``, shape (n_qualities,)."""
    if kind == CLASS:
        ms = kb.memberships[name]
        return np.array([per_mille(ms[q].proportion) if q in ms else 0 for q in labels], dtype=np.int64)
    held = set(kb.holds[name].values())
    return np.array([1000 if q in held else 0 for q in labels], dtype=np.int64)


def scores(kb: KnowledgeBase, request: Request) -> tuple[np.ndarray, np.ndarray, int, list[str]]:
    """Weighted overlaps of every candidate with the missing tool.

    Returns:
        ``(weighted, scores, self_score, labels)``: ``weighted`` of shape
        (n_candidates, n_qualities) holds ``weight * min(m_missing, m_candidate)``;
        ``scores`` of shape (n_candidates,) its row sums; ``labels`` the quality order.
    """
    labels = [q.label for p in kb.properties for q in kb.qualities_of(p)]
    weights = np.array([request.weight_of(kb.qualities[q].property) for q in labels], dtype=np.int64)
    target = membership_vector(kb, request.missing, CLASS, labels)
    cands = np.stack([membership_vector(kb, name, kind, labels) for name, kind in request.candidates])
    weighted = np.minimum(cands, target) * weights
    return weighted, weighted.sum(axis=1), int((target * weights).sum()), labels


def requirement_checks(kb: KnowledgeBase, request: Request, labels: list[str]) -> tuple[dict[str, list[str]], dict[str, list[str]]]:
    """``({candidate: requirements met}, {candidate: requirements missed})``."""
    meets: dict[str, list[str]] = {}
    misses: dict[str, list[str]] = {}
    for name, kind in request.candidates:
        vector = membership_vector(kb, name, kind, labels)
        for req in request.requirements:
            meeting = np.array([q in req.qualities for q in labels])
            met = int(vector[meeting].sum()) >= (req.share if kind == CLASS else 1)
            (meets if met else misses).setdefault(name, []).append(req.name)
    return meets, misses


def substitute(kb: KnowledgeBase, missing: str, available, task: str | None = None, config: SubstitutionConfig | None = None,
               tasks: dict[str, TaskSpec] | None = None) -> Substitution:
    """:func:`reasoning.substitution.substitute` computed with NumPy instead of clingo."""
    request = make_request(kb, missing, available, task, config, tasks)
    weighted, totals, self_score, labels = scores(kb, request)
    props = [kb.qualities[q].property for q in labels]
    overlap = weighted // np.maximum(np.array([request.weight_of(p) for p in props], dtype=np.int64), 1)
    names = [name for name, _ in request.candidates]
    per_candidate = {name: int(totals[i]) for i, name in enumerate(names)}
    indicator = np.array([[q == p for p in kb.properties] for q in props], dtype=np.int64)
    by_property = weighted @ indicator
    contributions = {name: {p: int(by_property[i, k]) for k, p in enumerate(kb.properties)} for i, name in enumerate(names)}
    shared = {
        name: [SharedQuality(labels[j], props[j], int(overlap[i, j]), int(weighted[i, j])) for j in np.flatnonzero(weighted[i] > 0)]
        for i, name in enumerate(names)
    }
    meets, misses = requirement_checks(kb, request, labels)
    eligible = [name for name in names if name not in misses]
    if not eligible:
        return assemble(request, kb, per_candidate, contributions, shared, [], False, self_score, meets, misses)
    best = max(per_candidate[name] for name in eligible)
    ties = [name for name in eligible if per_candidate[name] == best]
    adequate = bool(request.requirements) or 1000 * best >= request.adequacy_per_mille * self_score
    return assemble(request, kb, per_candidate, contributions, shared, ties, adequate, self_score, meets, misses)
