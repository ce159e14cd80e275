"""Planner queries: a user's ASP program run together with the KB facts.

The program sees every fact of ``kb_exporters.asp`` (classes, instances, qualities, holds,
memberships), plus ``available(X)`` for the objects a planner names; constants
(``#const target=cup.``) can be overridden. The answer sets' shown atoms come back as
plain values ready for JSON.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import clingo

from kb_exporters.asp import _CONSTANT, facts, symbol_name, term
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase

from reasoning.solving import Solver
from reasoning.substitution import kind_of

# A clingo constant: what may follow #const, and what -c NAME=VALUE accepts as NAME.
_CONST_NAME = _CONSTANT


@dataclass(frozen=True)
class QueryResult:
    """Answer sets of a query program.

    Attributes:
        program: the program's path (or the name given for program text).
        answer_sets: each answer set's shown atoms, sorted.
        exhausted: whether every answer set was found (``False`` when ``max_models`` cut
            the enumeration short).
        warnings: clingo's informational messages, such as an atom no rule defines.
    """

    program: str
    answer_sets: list[list[clingo.Symbol]]
    exhausted: bool
    warnings: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return {
            "program": self.program,
            "satisfiable": True,
            "count": len(self.answer_sets),
            "exhausted": self.exhausted,
            "answer_sets": [[atom_json(a) for a in atoms] for atoms in self.answer_sets],
            "warnings": self.warnings,
        }


def value(symbol: clingo.Symbol):
    """A clingo term as JSON: numbers as int, constants and strings as str, compound terms
    and tuples in clingo's own notation."""
    if symbol.type == clingo.SymbolType.Number:
        return symbol.number
    if symbol.type == clingo.SymbolType.String or (symbol.type == clingo.SymbolType.Function and not symbol.arguments and symbol.name):
        return symbol_name(symbol)
    return str(symbol)


def atom_json(atom: clingo.Symbol) -> dict:
    """``p(a, 3)`` as ``{"atom": "p(a,3)", "predicate": "p", "args": ["a", 3]}``."""
    return {"atom": str(atom), "predicate": atom.name, "args": [value(a) for a in atom.arguments]}


def parse_consts(items) -> dict[str, str]:
    """``["target=cup", "threshold=500"]`` as ``{"target": "cup", "threshold": "500"}``."""
    out: dict[str, str] = {}
    for item in items:
        name, sep, val = item.partition("=")
        name = name.strip()
        if not sep or not name or not val.strip():
            raise RocsError(f"--const {item!r}: expected NAME=VALUE, such as target=cup")
        if not _CONST_NAME.fullmatch(name):
            raise RocsError(f"--const {item!r}: {name!r} is not a clingo constant name (lower-case letter first, then letters, digits, underscores)")
        out[name] = val.strip()
    return out


def run_query(
    kb: KnowledgeBase,
    program: Path | str,
    *,
    available=(),
    consts: dict[str, str] | None = None,
    max_models: int = 0,
    name: str = "<query>",
    time_limit: float | None = None,
) -> QueryResult:
    """Run a query program with the KB facts.

    Args:
        kb: the knowledge base.
        program: a ``.lp`` file, or program text (then ``name`` names it in errors).
        available: class or instance names added as ``available(X)`` facts.
        consts: ``#const`` overrides, values in clingo syntax (``{"target": "cup"}``).
        max_models: stop after this many answer sets; 0 for all. Programs with an
            optimization statement return their optimal answer sets only.
        time_limit: seconds the search may take (grounding excluded), or ``None``.

    Raises:
        RocsError: a missing file, a syntax or grounding error (with clingo's location),
            an unknown available object, a program without answer sets, or a search
            stopped at ``time_limit``.
    """
    if max_models < 0:
        raise RocsError(f"max_models must be >= 0, got {max_models}")
    arguments = [str(max_models), "--opt-mode=optN"]
    for key, val in (consts or {}).items():
        # clingo's own -c parser logs a malformed value as undecodable bytes and aborts the
        # process; parse_term reports it as an ordinary error first.
        try:
            clingo.parse_term(val)
        except RuntimeError as exc:
            raise RocsError(f"--const {key}={val}: not a clingo term: {str(exc).strip()}") from None
        arguments += ["-c", f"{key}={val}"]
    solver = Solver(arguments, time_limit=time_limit)
    if isinstance(program, Path):
        solver.load(program)
        label = str(program)
    else:
        solver.add(program, name)
        label = name
    solver.add(facts(kb), "KB facts")
    if isinstance(available, str):
        raise RocsError(f"available: expected a list of names, got the string {available!r}")
    names = list(available)
    for obj in names:
        kind_of(kb, obj, "available")
    if len(set(names)) != len(names):
        raise RocsError("available: an object is listed twice")
    if names:
        solver.add("".join(f"available({term(n)}).\n" for n in names), "available objects")
    solver.ground()
    models, exhausted = solver.models()
    if not models:
        raise RocsError(f"{label}: no answer set with the KB facts (the program is unsatisfiable)")
    return QueryResult(label, models, exhausted, solver.warnings())
