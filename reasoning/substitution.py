"""ERSATZ-style substitution: which available object stands in for a missing tool.

The ranking comes from clingo (``ersatz.lp``); :mod:`reasoning.baseline` computes the same
formula with NumPy as a cross-check and benchmark baseline. Both take a validated
:class:`Request` and produce the same :class:`Substitution`.

The score of a candidate ``X`` for the missing tool ``T`` is::

    score(X) = sum over properties P of weight(P) * sum over qualities Q of P of
               min(m_T(Q), m_X(Q))

with memberships in per mille (a class's proportions; an observed instance has 1000 for
each quality it holds). ``weight(P)`` is ``physical_weight`` for a physical property,
``functional_weight`` for a functional one and ``task_weight`` for a functional property
the task needs; a task's ``prefers`` replace these for the properties it names, and an
absolute-scale extension weighs 0 unless a task prefers it (plain similarity is the
paper's, over the ten). A task's hard requirements (:mod:`reasoning.tasks`,
``tasks.lp``) exclude the candidates that miss one, and the question is declined when
every candidate is excluded; meeting them all is then what makes a candidate adequate.
Without requirements, the best candidate is declined when its score is below
``adequacy`` times the missing tool's score against itself.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from functools import cache
from importlib import resources

import clingo

from kb_exporters.asp import _CLINGO_INT_MAX, facts, per_mille, symbol_name, term
from rocs.config import SubstitutionConfig, TaskSpec
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase
from rocs.properties import KNOWLEDGE

from reasoning.solving import Solver
from reasoning.tasks import CompiledTask, compile_task, find_task, task_facts, tasks_program

CLASS = "class"
INSTANCE = "instance"


@cache
def ersatz_program() -> str:
    """The text of ``reasoning/ersatz.lp`` as shipped with the package."""
    return resources.files("reasoning").joinpath("ersatz.lp").read_text(encoding="utf-8")


@dataclass(frozen=True)
class Request:
    """A validated substitution question.

    Attributes:
        missing: the missing tool, a class of the KB.
        candidates: ``(name, kind)`` of each available object, ``kind`` being
            ``"class"`` or ``"instance"``, in the order given.
        task: the task, or ``None``.
        needs: the functional properties the task needs (empty without a task).
        weights: ``{"physical": w, "functional": w, "task": w}``, integers.
        adequacy: the configured fraction of the self-similarity a substitute must reach.
        compiled: the task compiled against the KB (requirements, preferences), or ``None``.
    """

    missing: str
    candidates: tuple[tuple[str, str], ...]
    task: str | None
    needs: tuple[str, ...]
    weights: dict[str, int]
    adequacy: float
    compiled: CompiledTask | None = None

    @property
    def adequacy_per_mille(self) -> int:
        # clingo has no floats: the fraction is compared in per mille on both sides.
        return per_mille(self.adequacy)

    @property
    def prefers(self) -> dict[str, int]:
        return self.compiled.prefers if self.compiled is not None else {}

    @property
    def requirements(self):
        return self.compiled.requirements if self.compiled is not None else ()

    def weight_of(self, prop: str) -> int:
        if prop in self.prefers:
            return self.prefers[prop]
        definition = KNOWLEDGE[prop]
        if definition.is_absolute:
            return 0
        if definition.is_physical:
            return self.weights["physical"]
        return self.weights["task"] if prop in self.needs else self.weights["functional"]


@dataclass(frozen=True)
class SharedQuality:
    """A quality the candidate shares with the missing tool.

    Attributes:
        quality: its label.
        property: the property it is a quality of.
        overlap: ``min(m_missing, m_candidate)``, per mille.
        contribution: ``overlap * weight(property)``, its part of the score.
    """

    quality: str
    property: str
    overlap: int
    contribution: int


@dataclass(frozen=True)
class RankedCandidate:
    """One candidate's score and its explanation.

    Attributes:
        candidate: the class or instance name.
        kind: ``"class"`` or ``"instance"``.
        score: the weighted overlap with the missing tool.
        contributions: ``{property: weighted overlap}`` for every property of the KB.
        shared: the shared qualities, largest contribution first.
        meets: the task's requirements it meets, as they read.
        misses: the task's requirements it misses; a candidate missing one is not chosen.
    """

    candidate: str
    kind: str
    score: int
    contributions: dict[str, int]
    shared: tuple[SharedQuality, ...]
    meets: tuple[str, ...] = ()
    misses: tuple[str, ...] = ()

    @property
    def eligible(self) -> bool:
        return not self.misses


@dataclass(frozen=True)
class Substitution:
    """The answer to a substitution question.

    Attributes:
        missing: the missing tool.
        task: the task, or ``None``.
        substitute: the chosen candidate, ``None`` when none is adequate. With a tie it is
            the first of ``ties`` in name order, and ``ties`` says that it is one of several.
        adequate: whether the best eligible candidate reaches the adequacy threshold.
        ties: the eligible candidates with the best score (one when there is no tie, none
            when every candidate misses a requirement).
        ranking: the eligible candidates, best first, equal scores in name order; then
            those that miss a requirement, in the same order.
        self_score: the missing tool's score against itself.
        adequacy: the fraction of ``self_score`` a substitute must reach.
        requirements: the task's requirements the KB decided, as they read.
        unevaluable: the task's requirements on properties the KB has no qualities for.
        declined_reason: why no substitute was chosen; empty when one was.
    """

    missing: str
    task: str | None
    substitute: str | None
    adequate: bool
    ties: tuple[str, ...]
    ranking: tuple[RankedCandidate, ...]
    self_score: int
    adequacy: float
    requirements: tuple[str, ...] = ()
    unevaluable: tuple[str, ...] = ()
    declined_reason: str = ""

    @property
    def best_score(self) -> int:
        return self.ranking[0].score

    def to_json(self) -> dict:
        return {
            "missing": self.missing,
            "task": self.task,
            "substitute": self.substitute,
            "adequate": self.adequate,
            "ties": list(self.ties),
            "best_score": self.best_score,
            "self_score": self.self_score,
            "adequacy": self.adequacy,
            "requirements": list(self.requirements),
            "unevaluable": list(self.unevaluable),
            "declined_reason": self.declined_reason,
            "ranking": [
                {
                    "candidate": c.candidate,
                    "score": c.score,
                    "contributions": dict(c.contributions),
                    "shared": [{"quality": s.quality, "property": s.property, "overlap": s.overlap, "contribution": s.contribution} for s in c.shared],
                    "eligible": c.eligible,
                    "meets": list(c.meets),
                    "misses": list(c.misses),
                }
                for c in self.ranking
            ],
        }


def kind_of(kb: KnowledgeBase, name: str, what: str) -> str:
    """Whether ``name`` is a class or an instance of ``kb``; ``what`` names the argument
    in the error."""
    is_class = name in kb.memberships
    is_instance = name in kb.holds
    if is_class and is_instance:
        raise RocsError(f"{what}: {name!r} is both a class and an instance in this knowledge base; it cannot be told apart")
    if is_class:
        return CLASS
    if is_instance:
        return INSTANCE
    examples = sorted(kb.holds)[:3]
    instances = f"the name of an observed instance (such as {', '.join(examples)})" if examples else "an observed instance (this KB has none)"
    raise RocsError(f"{what}: unknown object {name!r}; expected a class ({', '.join(kb.classes)}) or {instances}")


def make_request(kb: KnowledgeBase, missing: str, available, task: str | None = None, config: SubstitutionConfig | None = None,
                 tasks: dict[str, TaskSpec] | None = None, *, candidates_required: bool = True) -> Request:
    """Validate a substitution question against the knowledge base and the configuration.

    ``task`` is looked up in ``tasks`` (the vocabulary, ``RocsConfig.tasks``) and then in
    ``config.tasks`` (the weighting-only tasks). ``candidates_required=False`` accepts no
    candidates: the question's setting alone, as :mod:`reasoning.prepared` grounds it.

    Raises:
        RocsError: unknown missing tool, candidate or task; an empty candidate list; the
            missing tool (or one of its instances) among the candidates; a candidate listed
            twice; weights too large for clingo's integers.
    """
    config = config or SubstitutionConfig()
    if kind_of(kb, missing, "missing tool") != CLASS:
        raise RocsError(f"missing tool: {missing!r} is an instance (of class {kb.instances.get(missing)!r}); the missing tool must be a class")
    if isinstance(available, str):
        # list("plate") would be five one-letter candidates
        raise RocsError(f"available: expected a list of names, got the string {available!r}")
    names = list(available)
    if not names and candidates_required:
        raise RocsError("available: the candidate list is empty; name at least one available class or instance")
    candidates = []
    seen = set()
    for name in names:
        if name in seen:
            raise RocsError(f"available: {name!r} is listed twice")
        seen.add(name)
        kind = kind_of(kb, name, "available")
        if name == missing:
            raise RocsError(f"available: the missing tool {missing!r} is among the available objects")
        if kind == INSTANCE and kb.instances.get(name) == missing:
            raise RocsError(f"available: {name!r} is an instance of the missing tool {missing!r}, so the tool is not missing")
        candidates.append((name, kind))
    needs: tuple[str, ...] = ()
    compiled = None
    if task is not None:
        spec = find_task(task, tasks or {}, config)
        needs = tuple(spec.needs)
        compiled = compile_task(kb, task, spec)
    request = Request(
        missing=missing,
        candidates=tuple(candidates),
        task=task,
        needs=needs,
        weights={"physical": config.physical_weight, "functional": config.functional_weight, "task": config.task_weight},
        adequacy=config.adequacy,
        compiled=compiled,
    )
    qualities_per_property = Counter(q.property for q in kb.qualities.values())
    bound = 1000 * sum(request.weight_of(p) * (1000 + n) for p, n in qualities_per_property.items())
    if bound > _CLINGO_INT_MAX:
        raise RocsError(
            "substitution weights (physical_weight, functional_weight, task_weight) are too large: "
            f"scores could exceed clingo's 32-bit integers; keep their sum over the {len(kb.properties)} properties below about 2000"
        )
    return request


def request_facts(request: Request) -> str:
    """The query part of ``ersatz.lp``'s input as ASP facts."""
    lines = [f"missing({term(request.missing)})."]
    lines += [f"available({term(name)})." for name, _ in request.candidates]
    return "\n".join(lines) + "\n" + setting_facts(request)


