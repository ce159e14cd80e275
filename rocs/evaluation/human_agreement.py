"""Substitution against human choices: held-out scenarios (``data/scenarios/``, made from
public annotations, see ``scripts/make_coat_scenarios.py``) answered three ways on a KB.

* ``similarity``: the paper's plain similarity, no task;
* ``task_ten``: the scenario's task, on the KB without the absolute-scale extensions (its
  requirements on them are not evaluable and left out);
* ``task_absolute``: the scenario's task on the whole KB.

A scenario agrees when the answer is one of the classes people chose, or when people chose
nothing and the answer is declined. On a KB built from the published dataset (no absolute
extensions) the last two are the same question, and the report says so.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from pathlib import Path

from rocs.config import RocsConfig, load_yaml
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase
from rocs.properties import KNOWLEDGE

MODES = ("similarity", "task_ten", "task_absolute")
MODE_TITLES = {
    "similarity": "plain similarity (the paper's, no task)",
    "task_ten": "task, without the absolute properties",
    "task_absolute": "task, with the absolute properties",
}
DEFAULT_SCENARIOS = Path("data/scenarios/coat_substitution.yaml")


@dataclass(frozen=True)
class HumanScenario:
    """One held-out question and what people chose.

    Attributes:
        id: its number in the file.
        description: where it comes from (the annotation's task).
        task: the RoCS task it is asked with.
        missing: the missing tool, a class.
        available: the available classes.
        human_choices: the available classes people chose; empty when they chose none.
    """

    id: int
    description: str
    task: str
    missing: str
    available: tuple[str, ...]
    human_choices: tuple[str, ...]


@dataclass(frozen=True)
class Answer:
    """One scenario answered one way.

    Attributes:
        substitute: the chosen class, ``None`` when declined.
        agrees: whether it matches the human choice (a decline matches none chosen).
        explanation: the task's requirements met and missed, and the shared qualities that
            carried the chosen candidate's score.
    """

    substitute: str | None
    agrees: bool
    explanation: str


def load_scenarios(path: Path | str) -> list[HumanScenario]:
    """The scenarios of a file written by ``scripts/make_coat_scenarios.py``.

    Raises:
        RocsError: the file is missing, malformed or has a scenario without its fields.
    """
    path = Path(path)
    data = load_yaml(path)
    if not isinstance(data, dict) or not isinstance(data.get("scenarios"), list):
        raise RocsError(f"{path}: expected a mapping with a list under 'scenarios'")
    out = []
    for n, item in enumerate(data["scenarios"]):
        try:
            out.append(HumanScenario(int(item["id"]), str(item.get("coat_task", "")), str(item["task"]), str(item["missing"]),
                                     tuple(item["available"]), tuple(item["human_choices"])))
        except (KeyError, TypeError, ValueError) as exc:
            raise RocsError(f"{path}: scenario {n}: missing or malformed field ({exc})") from None
    return out


def without_absolute(kb: KnowledgeBase) -> KnowledgeBase:
    """The KB with the absolute-scale extensions' qualities, holds and memberships left out."""
    keep = {label for label, q in kb.qualities.items() if not KNOWLEDGE[q.property].is_absolute}
    return KnowledgeBase(
        instances=dict(kb.instances),
        qualities={label: q for label, q in kb.qualities.items() if label in keep},
        holds={i: {p: q for p, q in held.items() if q in keep} for i, held in kb.holds.items()},
        memberships={c: {label: m for label, m in ms.items() if label in keep} for c, ms in kb.memberships.items()},
        provenance=kb.provenance,
    )


def _explain(result) -> str:
    parts = []
    if result.unevaluable:
        parts.append("not evaluable: " + "; ".join(result.unevaluable))
    excluded = [f"{c.candidate} misses {', '.join(c.misses)}" for c in result.ranking if c.misses]
    if excluded:
        parts.append("excluded: " + "; ".join(excluded))
    if result.substitute is None:
        parts.append(f"declined: {result.declined_reason}")
    else:
        best = next(c for c in result.ranking if c.candidate == result.substitute)
        if best.meets:
            parts.append(f"{best.candidate} meets {', '.join(best.meets)}")
        parts.append(f"carried by {', '.join(f'{s.quality} {s.contribution}' for s in best.shared[:3]) or 'nothing shared'}")
    return "; ".join(parts)


def answer(kb: KnowledgeBase, scenario: HumanScenario, mode: str, config: RocsConfig) -> Answer:
    """Answer one scenario one way (one of :data:`MODES`)."""
    from reasoning.substitution import substitute

    target = without_absolute(kb) if mode == "task_ten" else kb
    task = None if mode == "similarity" else scenario.task
    result = substitute(target, scenario.missing, list(scenario.available), task=task, config=config.substitution, tasks=config.tasks)
    agrees = result.substitute in scenario.human_choices if scenario.human_choices else result.substitute is None
    return Answer(result.substitute, agrees, _explain(result))


def evaluate(kb: KnowledgeBase, scenarios: list[HumanScenario], config: RocsConfig) -> dict:
    """Every scenario answered every way, with the agreement counts.

    Returns:
        ``{"has_absolute", "agreement": {mode: agreeing}, "declines": {mode: declined},
        "expected_declines", "n", "scenarios": [...]}``.
    """
    unknown = sorted({c for s in scenarios for c in (s.missing, *s.available)} - set(kb.memberships))
    if unknown:
        raise RocsError(f"the scenarios name classes this knowledge base does not have: {', '.join(unknown)}; it has {', '.join(kb.classes)}")
    rows = []
    for s in scenarios:
        answers = {mode: answer(kb, s, mode, config) for mode in MODES}
        rows.append({
            "id": s.id, "description": s.description, "task": s.task, "missing": s.missing, "available": list(s.available),
            "human_choices": list(s.human_choices),
            **{mode: {"substitute": a.substitute, "agrees": a.agrees, "explanation": a.explanation} for mode, a in answers.items()},
        })
    return {
        "has_absolute": any(KNOWLEDGE[p].is_absolute for p in kb.properties),
        "n": len(rows),
        "agreement": {mode: sum(r[mode]["agrees"] for r in rows) for mode in MODES},
        "declines": {mode: sum(r[mode]["substitute"] is None for r in rows) for mode in MODES},
        "expected_declines": sum(not r["human_choices"] for r in rows),
        "scenarios": rows,
    }


def markdown(results: dict[str, dict], source: str) -> str:
    """The report: per KB, the agreement of each way, then every scenario's answers."""
    lines = ["# Substitution against human choices", "", f"Scenarios: `{source}` (how they were made: `scripts/make_coat_scenarios.py`).", ""]
    for name, res in results.items():
        lines += [f"## {name}", ""]
        if not res["has_absolute"]:
            lines += ["This KB has no absolute-scale properties (the published RoCS dataset has none): the task's requirements on them are "
                      "not evaluable, so the task with and without them asks the same question.", ""]
        lines += ["| way | agrees with people | declined (people chose nothing) |", "|---|---:|---:|"]
        for mode in MODES:
            lines.append(f"| {MODE_TITLES[mode]} | {res['agreement'][mode]} of {res['n']} | {res['declines'][mode]} ({res['expected_declines']}) |")
        lines += ["", "| # | task | missing | available | people chose | " + " | ".join(MODES) + " |", "|---|---|---|---|---|" + "---|" * len(MODES)]
        for r in res["scenarios"]:
            cells = [f"{r[m]['substitute'] or 'declined'} {'✓' if r[m]['agrees'] else '✗'}" for m in MODES]
            lines.append(f"| {r['id']} | {r['task']} | {r['missing']} | {', '.join(r['available'])} | {', '.join(r['human_choices']) or 'none'} | " + " | ".join(cells) + " |")
        lines += ["", "Why (task with the absolute properties):", ""]
        lines += [f"- {r['id']} ({r['description']}): {r['task_absolute']['explanation']}" for r in res["scenarios"]]
        lines.append("")
    return "\n".join(lines)


def write_report(results: dict[str, dict], out_dir: Path | str, source: str) -> dict:
    """Write ``agreement.md``, ``agreement.csv`` and ``agreement.json``; return the summary."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "agreement.md").write_text(markdown(results, source), encoding="utf-8")
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["kb", "id", "task", "missing", "available", "human_choices", *(f"{m}_{k}" for m in MODES for k in ("substitute", "agrees"))])
    for name, res in results.items():
        for r in res["scenarios"]:
            writer.writerow([name, r["id"], r["task"], r["missing"], " ".join(r["available"]), " ".join(r["human_choices"]),
                             *(v for m in MODES for v in (r[m]["substitute"] or "", int(r[m]["agrees"])))])
    (out / "agreement.csv").write_text(buffer.getvalue(), encoding="utf-8")
    (out / "agreement.json").write_text(json.dumps(results, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return {name: {k: res[k] for k in ("n", "agreement", "declines", "expected_declines", "has_absolute")} for name, res in results.items()}


__all__ = ["DEFAULT_SCENARIOS", "MODES", "HumanScenario", "evaluate", "load_scenarios", "markdown", "without_absolute", "write_report"]
