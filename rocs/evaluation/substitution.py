"""Tool substitution (paper section 4.4, the ERSATZ figure, panels c and d): one scenario per class as the missing
tool, with randomly drawn available classes, answered by the reasoning layer.

The scenarios are drawn here (seeded); the answers come from
:func:`reasoning.substitution.substitute`, the ERSATZ-style clingo program. When the
reasoning layer is not installed the experiment says so: there is no stand-in ranking.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from rocs.config import SubstitutionConfig
from rocs.core.errors import RocsError
from rocs.evaluation.table import Table, TextTable
from rocs.knowledge import KnowledgeBase


@dataclass(frozen=True)
class Scenario:
    """A missing tool (a class) and the classes available instead, sorted by name."""

    missing: str
    available: tuple[str, ...]


@dataclass(frozen=True)
class Outcome:
    """The reasoning layer's answer to one scenario.

    Attributes:
        scenario: the question.
        scores: ``{candidate: score}`` for every available class.
        selected: the substitute, or all tied for first; empty when declined.
        adequate: whether the best candidate reaches the adequacy threshold.
        self_score: the missing tool's score against itself.
        shared: per candidate, the qualities that carried its score, largest first.
    """

    scenario: Scenario
    scores: dict[str, int]
    selected: tuple[str, ...]
    adequate: bool
    self_score: int
    shared: dict[str, tuple[str, ...]]


def scenarios(class_names: list[str], choices: int, seed: int) -> list[Scenario]:
    """One scenario per class, in name order, each with ``choices`` other classes drawn
    without replacement (all others when there are fewer).

    Raises:
        RocsError: with fewer than two classes there is nothing to substitute.
    """
    if len(class_names) < 2:
        raise RocsError(f"substitution needs at least two classes, the knowledge base has {len(class_names)}")
    rng = np.random.default_rng(seed)
    out = []
    for missing in sorted(class_names):
        others = [c for c in sorted(class_names) if c != missing]
        drawn = rng.choice(len(others), size=min(choices, len(others)), replace=False)
        out.append(Scenario(missing, tuple(sorted(others[i] for i in drawn))))
    return out


def reasoner():
    """The reasoning layer's ``substitute`` function.

    Raises:
        RocsError: when the reasoning layer (``reasoning.substitution``) is not available.
    """
    try:
        module = importlib.import_module("reasoning.substitution")
    except ImportError as exc:
        raise RocsError(f"the reasoning layer is not available ({exc}); the substitution experiment needs reasoning.substitution.substitute") from None
    if not hasattr(module, "substitute"):
        raise RocsError("reasoning.substitution has no substitute(); the substitution experiment needs it")
    return module.substitute


def run(kb: KnowledgeBase, scenarios_: list[Scenario], config: SubstitutionConfig) -> list[Outcome]:
    """Answer every scenario with the reasoning layer (no task: the paper's queries name none)."""
    substitute = reasoner()
    out = []
    for sc in scenarios_:
        answer = substitute(kb, sc.missing, list(sc.available), task=None, config=config)
        selected = tuple(answer.ties) if answer.adequate else ()
        out.append(
            Outcome(
                scenario=sc,
                scores={c.candidate: int(c.score) for c in answer.ranking},
                selected=selected,
                adequate=bool(answer.adequate),
                self_score=int(answer.self_score),
                shared={c.candidate: tuple(s.quality for s in c.shared) for c in answer.ranking},
            )
        )
    return out


def score_table(outcomes: list[Outcome], class_names: list[str]) -> Table:
    """Scores of shape (scenarios, classes); NaN where a class was not available."""
    values = np.full((len(outcomes), len(class_names)), np.nan)
    for i, o in enumerate(outcomes):
        for cls, score in o.scores.items():
            values[i, class_names.index(cls)] = score
    return Table("substitution_scores", "Score of each available class for the missing tool (empty: not available)", "missing", tuple(o.scenario.missing for o in outcomes), tuple(class_names), values, digits=0)


def selection_table(outcomes: list[Outcome]) -> TextTable:
    rows = []
    for o in outcomes:
        best = max(o.scores.values())
        chosen = ", ".join(o.selected) if o.selected else "none adequate"
        shared = ", ".join(o.shared.get(o.selected[0], ())[:4]) if o.selected else ""
        rows.append((o.scenario.missing, ", ".join(o.scenario.available), chosen, str(best), str(o.self_score), f"{best / o.self_score:.2f}" if o.self_score else "", shared))
    return TextTable(
        "substitution_selections",
        "Selections: the substitute (ties listed together), its score, the missing tool's self-score and the shared qualities that carried it",
        ("missing", "available", "selected", "best score", "self score", "best / self", "top shared qualities"),
        tuple(rows),
    )
