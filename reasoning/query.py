"""Planner queries: a user's ASP program run together with the KB facts.

The program sees every fact of ``kb_exporters.asp`` (classes, instances, qualities, holds,
memberships), plus ``available(X)`` for the objects a planner names; constants
(``#const target=cup.``) can be overridden. The answer sets' shown atoms come back as
plain values ready for JSON.
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass, field
from pathlib import Path

import clingo

from kb_exporters.asp import _CONSTANT, facts, symbol_name, term
from rocs.core.errors import RocsError
from rocs.core.limits import DEFAULT_LIMITS, LimitsConfig
from rocs.knowledge import KnowledgeBase

from reasoning.bounded import solve_bounded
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
    limits: LimitsConfig | None = None,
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
        limits: when given, grounding and solving run in a child process bounded by
            ``limits.query_seconds`` (or ``time_limit`` when shorter) and
            ``limits.query_memory_mb`` (:mod:`reasoning.bounded`), and stopped at once by
            Ctrl-C; the command line passes the configuration's. Without it they run
            here (the server bounds its worker processes itself).

    Raises:
        RocsError: a missing file, a syntax or grounding error (with clingo's location),
            an unknown available object, a program without answer sets, a search
            stopped at ``time_limit``, a limit reached or Ctrl-C.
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
    if limits is not None:
        return _run_bounded(kb, program, arguments, available=available, name=name, limits=limits, time_limit=time_limit)
    if isinstance(program, Path):
        _check_program_file(program, DEFAULT_LIMITS)
    solver = Solver(arguments, time_limit=time_limit)
    if isinstance(program, Path):
        solver.load(program)
        label = str(program)
    else:
        solver.add(program, name)
        label = name
    solver.add(facts(kb), "KB facts")
    names = _available_names(kb, available)
    if names:
        solver.add("".join(f"available({term(n)}).\n" for n in names), "available objects")
    solver.ground()
    models, exhausted = solver.models()
    if not models:
        raise RocsError(f"{label}: no answer set with the KB facts (the program is unsatisfiable)")
    return QueryResult(label, models, exhausted, solver.warnings())


def _available_names(kb: KnowledgeBase, available) -> list[str]:
    if isinstance(available, str):
        raise RocsError(f"available: expected a list of names, got the string {available!r}")
    names = list(available)
    for obj in names:
        kind_of(kb, obj, "available")
    if len(set(names)) != len(names):
        raise RocsError("available: an object is listed twice")
    return names


def _run_bounded(kb: KnowledgeBase, program: Path | str, arguments: list[str], *, available, name: str, limits: LimitsConfig, time_limit: float | None) -> QueryResult:
    files: list[Path] = []
    programs: list[tuple[str, str]] = []
    if isinstance(program, Path):
        _check_program_file(program, limits)
        files.append(program)
        label = str(program)
    else:
        programs.append((program, name))
        label = name
    programs.append((facts(kb), "KB facts"))
    names = _available_names(kb, available)
    if names:
        programs.append(("".join(f"available({term(n)}).\n" for n in names), "available objects"))
    seconds = limits.query_seconds if time_limit is None else min(limits.query_seconds, time_limit)
    solved = solve_bounded(arguments, files=files, programs=programs, seconds=seconds, memory_mb=limits.query_memory_mb, label=label)
    models, exhausted = solved.models, solved.exhausted
    if not models:
        raise RocsError(f"{label}: no answer set with the KB facts (the program is unsatisfiable)")
    return QueryResult(label, models, exhausted, solved.warnings)


def _check_program_file(path: Path, limits: LimitsConfig) -> None:
    """A program is a regular file of bounded size: clingo would block on a FIFO and read
    a file of any size into memory before the child's limit could help."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise RocsError(f"{path}: program file not found") from None
    except OSError as exc:
        raise RocsError(f"{path}: cannot read the program file ({exc.strerror})") from None
    if not stat.S_ISREG(info.st_mode):
        raise RocsError(f"{path}: not a regular file; give a .lp program file")
    if not os.access(path, os.R_OK):
        raise RocsError(f"{path}: program file is not readable (permission denied)")
    if info.st_size > limits.file_max_mb * 2**20:
        raise RocsError(f"{path}: {info.st_size} bytes, more than limits.file_max_mb = {limits.file_max_mb} MiB")

