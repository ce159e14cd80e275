"""The ``rocs evaluate`` group: the paper's evaluation (section 4) as reports.

Other modules add their commands to :data:`evaluate_app` (accuracy, fidelity); this one
owns ``rocs evaluate report``.
"""

from __future__ import annotations

import typer

from rocs.cli import app

evaluate_app = typer.Typer(
    help="Reproduce the paper's evaluation: stability, coverage, correlation, semantics, knowledge, substitution, accuracy.",
    no_args_is_help=True,
)
app.add_typer(evaluate_app, name="evaluate")
