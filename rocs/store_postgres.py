"""What the store needs to be shared by many writers at once, above all on PostgreSQL.

:mod:`rocs.store` keeps one schema and one code path for SQLite and PostgreSQL; this module
holds the few things only a server shared by several robots needs:

- URLs: ``postgresql://`` means the psycopg 3 driver (SQLAlchemy would pick psycopg2);
- names compare byte-wise, as in SQLite, so both backends list rows in the same order;
- one write lock per database, so concurrent writers commit one after another and every
  writer sees everything committed before it (no duplicate observation, no run-id clash);
  SQLite has its own (a write transaction begins IMMEDIATE).
"""

from __future__ import annotations

import sqlalchemy as sa

from rocs.core.errors import RocsError

# Any fixed 64-bit key works; this one is "RoCS" in ASCII, easy to spot in pg_locks.
WRITE_LOCK_KEY = 0x526F4353

_PSYCOPG_SCHEMES = ("postgresql", "postgres")


def normalize_url(url: str) -> str:
    """``postgresql://`` and ``postgres://`` as ``postgresql+psycopg://``; other URLs as given."""
    scheme, sep, rest = url.partition("://")
    if sep and scheme in _PSYCOPG_SCHEMES:
        return f"postgresql+psycopg://{rest}"
    return url


def display_url(url: str) -> str:
    """The URL with its password hidden, for messages and run records."""
    try:
        return sa.engine.make_url(url).render_as_string(hide_password=True)
    except sa.exc.ArgumentError:
        return url


def create_engine(url: str) -> sa.Engine:
    """An engine for a server store; a missing driver or a malformed URL is a RocsError."""
    try:
        return sa.create_engine(normalize_url(url), pool_pre_ping=True)
    except sa.exc.ArgumentError as exc:
        raise RocsError(f"{display_url(url)}: not a database URL ({exc})") from None
    except (sa.exc.NoSuchModuleError, ModuleNotFoundError) as exc:
        raise RocsError(f"{display_url(url)}: no database driver for this URL ({exc}); for PostgreSQL install psycopg[binary]") from None


def name_type(length: int) -> sa.types.TypeEngine:
    """A name column: VARCHAR, with the byte-wise "C" collation on PostgreSQL.

    A server's default collation (en_US.UTF-8 and the like) ignores underscores when it
    sorts, so ``metal_box_1`` and ``metalbox`` would come out in another order than
    SQLite gives; "C" compares bytes, as SQLite does.
    """
    return sa.String(length).with_variant(sa.String(length, collation="C"), "postgresql")


def take_write_lock(conn: sa.Connection) -> None:
    """Wait for the database's write lock; it is released when the transaction ends.

    Re-entrant within a transaction. A writer killed while holding the lock loses its
    connection, and the server rolls its transaction back and releases the lock. On
    SQLite, :meth:`rocs.store.Store.transaction` begins IMMEDIATE, which is the same lock.
    """
    if conn.dialect.name == "postgresql":
        conn.execute(sa.text("SELECT pg_advisory_xact_lock(:key)"), {"key": WRITE_LOCK_KEY})