def setting_facts(request: Request) -> str:
    """The facts of a question that hold for every question with its task: the task, its
    needs, preferences and requirements, the weights and the adequacy."""
    lines = []
    if request.task is not None:
        lines.append(f"task({term(request.task)}).")
        lines += [f"needs({term(request.task)},{p})." for p in request.needs]
    lines += [f"weight({kind},{w})." for kind, w in request.weights.items()]
    lines.append(f"adequacy({request.adequacy_per_mille}).")
    text = "\n".join(lines) + "\n"
    return text + task_facts(request.compiled) if request.compiled is not None else text


def relevant_kb(kb: KnowledgeBase, request: Request) -> KnowledgeBase:
    """The part of ``kb`` the question reads: all qualities, the classes and instances in it.

    ``ersatz.lp`` only reads the memberships and holds of the missing tool and the
    candidates, so leaving the rest out changes no answer and keeps a question on a large
    KB as fast as on a small one.
    """
    classes = {request.missing} | {n for n, k in request.candidates if k == CLASS}
    instances = {n for n, k in request.candidates if k == INSTANCE}
    return KnowledgeBase(
        instances={i: kb.instances[i] for i in sorted(instances)},
        qualities=kb.qualities,
        holds={i: kb.holds[i] for i in sorted(instances)},
        memberships={c: kb.memberships[c] for c in sorted(classes)},
        provenance=kb.provenance,
    )


