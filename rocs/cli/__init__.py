"""The ``rocs`` command line: thin commands that parse, call the library and print.

Each sub-module registers its commands on :data:`app`; this module turns the project's
own :class:`~rocs.core.errors.RocsError` into a readable message and exit status 2.
"""

from __future__ import annotations

import typer
from typer.core import TyperGroup

from rocs.core.errors import RocsError


class _RocsGroup(TyperGroup):
    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except RocsError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(2) from None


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


def main() -> None:
    app()
