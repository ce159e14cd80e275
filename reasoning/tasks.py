"""Tasks as requirements: a task of the vocabulary (``tasks:`` in ``config/rocs.yaml``)
compiled against a knowledge base into the facts ``reasoning/tasks.lp`` reads.

A task states hard requirements (a bound on one dimension of a property, in its units:
``capacity >= 200`` ml) and preferences (per-property weights). A requirement is decided on
the KB's own symbols: a quality meets it when its centroid lies within the bounds, a class
when at least the requirement's share of its instances hold such a quality, an observed
instance when the quality it holds does. A requirement on a property the KB has no
qualities for (an absolute extension on a KB built from the published dataset, which has
none) cannot be decided: it is left out of the question and reported as not evaluable,
never counted as met or missed.

The legacy tasks of ``substitution.tasks`` (``serve``, ``carry_liquid``, ...) only weight
functional properties; they compile to a :class:`CompiledTask` without requirements.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from importlib import resources

from kb_exporters.asp import per_mille, string, term
from rocs.config import RequirementConfig, RocsConfig, SubstitutionConfig, TaskSpec
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase
from rocs.properties import KNOWLEDGE


@cache
def tasks_program() -> str:
    """The text of ``reasoning/tasks.lp`` as shipped with the package."""
    return resources.files("reasoning").joinpath("tasks.lp").read_text(encoding="utf-8")


@dataclass(frozen=True)
class Requirement:
    """One hard requirement, decided on the KB's qualities.

    Attributes:
        name: how it reads (``"capacity >= 200 ml"``), also its name in the ASP facts.
        property: the property it bounds.
        share: per mille of a class's instances that must meet it.
        qualities: the labels of the property's qualities whose centroid meets it.
    """

    name: str
    property: str
    share: int
    qualities: tuple[str, ...]


@dataclass(frozen=True)
class CompiledTask:
    """A task compiled against one KB.

    Attributes:
        name: the task's name.
        description: what it is for.
        needs: the functional properties weighted by ``task_weight``.
        prefers: ``{property: weight}`` replacing the default weights.
        requirements: those the KB can decide.
        unevaluable: requirements on properties the KB has no qualities for, as they read.
    """

    name: str
    description: str
    needs: tuple[str, ...]
    prefers: dict[str, int]
    requirements: tuple[Requirement, ...]
    unevaluable: tuple[str, ...]


def meets_bounds(requirement: RequirementConfig, centroid: tuple[float, ...]) -> bool:
    value = centroid[KNOWLEDGE[requirement.property].dimensions.index(requirement.dim)]
    if requirement.at_least is not None and value < requirement.at_least:
        return False
    return requirement.at_most is None or value <= requirement.at_most


def find_task(name: str, tasks: dict[str, TaskSpec], config: SubstitutionConfig) -> TaskSpec:
    """The task called ``name``: from the vocabulary, or a legacy weighting-only task.

    Raises:
        RocsError: no task of that name.
    """
    if name in tasks:
        return tasks[name]
    if name in config.tasks:
        return TaskSpec(needs=list(config.tasks[name].needs))
    known = ", ".join(sorted(set(tasks) | set(config.tasks))) or "none configured"
    raise RocsError(f"task: unknown task {name!r}; configured tasks (tasks, substitution.tasks): {known}")


def compile_task(kb: KnowledgeBase, name: str, spec: TaskSpec) -> CompiledTask:
    """Decide which of the KB's qualities meet each of the task's requirements."""
    present = set(kb.properties)
    requirements, unevaluable = [], []
    for req in spec.requires:
        if req.property not in present:
            unevaluable.append(req.describe())
            continue
        meeting = tuple(q.label for q in kb.qualities_of(req.property) if meets_bounds(req, q.centroid))
        requirements.append(Requirement(req.describe(), req.property, per_mille(req.share), meeting))
    prefers = {p: w for p, w in spec.prefers.items() if p in present}
    return CompiledTask(name, spec.description, tuple(spec.needs), prefers, tuple(requirements), tuple(unevaluable))


def task_facts(task: CompiledTask) -> str:
    """The task's part of the question as ASP facts (``reasoning/tasks.lp``'s input)."""
    k = term(task.name)
    lines = [f"prefer({p},{w})." for p, w in sorted(task.prefers.items())]
    for req in task.requirements:
        r = string(req.name)
        lines.append(f"requirement({k},{r}).")
        lines.append(f"requirement_share({r},{req.share}).")
        lines += [f"quality_meets({r},{term(q)})." for q in req.qualities]
    return "\n".join(lines) + ("\n" if lines else "")


def vocabulary(config: RocsConfig) -> dict[str, TaskSpec]:
    """Every task a question can name: the vocabulary and the legacy weighting-only tasks."""
    out = {name: TaskSpec(needs=list(t.needs)) for name, t in config.substitution.tasks.items()}
    out.update(config.tasks)
    return out


__all__ = ["CompiledTask", "Requirement", "compile_task", "find_task", "meets_bounds", "task_facts", "tasks_program", "vocabulary"]
