"""Substitution questions answered by one solve each, on ``ersatz.lp`` grounded once.

A one-shot question (:func:`reasoning.substitution.substitute`) parses ``ersatz.lp``,
grounds it with the question's part of the KB and solves: about 4 ms, most of it
grounding and reading the answer set back into Python. A server or a planner asks many
questions of one KB, and everything up to the selection depends only on the missing tool
and the task: ``ersatz.lp`` scores *pairs* (tool, candidate), and for a fixed tool every
pair's score, contributions and shared qualities are facts of the KB. So for each
(missing tool, task) this module grounds ``ersatz.lp`` once, with every class and
instance of the KB paired with the tool and ``available/1`` a free external; the pair
facts are read into Python once. A question is then a solve under assumptions (its
candidates available, every other object not), which only chooses among the candidates
(``#maximize``, ties as several optimal answer sets) and decides adequacy and the task's
requirements: about 0.3 ms on the real KB.

Bounds: the ground programs come from the KB alone, their size is fixed when they are
built (one per tool and task, as many kept as :data:`GROUND_OBJECT_BUDGET` allows); a question only sets
assumptions, so it cannot grow them. Each solve runs under a time limit, past which
clingo's search is interrupted. A KB with more than ``max_objects`` classes and instances
is not prepared (the solver's work per question grows with the objects grounded): its
questions are answered one-shot.

The answer is the one-shot answer, field for field (``tests/reasoning/test_reasoning_prepared.py``
compares them on random questions on the real KB).
"""

from __future__ import annotations

import re
import threading
from collections import OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache

import clingo
import clingo.ast

from kb_exporters.asp import facts, symbol_name, term
from rocs.config import SubstitutionConfig, TaskSpec
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase

from reasoning.substitution import (
    SharedQuality,
    Substitution,
    assemble,
    ersatz_program,
    make_request,
    relevant_kb,
    setting_facts,
    solve,
)
from reasoning.tasks import tasks_program

# The part of ersatz.lp that a prepared program replaces: every class and instance is an
# object paired with the tool, and available/1 is set per question by assumptions.
EVERY_PAIR = """
object(X) :- class(X).
object(X) :- instance(X).
pair(T,X) :- missing(T), object(X).
#external available(X) : object(X). [free]
"""
# ersatz.lp's rules that copy the pair facts to the question's shared/4 and contribution/3:
# the prepared answer reads the pair facts instead (once, when grounded), and leaving the
# copies out halves the solver's work per question.
COPIES = {("shared", 4), ("contribution", 3)}
# Ground programs kept at once, as classes and instances summed over the programs (one
# per missing tool and task): a program takes about 17 KiB per object (the real KB's 121
# objects, 2 MiB; its 11 tools x 10 tasks, 200 MiB), so this keeps about 500 MiB. The
# least recently asked program is dropped past it.
GROUND_OBJECT_BUDGET = 30_000
# Classes and instances above which a KB is answered one-shot: a solve's work grows with
# the objects grounded (about 0.3 ms at 121, 1 ms at 1000), a one-shot question's does not.
MAX_OBJECTS = 2000
ADEQUATE = clingo.Function("adequate")


@cache
def prepared_program() -> tuple[clingo.ast.AST, ...]:
    """``ersatz.lp`` parsed, without the rules of :data:`COPIES`.

    Raises:
        RocsError: ``ersatz.lp`` no longer has exactly one rule for each of them (this
            module and the program would have drifted apart).
    """
    kept, dropped = [], []

    def visit(statement: clingo.ast.AST) -> None:
        head = statement.head if statement.ast_type == clingo.ast.ASTType.Rule else None
        atom = getattr(head, "atom", None) if head is not None and head.ast_type == clingo.ast.ASTType.Literal else None
        symbol = getattr(atom, "symbol", None) if atom is not None and atom.ast_type == clingo.ast.ASTType.SymbolicAtom else None
        if symbol is not None and symbol.ast_type == clingo.ast.ASTType.Function and (symbol.name, len(symbol.arguments)) in COPIES:
            dropped.append((symbol.name, len(symbol.arguments)))
            return
        kept.append(statement)

    clingo.ast.parse_string(ersatz_program(), visit)
    if sorted(dropped) != sorted(COPIES):
        raise RocsError(f"reasoning/ersatz.lp: expected one rule each for {sorted(COPIES)}, found {sorted(dropped)}; reasoning/prepared.py must follow the program")
    return tuple(kept)


# A term as clingo writes it: a quoted string (with \\ and \" escaped) or anything up to
# the next comma (the names of kb_exporters.asp.term are constants or strings, the rest
# integers).
_ARGUMENT = re.compile(r'"(?:[^"\\]|\\.)*"|[^,]+')


