"""The ``rocs`` command line: thin commands that parse, call the library and print.

Each sub-module registers its commands on :data:`app`; this module is the one error path:
the project's own :class:`~rocs.core.errors.RocsError`, and the failures of the world
around it (a file that cannot be written, a full disk, a database that cannot be read),
become a readable message and exit status 2, never a traceback.
"""

from __future__ import annotations

import os
import sys

import typer
from typer.core import TyperGroup

from rocs.core.errors import Interrupted, RocsError
from rocs.core.names import escape_controls

# Set when the command was interrupted: main() then ends the process without the
# interpreter's teardown (2 s with this many modules loaded), which Ctrl-C must not wait for.
_interrupted = False


def os_error_message(exc: OSError) -> str:
    """``/x/kb.lp: No space left on device``: an OSError as the file and the reason."""
    where = " -> ".join(str(f) for f in (exc.filename, exc.filename2) if f is not None)
    reason = exc.strerror or str(exc)
    hint = {28: "free some space and run the command again", 13: "check the path's owner and mode",
            30: "the file system is read-only; write somewhere else", 21: "give a file, not a directory",
            20: "a part of the path is a file, not a directory"}.get(exc.errno or 0, "")
    return f"{where + ': ' if where else ''}{reason}" + (f" ({hint})" if hint else "")


def database_error_message(exc: Exception) -> str | None:
    """The message for a database failure, or ``None`` when ``exc`` is not one."""
    sa_exc = sys.modules.get("sqlalchemy.exc")
    if sa_exc is not None and isinstance(exc, sa_exc.DBAPIError):
        reason = str(exc.orig).strip()
    elif sa_exc is not None and isinstance(exc, sa_exc.SQLAlchemyError):
        reason = str(exc).splitlines()[0]
    else:
        import sqlite3

        if not isinstance(exc, sqlite3.Error):
            return None
        reason = str(exc)
    hint = "the store is damaged; restore it from a backup or import its data again into a new run directory"
    lowered = reason.lower()
    if "readonly" in lowered or "read-only" in lowered:
        hint = "the store cannot be written by this user; copy it somewhere writable"
    elif "full" in lowered:
        hint = "the disk is full; free some space and run the command again"
    elif "locked" in lowered:
        hint = "another process holds the store; wait for it and run the command again"
    return f"the store could not be read or written ({reason[:300]}); {hint}"


class _RocsGroup(TyperGroup):
    def invoke(self, ctx):
        global _interrupted
        try:
            return super().invoke(ctx)
        except RocsError as exc:
            message = str(exc)
            _interrupted = isinstance(exc, Interrupted)
        except OSError as exc:
            message = os_error_message(exc)
        except Exception as exc:
            message = database_error_message(exc)
            if message is None:
                raise
        typer.echo(f"error: {escape_controls(message)}", err=True)
        raise typer.Exit(2)


app = typer.Typer(
    cls=_RocsGroup,
    name="rocs",
    help="RoCS: robot-centric conceptual knowledge about household objects, from sensing to substitution.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import version

        typer.echo(f"rocs {version('rocs')}")
        raise typer.Exit()


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version and exit.")) -> None:
    """RoCS: robot-centric conceptual knowledge about household objects."""


# Command modules register themselves on `app` when imported.
from rocs.cli import kb as _kb  # noqa: E402,F401
from rocs.cli import evaluate as _evaluate  # noqa: E402,F401
from rocs.cli import reason as _reason  # noqa: E402,F401
from rocs.cli import catalog as _catalog  # noqa: E402,F401
from rocs.cli import acquire as _acquire  # noqa: E402,F401
from rocs.cli import run as _run  # noqa: E402,F401
from rocs.cli import evaluate_extraction as _evaluate_extraction  # noqa: E402,F401
from rocs.cli import inspection as _inspection  # noqa: E402,F401
from rocs.cli import transfer as _transfer  # noqa: E402,F401
from rocs.cli import serve as _serve  # noqa: E402,F401
from rocs.cli import runs as _runs  # noqa: E402,F401


def main() -> None:
    try:
        app()
    except SystemExit as exc:
        if _interrupted:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(exc.code if isinstance(exc.code, int) else 2)
        raise