def substitute(kb: KnowledgeBase, missing: str, available, task: str | None = None, config: SubstitutionConfig | None = None,
               tasks: dict[str, TaskSpec] | None = None) -> Substitution:
    """Rank the available objects as substitutes for the missing tool, with clingo.

    Args:
        kb: the knowledge base.
        missing: the missing tool, a class.
        available: names of available classes or observed instances.
        task: a task of ``tasks`` or of ``config.tasks``, or ``None``.
        config: weights, adequacy and weighting-only tasks; the defaults of
            :class:`SubstitutionConfig` when ``None``.
        tasks: the task vocabulary (``RocsConfig.tasks``): requirements and preferences.

    Returns:
        The chosen substitute (or none), ties, and the ranking with explanations: per
        candidate the shared qualities that carried its score and the task's requirements
        it meets and misses.
    """
    request = make_request(kb, missing, available, task, config, tasks)
    return solve(facts(relevant_kb(kb, request)), request, kb)


def solve(kb_facts: str, request: Request, kb: KnowledgeBase) -> Substitution:
    """Run ``ersatz.lp`` on KB facts (all of a KB or a part holding the question's objects)."""
    solver = Solver(["0", "--opt-mode=optN"])
    solver.add(ersatz_program(), "reasoning/ersatz.lp")
    if request.requirements:
        solver.add(tasks_program(), "reasoning/tasks.lp")
    solver.add(kb_facts, "KB facts")
    solver.add(request_facts(request), "substitution request")
    solver.ground()
    scores: dict[str, int] = {}
    contributions: dict[str, dict[str, int]] = {}
    shared: dict[str, list[SharedQuality]] = {}
    self_score = 0
    adequate = False
    chosen: set[str] = set()
    meets: dict[str, list[str]] = {}
    misses: dict[str, list[str]] = {}
    best: list[tuple[str, clingo.Symbol]] = []
    # Converting a symbol is a round trip through clingo's C API, and the same candidate,
    # property and quality symbols recur in thousands of atoms.
    names: dict[clingo.Symbol, str] = {}

    def name_of(symbol: clingo.Symbol) -> str:
        if symbol not in names:
            names[symbol] = symbol_name(symbol)
        return names[symbol]

    for n, model in enumerate(solver.optimal_models()):
        if n:
            # Every optimal answer set has the same scores; only the choice differs, and it
            # can only be a candidate with the best score, so ask for those alone instead of
            # reading the whole answer set again.
            chosen.update(name for name, sym in best if model.contains(clingo.Function("choose", [sym])))
            continue
        for atom in model.symbols(shown=True):
            args = atom.arguments
            if atom.name == "score":
                scores[name_of(args[0])] = args[1].number
                best.append((name_of(args[0]), args[0]))
            elif atom.name == "contribution":
                contributions.setdefault(name_of(args[0]), {})[name_of(args[1])] = args[2].number
            elif atom.name == "shared":
                label = name_of(args[1])
                shared.setdefault(name_of(args[0]), []).append(SharedQuality(label, kb.qualities[label].property, args[2].number, args[3].number))
            elif atom.name == "self_score":
                self_score = args[0].number
            elif atom.name == "adequate":
                adequate = True
            elif atom.name == "choose":
                chosen.add(name_of(args[0]))
            elif atom.name == "meets":
                meets.setdefault(name_of(args[0]), []).append(name_of(args[1]))
            elif atom.name == "misses":
                misses.setdefault(name_of(args[0]), []).append(name_of(args[1]))
        top = max((scores[n] for n in scores if n not in misses), default=None)
        best = [(name, sym) for name, sym in best if scores[name] == top and name not in misses]
    if not scores:
        raise RocsError("reasoning/ersatz.lp has no answer set for this request (unsatisfiable); this is a bug in the program or its input facts")
    return assemble(request, kb, scores, contributions, shared, chosen, adequate, self_score, meets, misses)