def _arguments(atoms: clingo.SymbolicAtoms, name: str, arity: int) -> Iterator[list[str]]:
    """The arguments of every atom of ``name/arity`` as Python text: names as given to
    :func:`~kb_exporters.asp.term`, integers as digits."""
    for atom in atoms.by_signature(name, arity):
        text = str(atom.symbol)
        parts = _ARGUMENT.findall(text, len(name) + 1, len(text) - 1)
        if len(parts) != arity:
            raise RocsError(f"reasoning/prepared.py: cannot read the atom {text!r}")
        # a quoted name is rare: clingo itself undoes its escapes
        yield [clingo.parse_term(p).string if p.startswith('"') else p for p in parts]


@dataclass
class _Ground:
    """ersatz.lp grounded for one missing tool and task, and its pair facts.

    Attributes:
        control: the clingo control (used by one question at a time: ``lock``).
        positions: ``{object: index}`` into ``negatives``.
        negatives: the assumption "not available" for every object, in one order.
        symbols: ``{object: its clingo symbol}``.
        chooses: ``{object: the atom choose(object)}``.
        scores, contributions, shared: the pair facts of each object with the tool.
        self_score: the tool's score against itself.
    """

    control: clingo.Control
    lock: threading.Lock
    positions: dict[str, int]
    negatives: list[int]
    symbols: dict[str, clingo.Symbol]
    chooses: dict[str, clingo.Symbol]
    scores: dict[str, int]
    contributions: dict[str, dict[str, int]]
    shared: dict[str, list[SharedQuality]]
    self_score: int


