"""The ``--store URL`` option: which store a command reads or writes.

A command takes a run directory (its ``store.sqlite``), or ``--store URL`` for a store on a
database server, or, with neither, the configuration's ``store.url``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

from rocs.core.errors import RocsError

if TYPE_CHECKING:
    from rocs.config import RocsConfig

StoreOption = typer.Option(
    None,
    "--store",
    metavar="URL",
    help="Store on a database server (postgresql://USER@HOST:PORT/DB) or any SQLAlchemy URL, instead of a run directory.",
)


def store_location(run_dir: Path | None, store: str | None, cfg: "RocsConfig | None") -> Path | str:
    """The store a command uses: ``--store``, else the run directory, else ``store.url``."""
    if store is not None and run_dir is not None:
        raise RocsError(f"give a run directory ({run_dir}) or --store {store}, not both")
    if store is not None:
        if "://" not in store:
            raise RocsError(f"--store {store}: expected a database URL such as postgresql://user@host:5432/rocs; a run directory is given without --store")
        return store
    if run_dir is not None:
        return run_dir
    if cfg is not None and cfg.store.url:
        return cfg.store.url
    raise RocsError("no store: give a run directory, --store URL, or store.url in the configuration")