def assemble(request: Request, kb: KnowledgeBase, scores, contributions, shared, ties, adequate: bool, self_score: int,
             meets: dict[str, list[str]] | None = None, misses: dict[str, list[str]] | None = None) -> Substitution:
    """Build the :class:`Substitution` from per-candidate results (clingo's or NumPy's)."""
    meets, misses = meets or {}, misses or {}
    kinds = dict(request.candidates)
    names = [r.name for r in request.requirements]  # the task's order, not the solver's
    order = sorted(scores, key=lambda name: (name in misses, -scores[name], name))
    properties = kb.properties  # recomputed from every quality on each access
    ranking = tuple(
        RankedCandidate(
            candidate=name,
            kind=kinds[name],
            score=scores[name],
            contributions={p: contributions.get(name, {}).get(p, 0) for p in properties},
            shared=tuple(sorted(shared.get(name, []), key=lambda s: (-s.contribution, s.quality))),
            meets=tuple(r for r in names if r in meets.get(name, ())),
            misses=tuple(r for r in names if r in misses.get(name, ())),
        )
        for name in order
    )
    ties = tuple(sorted(ties))
    adequate = adequate and bool(ties)
    reason = ""
    if not ties:
        reason = f"every candidate misses a requirement of task {request.task}: " + "; ".join(
            f"{c.candidate} misses {', '.join(c.misses)}" for c in ranking
        )
    elif not adequate:
        best = ranking[0]
        reason = f"the best eligible candidate, {best.candidate}, scores {best.score} < {request.adequacy:g} x self-similarity {self_score}"
    return Substitution(
        missing=request.missing,
        task=request.task,
        substitute=ties[0] if adequate else None,
        adequate=adequate,
        ties=ties,
        ranking=ranking,
        self_score=self_score,
        adequacy=request.adequacy,
        requirements=tuple(names),
        unevaluable=request.compiled.unevaluable if request.compiled is not None else (),
        declined_reason=reason,
    )