class PreparedSubstitution:
    """Substitution on one KB with a ground program per (missing tool, task), built when
    a pair is asked ``prepare_after`` times (1: at once).

    Thread-safe: a ground program answers one question at a time, different ones in
    parallel (clingo releases the GIL while it solves).

    Args:
        kb: the knowledge base; not changed afterwards.
        config: the substitution weights, adequacy and weighting-only tasks.
        tasks: the task vocabulary (``RocsConfig.tasks``).
        time_limit: seconds one solve may search before it is interrupted.
        prepare_after: questions on a (tool, task) answered one-shot before its program
            is ground (grounding costs about ten one-shot questions on the real KB).
        max_objects: above this many classes and instances every question is one-shot
            (:data:`MAX_OBJECTS` when ``None``).
    """

    def __init__(self, kb: KnowledgeBase, config: SubstitutionConfig | None = None, tasks: dict[str, TaskSpec] | None = None, *,
                 time_limit: float = 60.0, prepare_after: int = 2, max_objects: int | None = None):
        self.kb, self.config, self.tasks = kb, config or SubstitutionConfig(), tasks or {}
        self.time_limit, self.prepare_after = time_limit, prepare_after
        # what sets the time limit, named in the error (rocs serve: --time-limit)
        self.time_limit_key = "limits.query_seconds"
        objects = len(kb.memberships) + len(kb.holds)
        self.applies = objects <= (MAX_OBJECTS if max_objects is None else max_objects)
        self.max_programs = max(4, GROUND_OBJECT_BUDGET // max(objects, 1))
        self._ground: OrderedDict[tuple[str, str | None], _Ground] = OrderedDict()
        self._asked: dict[tuple[str, str | None], int] = {}
        self._lock = threading.Lock()
        self._building: dict[tuple[str, str | None], threading.Lock] = {}
        self._kb_facts: str | None = None

    def is_prepared(self, missing: str, task: str | None = None) -> bool:
        """Whether a question on this tool and task is one solve now (no grounding)."""
        return (missing, task) in self._ground

    def prepare(self, missing: str, task: str | None = None) -> None:
        """Ground the program of one tool and task now (a server warms its tools so).

        Raises:
            RocsError: as :func:`~reasoning.substitution.make_request` for an unknown
                tool or task.
        """
        request = make_request(self.kb, missing, [], task, self.config, self.tasks, candidates_required=False)
        self._grounded(request)

    def substitute(self, missing: str, available, task: str | None = None) -> Substitution:
        """The answer of :func:`reasoning.substitution.substitute` for the same question."""
        request = make_request(self.kb, missing, available, task, self.config, self.tasks)
        key = (request.missing, request.task)
        ground = self._ground.get(key)
        if ground is None:
            if not self.applies or not self._due(key):
                return solve(facts(relevant_kb(self.kb, request)), request, self.kb)
            ground = self._grounded(request)
        with self._lock:
            if key in self._ground:
                self._ground.move_to_end(key)
        return self._solve(ground, request)

    def _due(self, key) -> bool:
        with self._lock:
            self._asked[key] = self._asked.get(key, 0) + 1
            return self._asked[key] >= self.prepare_after

    def _grounded(self, request) -> _Ground:
        key = (request.missing, request.task)
        with self._lock:
            building = self._building.setdefault(key, threading.Lock())
        with building:  # two first questions on one tool ground it once
            ground = self._ground.get(key)
            if ground is None:
                ground = self._build(request)
                with self._lock:
                    self._ground[key] = ground
                    while len(self._ground) > self.max_programs:
                        self._ground.popitem(last=False)
            return ground

    def _build(self, request) -> _Ground:
        messages: list[str] = []
        control = clingo.Control(["0", "--opt-mode=optN"], logger=lambda code, text: messages.append(text), message_limit=100)
        with clingo.ast.ProgramBuilder(control) as builder:
            for statement in prepared_program():
                builder.add(statement)
        if request.requirements:
            control.add("base", [], tasks_program())
        if self._kb_facts is None:
            self._kb_facts = facts(self.kb)
        control.add("base", [], self._kb_facts)
        control.add("base", [], EVERY_PAIR)
        control.add("base", [], f"missing({term(request.missing)}).\n" + setting_facts(request))
        try:
            control.ground([("base", [])])
        except RuntimeError as exc:
            raise RocsError("grounding the prepared substitution program failed:\n" + "\n".join(messages or [str(exc)])) from None
        atoms = control.symbolic_atoms
        symbols, positions, negatives = {}, {}, []
        for atom in atoms.by_signature("available", 1):
            name = symbol_name(atom.symbol.arguments[0])
            symbols[name] = atom.symbol.arguments[0]
            positions[name] = len(negatives)
            negatives.append(-atom.literal)
        if not all(atom.is_fact for atom in atoms.by_signature("pair_score", 3)):
            raise RocsError("the prepared substitution program did not ground the pair scores to facts; this is a bug in reasoning/prepared.py or ersatz.lp")
        # A pair atom derives from KB facts only, so all of them are facts (checked on the
        # scores above); read as text, one C call each instead of one per argument.
        scores = {x: int(s) for _, x, s in _arguments(atoms, "pair_score", 3)}
        contributions: dict[str, dict[str, int]] = {}
        for _, x, p, c in _arguments(atoms, "pair_contribution", 4):
            contributions.setdefault(x, {})[p] = int(c)
        shared: dict[str, list[SharedQuality]] = {}
        for _, x, label, overlap, c in _arguments(atoms, "pair_shared", 5):
            shared.setdefault(x, []).append(SharedQuality(label, self.kb.qualities[label].property, int(overlap), int(c)))
        self_scores = [int(s) for _, s in _arguments(atoms, "tool_self_score", 2)]
        if len(self_scores) != 1 or set(scores) != set(positions):
            raise RocsError("the prepared substitution program did not ground to facts (one score per object, one self-score); this is a bug in reasoning/prepared.py or ersatz.lp")
        chooses = {name: clingo.Function("choose", [symbol]) for name, symbol in symbols.items()}
        return _Ground(control, threading.Lock(), positions, negatives, symbols, chooses, scores, contributions, shared, self_scores[0])

    def _solve(self, ground: _Ground, request) -> Substitution:
        assumptions = list(ground.negatives)
        for name, _ in request.candidates:
            assumptions[ground.positions[name]] = -assumptions[ground.positions[name]]
        candidates = [(name, ground.symbols[name], ground.chooses[name]) for name, _ in request.candidates]
        requirements = [(r.name, clingo.String(r.name)) for r in request.requirements]
        chosen: set[str] = set()
        meets: dict[str, list[str]] = {}
        misses: dict[str, list[str]] = {}
        found = {"adequate": False, "optimal": 0}

        # Called in clingo's solving thread, once per answer set; a callback instead of a
        # yielding handle saves the hand-over between the two threads at every model.
        def on_model(model: clingo.Model) -> None:
            if model.cost and not model.optimality_proven:
                return
            found["optimal"] += 1
            chosen.update(name for name, _, choose in candidates if model.contains(choose))
            if found["optimal"] > 1:
                return  # every optimal answer set has the same scores and requirements
            found["adequate"] = model.contains(ADEQUATE)
            for name, symbol, _ in candidates:
                for requirement, r in requirements:
                    which = meets if model.contains(clingo.Function("meets", [symbol, r])) else misses
                    which.setdefault(name, []).append(requirement)

        with ground.lock, ground.control.solve(assumptions=assumptions, on_model=on_model, async_=True) as handle:
            # wait() returns False when the time passed first; cancel() interrupts clingo's
            # search and waits for it to stop.
            if not handle.wait(self.time_limit):
                handle.cancel()
                raise RocsError(f"substitution: solving took longer than {self.time_limit:g} s and was stopped ({self.time_limit_key})")
            handle.get()  # raises what the callback raised
        adequate, optimal = found["adequate"], found["optimal"]
        if not optimal:
            raise RocsError("reasoning/ersatz.lp has no answer set for this request (unsatisfiable); this is a bug in the program or its input facts")
        names = [name for name, _ in request.candidates]
        return assemble(
            request,
            self.kb,
            {n: ground.scores[n] for n in names},
            {n: ground.contributions.get(n, {}) for n in names},
            {n: ground.shared.get(n, []) for n in names},
            chosen,
            adequate,
            ground.self_score,
            meets,
            misses,
        )


__all__ = ["MAX_OBJECTS", "PreparedSubstitution", "prepared_program"]
