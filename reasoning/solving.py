"""Running clingo with the project's errors: one place that grounds, solves and turns
clingo's messages into :class:`~rocs.core.errors.RocsError`.

clingo reports a syntax error as a bare ``RuntimeError("parsing failed")`` and writes the
useful part (file, line, column, what was expected) to its logger; this module keeps the
logger's messages so that the error a user sees names the place in their program.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import clingo

from rocs.core.errors import RocsError


@dataclass
class Solver:
    """A clingo control whose log is kept.

    Attributes:
        arguments: clingo command-line arguments (``["0", "--opt-mode=optN"]``).
        messages: ``(code, text)`` of every message clingo logged, in order.
        time_limit: seconds the search may take, or ``None``; past it the search is
            interrupted and solving fails. Grounding is not covered (clingo cannot stop
            it): callers that run untrusted programs bound it from outside.
    """

    arguments: list[str] = field(default_factory=list)
    messages: list[tuple[clingo.MessageCode, str]] = field(default_factory=list)
    exhausted: bool = False
    time_limit: float | None = None

    def __post_init__(self) -> None:
        try:
            self.control = clingo.Control(self.arguments, logger=self._log, message_limit=100)
        except RuntimeError as exc:
            raise RocsError(f"clingo rejected its arguments {' '.join(self.arguments)}: {self._explain(exc)}") from None

    def _log(self, code: clingo.MessageCode, message: str) -> None:
        self.messages.append((code, message.strip()))

    def _explain(self, exc: RuntimeError) -> str:
        errors = [m for c, m in self.messages if c == clingo.MessageCode.RuntimeError or ": error:" in m]
        return "\n".join(errors) if errors else str(exc)

    def add(self, text: str, what: str) -> None:
        """Parse program text; ``what`` names it in the error (``"ersatz.lp"``)."""
        try:
            self.control.add("base", [], text)
        except RuntimeError as exc:
            raise RocsError(f"{what}: not a valid clingo program:\n{self._explain(exc)}") from None

    def load(self, path: Path) -> None:
        """Parse a program file; clingo's messages then carry its path and lines."""
        path = Path(path)
        if not path.is_file():
            raise RocsError(f"{path}: program file not found")
        try:
            self.control.load(str(path))
        except RuntimeError as exc:
            raise RocsError(f"{path}: not a valid clingo program:\n{self._explain(exc)}") from None

    def ground(self) -> None:
        try:
            self.control.ground([("base", [])])
        except RuntimeError as exc:
            raise RocsError(f"grounding failed:\n{self._explain(exc)}") from None

    def optimal_models(self) -> Iterator[clingo.Model]:
        """Yield each answer set; with an optimization statement only those proven optimal
        (clingo also reports the improving ones on its way there). A model is only valid
        until the next one is requested. Sets :attr:`exhausted` when done.
        """
        # interrupt() is the one clingo call meant for another thread: it ends the search
        # at its next check, and the handle then reports the result as interrupted.
        timer = threading.Timer(self.time_limit, self.control.interrupt) if self.time_limit is not None else None
        try:
            with self.control.solve(yield_=True) as handle:
                if timer is not None:
                    timer.start()
                for model in handle:
                    if model.cost and not model.optimality_proven:
                        continue
                    yield model
                result = handle.get()
        except RuntimeError as exc:
            raise RocsError(f"solving failed:\n{self._explain(exc)}") from None
        finally:
            if timer is not None:
                timer.cancel()
        if result.interrupted and timer is not None and timer.finished.is_set():
            raise RocsError(f"solving stopped at the time limit of {self.time_limit:g} s")
        self.exhausted = bool(result.exhausted) or bool(result.unsatisfiable)

    def models(self) -> tuple[list[list[clingo.Symbol]], bool]:
        """Solve and return the shown atoms of each answer set, sorted, each answer set once,
        and whether the search space was exhausted."""
        found: list[list[clingo.Symbol]] = []
        seen: set[tuple[clingo.Symbol, ...]] = set()
        for model in self.optimal_models():
            atoms = sorted(model.symbols(shown=True))
            if tuple(atoms) not in seen:
                seen.add(tuple(atoms))
                found.append(atoms)
        return found, self.exhausted

    def warnings(self) -> list[str]:
        """clingo's informational messages (an atom that occurs in no rule head is usually
        a misspelt predicate)."""
        return [m for c, m in self.messages if c != clingo.MessageCode.RuntimeError]
