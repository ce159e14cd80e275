"""The attribute-value store: every measured value, quality and membership, with provenance.

A store lives in a *run directory* as ``store.sqlite`` (the embedded default) or at any
SQLAlchemy URL (PostgreSQL for a store several robots share). All access goes through
SQLAlchemy Core, so the same code runs on both. Every write is one transaction: a write
that fails leaves the store as it was.

Tables:
    meta          key/value, among them the schema version
    runs          one row per command run: kind, config, config hash, versions, seeds
    instances     object instances and their classes
    observations  one per (instance, repetition, experiment): backend, robot (profile name
                  and hash), seed, status, reason
    measurements  one per (observation, property, dimension): value, status, reason
    qualities     generated qualities: label, property, index, centroid
    holds         (instance, property) -> quality
    memberships   (class, quality) -> proportion, count, class size
    quality_fits  per property, the sub-categorizer's fit (scaling, offset, scale, scaled
                  centroids), so that a new object can be attributed without re-clustering
"""

from __future__ import annotations

import datetime as _dt
import itertools
import json
import os
import platform
import sqlite3
import urllib.parse
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING

import sqlalchemy as sa
from sqlalchemy.exc import DatabaseError

from rocs.core.errors import RocsError
from rocs.core.records import MeasuredValue, ObservationRecord
from rocs.core.status import Status
from rocs.store_postgres import create_engine as _server_engine
from rocs.store_postgres import display_url, name_type, take_write_lock

if TYPE_CHECKING:
    import numpy as np

SCHEMA_VERSION = 2
# Schema 2 added observations.robot and robot_hash; a schema-1 store is migrated on open.
REAL_ROBOT = "youBot + Xtion"  # the robot of the published RoCS dataset (rocs import-rocs)
STORE_FILE = "store.sqlite"

# Status of an observation or a measurement.

metadata_obj = sa.MetaData()

meta_table = sa.Table(
    "meta",
    metadata_obj,
    sa.Column("key", name_type(64), primary_key=True),
    sa.Column("value", sa.Text, nullable=False),
)

runs_table = sa.Table(
    "runs",
    metadata_obj,
    sa.Column("id", name_type(36), primary_key=True),
    sa.Column("kind", name_type(32), nullable=False),
    sa.Column("started_at", name_type(40), nullable=False),
    sa.Column("config_hash", name_type(32), nullable=False),
    sa.Column("config", sa.Text, nullable=False),
    sa.Column("versions", sa.Text, nullable=False),
    sa.Column("seeds", sa.Text, nullable=False),
    sa.Column("details", sa.Text, nullable=False),
)

instances_table = sa.Table(
    "instances",
    metadata_obj,
    sa.Column("name", name_type(255), primary_key=True),
    sa.Column("class_name", name_type(255), nullable=False, index=True),
)

observations_table = sa.Table(
    "observations",
    metadata_obj,
    sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("instance", name_type(255), sa.ForeignKey("instances.name"), nullable=False),
    sa.Column("repetition", sa.Integer, nullable=False),
    sa.Column("experiment", name_type(32), nullable=False),
    sa.Column("backend", name_type(32), nullable=False),
    sa.Column("robot", name_type(255), nullable=False, default="", index=True),
    sa.Column("robot_hash", name_type(32), nullable=False, default=""),
    sa.Column("seed", sa.BigInteger, nullable=True),
    sa.Column("status", name_type(16), nullable=False),
    sa.Column("reason", sa.Text, nullable=False, default=""),
    sa.Column("run_id", name_type(36), sa.ForeignKey("runs.id"), nullable=False),
    sa.UniqueConstraint("instance", "repetition", "experiment", name="uq_observation"),
)

measurements_table = sa.Table(
    "measurements",
    metadata_obj,
    sa.Column("observation_id", sa.Integer, sa.ForeignKey("observations.id"), primary_key=True),
    sa.Column("property", name_type(32), primary_key=True),
    sa.Column("dimension", name_type(32), primary_key=True),
    sa.Column("value", sa.Float, nullable=True),
    sa.Column("status", name_type(16), nullable=False),
    sa.Column("reason", sa.Text, nullable=False, default=""),
)

qualities_table = sa.Table(
    "qualities",
    metadata_obj,
    sa.Column("label", name_type(64), primary_key=True),
    sa.Column("property", name_type(32), nullable=False),
    sa.Column("idx", sa.Integer, nullable=False),
    sa.Column("centroid", sa.Text, nullable=False),
    sa.Column("run_id", name_type(36), sa.ForeignKey("runs.id"), nullable=False),
)

holds_table = sa.Table(
    "holds",
    metadata_obj,
    sa.Column("instance", name_type(255), sa.ForeignKey("instances.name"), primary_key=True),
    sa.Column("property", name_type(32), primary_key=True),
    sa.Column("quality", name_type(64), sa.ForeignKey("qualities.label"), nullable=False),
)

memberships_table = sa.Table(
    "memberships",
    metadata_obj,
    sa.Column("class_name", name_type(255), primary_key=True),
    sa.Column("quality", name_type(64), sa.ForeignKey("qualities.label"), primary_key=True),
    sa.Column("proportion", sa.Float, nullable=False),
    sa.Column("count", sa.Integer, nullable=False),
    sa.Column("class_size", sa.Integer, nullable=False),
)

# What a simulating backend knows the extractors should find (the twin's true extents,
# mass, cavity depth, deformation, motion onset, oracle flatness), per instance and
# repetition. Created on first use, so stores made before it need no migration.
ground_truth_table = sa.Table(
    "ground_truth",
    metadata_obj,
    sa.Column("instance", name_type(255), primary_key=True),
    sa.Column("repetition", sa.Integer, primary_key=True),
    sa.Column("quantity", name_type(64), primary_key=True),
    sa.Column("value", sa.Float, nullable=False),
)


# The sub-categorizer's fit of each property (rocs.knowledge.subcategorization): what
# attributing a new object to the stored qualities needs besides the centroids. Created on
# first use, so stores built before it need no migration (with scaling "none", the default,
# the centroids alone are the fit).
quality_fits_table = sa.Table(
    "quality_fits",
    metadata_obj,
    sa.Column("property", name_type(32), primary_key=True),
    sa.Column("scaling", name_type(16), nullable=False),
    sa.Column("offset", sa.Text, nullable=False),
    sa.Column("scale", sa.Text, nullable=False),
    sa.Column("centers", sa.Text, nullable=False),
    sa.Column("run_id", name_type(36), nullable=False),
)


@dataclass(frozen=True, slots=True)
class ObservationRow:
    """One stored observation (an experiment on an instance and repetition)."""

    id: int
    instance: str
    repetition: int
    experiment: str
    backend: str
    robot: str
    robot_hash: str
    seed: int | None
    status: str
    reason: str
    run_id: str


@dataclass(frozen=True, slots=True)
class MeasurementRow:
    """One measured value joined with its observation; ``value`` is None when failed."""

    instance: str
    class_name: str
    repetition: int
    experiment: str
    property: str
    dimension: str
    value: float | None
    status: str
    reason: str


@dataclass(frozen=True)
class MeasuredColumns:
    """Measured values as parallel arrays of length n, from :meth:`Store.measured_columns`.

    Attributes:
        instances: the instances with at least one value, sorted by name (byte order), shape (m,).
        classes: the class of each of ``instances``, shape (m,).
        instance: each value's instance, an index into ``instances``; int64, shape (n,).
        repetition: each value's repetition; int64, shape (n,).
        observation: each value's observation id; int64, shape (n,).
        column: each value's (property, dimension), an index into the columns asked for,
            -1 for another pair; int64, shape (n,).
        value: the value in the property's units; float64, shape (n,).
    """

    instances: list[str]
    classes: list[str]
    instance: np.ndarray
    repetition: np.ndarray
    observation: np.ndarray
    column: np.ndarray
    value: np.ndarray


@dataclass(frozen=True, slots=True)
class QualityRow:
    """A generated quality: its label, property, index and centroid (original units)."""

    label: str
    property: str
    idx: int
    centroid: list[float]
    run_id: str


@dataclass(frozen=True, slots=True)
class QualityFitRow:
    """A property's sub-categorizer fit: scaling, per-dimension offset and scale, and the
    centroids in the scaled space (shape (k, d), in label order)."""

    property: str
    scaling: str
    offset: list[float]
    scale: list[float]
    centers: list[list[float]]
    run_id: str

    def fit(self) -> dict:
        """The record :meth:`rocs.knowledge.SubCategorizer.from_fit` takes."""
        return {"scaling": self.scaling, "offset": self.offset, "scale": self.scale, "centers": self.centers}


@dataclass(frozen=True, slots=True)
class HoldsRow:
    """``holds(instance, quality)`` for one property."""

    instance: str
    property: str
    quality: str


@dataclass(frozen=True, slots=True)
class MembershipRow:
    """The proportion ``count / class_size`` of a class's instances that hold a quality."""

    class_name: str
    quality: str
    proportion: float
    count: int
    class_size: int


@dataclass(frozen=True, slots=True)
class GroundTruthRow:
    """What a simulating backend knows the extractors should find (SI units)."""

    instance: str
    repetition: int
    quantity: str
    value: float


@dataclass(frozen=True)
class RunInfo:
    id: str
    kind: str
    started_at: str
    config_hash: str
    config: dict
    versions: dict
    seeds: dict
    details: dict


def versions() -> dict[str, str]:
    """Versions of Python and of the libraries that shape RoCS's numbers."""
    out = {"python": platform.python_version()}
    for dist in ("rocs", "numpy", "scikit-learn", "open3d", "opencv-python-headless", "pybullet", "clingo", "rdflib", "sqlalchemy"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def store_url(run_dir_or_url: Path | str) -> str:
    """The SQLAlchemy URL of a run directory's store, or the URL itself."""
    text = str(run_dir_or_url)
    if "://" in text:
        return text
    return f"sqlite:///{Path(text) / STORE_FILE}"


_MADE_ON_FIRST_USE = (ground_truth_table, quality_fits_table)


class Store:
    """The attribute-value store of one run directory (or one database URL).

    Args:
        location: a run directory (the store is ``<dir>/store.sqlite``) or an SQLAlchemy URL.
        create: create the directory and schema when absent; otherwise a missing store is
            an error.
    """

    def __init__(self, location: Path | str, *, create: bool = False):
        self.location = display_url(str(location))
        # Set when this user may not write the store: it is opened for reading, and a
        # write is refused with that reason instead of SQLite's "readonly database".
        self.read_only = False
        self._integrity_checked = False
        url = store_url(location)
        if url.startswith("sqlite:///"):
            path = Path(url.removeprefix("sqlite:///"))
            self.path: Path | None = path
            _check_store_path(path, create)
            if not path.exists():
                if not create:
                    raise RocsError(f"{path}: no RoCS store here (run `rocs import-rocs` or `rocs acquire` first)")
                path.parent.mkdir(parents=True, exist_ok=True)
            elif not _writable(path):
                self.read_only = True
            if self.read_only:
                # A WAL store is read through its -shm index, which this user may not be
                # able to create. Without a -wal file no writer is at work and the file is
                # the whole store: read it as immutable. With one, read beside the writer.
                wal = Path(f"{path}-wal")
                mode = "mode=ro" if wal.exists() else "mode=ro&immutable=1"
                uri = f"file:{urllib.parse.quote(str(path.resolve()))}?{mode}"
                self.engine = sa.create_engine("sqlite://", creator=lambda: sqlite3.connect(uri, uri=True, timeout=60, check_same_thread=False))
            else:
                self.engine = sa.create_engine(url, connect_args={"timeout": 60})
            sa.event.listen(self.engine, "connect", _sqlite_pragmas)
            # pysqlite commits DDL implicitly; take transactions over so that creating the
            # schema is as atomic as every other write (a kill mid-creation leaves nothing).
            sa.event.listen(self.engine, "begin", _sqlite_begin)
        else:
            self.path = None
            self.engine = _server_engine(url)
        self._check_or_create_schema(create)

    # -- schema ---------------------------------------------------------------------------

    def _check_or_create_schema(self, create: bool) -> None:
        try:
            inspector = sa.inspect(self.engine)
            tables = set(inspector.get_table_names())
        except DatabaseError as exc:
            if self.engine.dialect.name != "sqlite":
                raise RocsError(f"{self.location}: cannot open the database ({str(exc.orig).strip()})") from None
            raise RocsError(f"{self.location}: not a RoCS store (the file is not a database: {exc.orig})") from None
        if not tables:
            if not create:
                raise RocsError(f"{self.location}: empty database, not a RoCS store")
            if self.read_only:
                raise RocsError(f"{self.location}: empty database, and read-only for this user: cannot create a store in it")
            if self.engine.dialect.name == "sqlite":
                # WAL lets readers (a report) run while a writer (an acquisition) commits.
                # Set once, here: the mode is kept in the file, and setting it on every
                # connection wrote to stores that were only being read.
                raw = self.engine.raw_connection()
                try:
                    raw.cursor().execute("PRAGMA journal_mode=WAL")
                finally:
                    raw.close()
            with self._write_transaction() as conn:
                # Several writers may find a shared database empty at once: the first to
                # get the lock creates the schema, the others find it made.
                take_write_lock(conn)
                if not sa.inspect(conn).get_table_names():
                    metadata_obj.create_all(conn)
                    conn.execute(meta_table.insert(), [{"key": "schema_version", "value": str(SCHEMA_VERSION)}, {"key": "format", "value": "rocs-store"}])
                    return
            tables = set(sa.inspect(self.engine).get_table_names())
        if "meta" not in tables:
            raise RocsError(f"{self.location}: not a RoCS store (no meta table; tables: {', '.join(sorted(tables))})")
        with self.engine.connect() as conn:
            rows = dict(conn.execute(sa.select(meta_table.c.key, meta_table.c.value)).all())
        if rows.get("format") != "rocs-store":
            raise RocsError(f"{self.location}: not a RoCS store (meta.format is {rows.get('format')!r})")
        text = str(rows.get("schema_version", "0"))
        if not (text.isascii() and text.isdigit()):
            raise RocsError(f"{self.location}: damaged store: meta.schema_version is {text[:40]!r}, not a number; {RECOVERY}")
        version = int(text)
        if version > SCHEMA_VERSION:
            raise RocsError(
                f"{self.location}: store schema version {version} is newer than this RoCS understands "
                f"({SCHEMA_VERSION}); upgrade RoCS to read it"
            )
        if version == 1:
            self._migrate_from_1()
        elif version < SCHEMA_VERSION:
            raise RocsError(f"{self.location}: store schema version {version} is older than {SCHEMA_VERSION} and has no migration")
        # ground_truth and quality_fits are made on first use (stores written before them
        # lack them and are whole); every other table belongs to every store.
        missing = sorted(t.name for t in metadata_obj.sorted_tables if t.name not in tables and t not in _MADE_ON_FIRST_USE)
        if missing:
            raise RocsError(f"{self.location}: damaged store: table(s) {', '.join(missing)} missing; {RECOVERY}")

    def _migrate_from_1(self) -> None:
        """Schema 1 to 2: add the observations' robot. An imported observation is the real
        dataset's (:data:`REAL_ROBOT`); a twin observation is of the robot its run's
        configuration names (``acquisition.robot``; before profiles, the only twin robot,
        ``xtion_iiwa``); a ROS one is unknown (empty). The hash is unknown (empty)."""
        from rocs.config import DEFAULT_ROBOT

        if self.read_only:
            raise RocsError(f"{self.location}: store schema version 1 needs a migration to {SCHEMA_VERSION} (the observations' robot), "
                            "and the store is read-only for this user; open it once with write access")
        with self._write_transaction() as conn:
            take_write_lock(conn)
            version = conn.execute(sa.select(meta_table.c.value).where(meta_table.c.key == "schema_version")).scalar_one()
            if int(version) != 1:  # another process migrated it meanwhile
                return
            conn.execute(sa.text("ALTER TABLE observations ADD COLUMN robot VARCHAR(255) NOT NULL DEFAULT ''"))
            conn.execute(sa.text("ALTER TABLE observations ADD COLUMN robot_hash VARCHAR(32) NOT NULL DEFAULT ''"))
            o = observations_table.c
            conn.execute(observations_table.update().where(o.backend == "import").values(robot=REAL_ROBOT))
            for run_id, config in conn.execute(sa.select(runs_table.c.id, runs_table.c.config)).all():
                named = json.loads(config).get("acquisition", {}).get("robot", DEFAULT_ROBOT) if config else DEFAULT_ROBOT
                robot = Path(named).stem  # a profile given by path is known by its file stem
                conn.execute(observations_table.update().where((o.run_id == run_id) & (o.backend == "twin")).values(robot=robot))
            conn.execute(meta_table.update().where(meta_table.c.key == "schema_version").values(value=str(SCHEMA_VERSION)))

    @property
    def schema_version(self) -> int:
        with self.engine.connect() as conn:
            return int(conn.execute(sa.select(meta_table.c.value).where(meta_table.c.key == "schema_version")).scalar_one())

    @contextmanager
    def transaction(self, *, bulk: bool = False) -> Iterator[sa.Connection]:
        """One transaction: everything inside commits together or not at all.

        On a shared server store the transaction holds the database's write lock, so
        concurrent writers commit one after another, each seeing all that came before.

        Args:
            bulk: for a transaction that writes the knowledge (:meth:`replace_knowledge`,
                10^7 holds rows at 10^6 instances): on SQLite the database's foreign-key
                check per row is off (it was half the cost of writing them), and
                :meth:`replace_knowledge` checks every reference it writes itself.
                Other writes do not belong in such a transaction.
        """
        if self.read_only:
            raise RocsError(
                f"{self.location}: the store is read-only for this user (it was opened for reading); "
                "copy the run directory somewhere you can write, or ask its owner, to change it"
            )
        with self._write_transaction(bulk=bulk) as conn:
            take_write_lock(conn)
            if not self._integrity_checked:
                self._check_integrity(conn)
            yield conn

    def _check_integrity(self, conn: sa.Connection) -> None:
        """Refuse to write into a damaged SQLite store (``PRAGMA quick_check``): rows added
        to it would be lost with it, and an import reporting "8 new" would be a lie."""
        if self.engine.dialect.name == "sqlite":
            problems = [row[0] for row in conn.exec_driver_sql("PRAGMA quick_check(5)")]
            if problems != ["ok"]:
                raise RocsError(f"{self.location}: damaged store, nothing written (quick_check: {'; '.join(p[:120] for p in problems)}); {RECOVERY}")
        self._integrity_checked = True

    @contextmanager
    def _write_transaction(self, *, bulk: bool = False) -> Iterator[sa.Connection]:
        # Marked as a writer, an SQLite transaction begins IMMEDIATE: it holds the write
        # lock before it reads, so concurrent writers queue (busy timeout) instead of one
        # failing with "database is locked" when another committed after it read.
        with self.engine.connect() as conn:
            bulk = bulk and conn.dialect.name == "sqlite"
            conn.execution_options(rocs_writer=True, rocs_bulk=bulk)
            try:
                with conn.begin():
                    yield conn
            finally:
                if bulk:  # the connection goes back to the pool as every other one is
                    conn.connection.dbapi_connection.execute("PRAGMA foreign_keys=ON")

    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- runs -----------------------------------------------------------------------------

    def begin_run(self, conn: sa.Connection, kind: str, *, config: dict, config_hash: str, seeds: dict, details: dict | None = None) -> str:
        """Record a run (inside the caller's transaction) and return its id.

        The id is ``<sequence>-<kind>-<config hash>``: the same steps with the same
        configuration give the same ids in any store, so exports that cite it stay
        byte-identical across identical runs. Under the write lock the count cannot
        change before the insert, so concurrent writers never draw the same sequence.
        """
        take_write_lock(conn)
        # One past the highest sequence, not the count: with a run removed (rocs runs
        # remove) the count would give an id that is already taken.
        ids = conn.execute(sa.select(runs_table.c.id)).scalars().all()
        sequence = max((int(i.split("-", 1)[0]) for i in ids if i.split("-", 1)[0].isdigit()), default=0) + 1
        run_id = f"{sequence:04d}-{kind}-{config_hash[:8] or 'noconfig'}"
        conn.execute(
            runs_table.insert().values(
                id=run_id,
                kind=kind,
                started_at=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                config_hash=config_hash,
                config=json.dumps(config, sort_keys=True),
                versions=json.dumps(versions(), sort_keys=True),
                seeds=json.dumps(seeds, sort_keys=True),
                details=json.dumps(details or {}, sort_keys=True),
            )
        )
        return run_id

    def latest_run_id(self, kind: str) -> str | None:
        """The id of the last run of ``kind``, or ``None``: one indexed row, cheap enough to
        ask every few seconds whether the knowledge was rebuilt."""
        r = runs_table.c
        query = sa.select(r.id).where(r.kind == kind).order_by(r.started_at.desc(), r.id.desc()).limit(1)
        with self.engine.connect() as conn:
            return conn.execute(query).scalar_one_or_none()

    def runs(self, kind: str | None = None) -> list[RunInfo]:
        query = sa.select(runs_table).order_by(runs_table.c.started_at, runs_table.c.id)
        if kind:
            query = query.where(runs_table.c.kind == kind)
        with self.engine.connect() as conn:
            return [
                RunInfo(r.id, r.kind, r.started_at, r.config_hash, json.loads(r.config), json.loads(r.versions), json.loads(r.seeds), json.loads(r.details))
                for r in conn.execute(query)
            ]

    # -- instances and observations ------------------------------------------------------

    def add_observations(self, records: Iterable[ObservationRecord], *, run_id: str, conn: sa.Connection) -> tuple[int, int]:
        """Insert observations and their measurements inside the caller's transaction.

        An observation already stored with the same values is skipped (re-import and
        resume never duplicate); one stored with different values is an error, because
        silently replacing a measurement loses data.

        Returns:
            ``(inserted, skipped)``.
        """
        # What is already stored must not change between reading it and inserting.
        take_write_lock(conn)
        records = list(records)
        # Only the batch's instances are read: an acquisition writes one repetition at a
        # time, and reading the whole store for each made a run quadratic in its size.
        names = sorted({rec.instance for rec in records})
        known_instances: dict[str, str] = {}
        existing: dict[tuple[str, int, str], int] = {}
        i, o = instances_table.c, observations_table.c
        for chunk in _chunks(names):
            known_instances.update(conn.execute(sa.select(i.name, i.class_name).where(i.name.in_(chunk))).all())
            rows = conn.execute(sa.select(o.id, o.instance, o.repetition, o.experiment).where(o.instance.in_(chunk)))
            existing.update({(r.instance, r.repetition, r.experiment): r.id for r in rows})
        new_instances: list[dict] = []
        to_check: list[ObservationRecord] = []  # already stored: must carry the same values
        pending: dict[tuple[str, int, str], ObservationRecord] = {}
        repeated = 0  # given twice in this batch, with the same values
        for rec in records:
            cls = known_instances.get(rec.instance)
            if cls is None:
                known_instances[rec.instance] = rec.class_name
                new_instances.append({"name": rec.instance, "class_name": rec.class_name})
            elif cls != rec.class_name:
                raise RocsError(f"instance {rec.instance!r} is stored as class {cls!r}, not {rec.class_name!r}")
            key = (rec.instance, rec.repetition, rec.experiment)
            if key in existing:
                to_check.append(rec)
            elif key in pending:
                if not _same_values(pending[key].values, rec.values):
                    raise _changed(rec)
                repeated += 1
            else:
                pending[key] = rec
        stored = self._values_of_many(conn, [existing[(r.instance, r.repetition, r.experiment)] for r in to_check])
        for rec in to_check:
            if not _same_values(stored.get(existing[(rec.instance, rec.repetition, rec.experiment)], {}), rec.values):
                raise _changed(rec)
        skipped = len(to_check) + repeated
        # One statement per table, not one per row: a server store is a network round
        # trip away, and an acquisition at scale writes 10^5 observations.
        if new_instances:
            conn.execute(instances_table.insert(), new_instances)
        if pending:
            rows = [
                {"instance": r.instance, "repetition": r.repetition, "experiment": r.experiment, "backend": r.backend,
                 "robot": r.robot, "robot_hash": r.robot_hash, "seed": r.seed, "status": r.status, "reason": r.reason, "run_id": run_id}
                for r in pending.values()
            ]
            ids = conn.execute(observations_table.insert().returning(o.id, sort_by_parameter_order=True), rows).scalars().all()
            values = [
                {"observation_id": obs_id, "property": prop, "dimension": dim, "value": value, "status": status, "reason": reason}
                for obs_id, rec in zip(ids, pending.values())
                for (prop, dim), (value, status, reason) in rec.values.items()
            ]
            if values:
                conn.execute(measurements_table.insert(), values)
        return len(pending), skipped

    @staticmethod
    def _values_of_many(conn: sa.Connection, obs_ids: list[int]) -> dict[int, dict[tuple[str, str], MeasuredValue]]:
        m = measurements_table.c
        out: dict[int, dict] = {obs_id: {} for obs_id in obs_ids}
        for chunk in _chunks(obs_ids):
            rows = conn.execute(sa.select(m.observation_id, m.property, m.dimension, m.value, m.status, m.reason).where(m.observation_id.in_(chunk)))
            for r in rows:
                out[r.observation_id][(r.property, r.dimension)] = MeasuredValue(r.value, r.status, r.reason)
        return out

    def add_instances(self, conn: sa.Connection, classes: dict[str, str]) -> int:
        """Insert instances ``{name: class}`` not stored yet (inside the caller's transaction),
        for knowledge about objects this store has no observations of (a transfer's).

        Raises:
            RocsError: when an instance is stored with another class.

        Returns:
            The number inserted.
        """
        take_write_lock(conn)
        i = instances_table.c
        known: dict[str, str] = {}
        names = sorted(classes)
        for chunk in _chunks(names):
            known.update(conn.execute(sa.select(i.name, i.class_name).where(i.name.in_(chunk))).all())
        for name, cls in known.items():
            if cls != classes[name]:
                raise RocsError(f"instance {name!r} is stored as class {cls!r}, not {classes[name]!r}")
        new = [{"name": n, "class_name": classes[n]} for n in names if n not in known]
        if new:
            conn.execute(instances_table.insert(), new)
        return len(new)

    def observation_keys(self) -> set[tuple[str, int, str]]:
        """``(instance, repetition, experiment)`` of every stored observation."""
        o = observations_table.c
        with self.engine.connect() as conn:
            return {(r.instance, r.repetition, r.experiment) for r in conn.execute(sa.select(o.instance, o.repetition, o.experiment))}

    def instances(self) -> dict[str, str]:
        """``{instance: class}`` of every stored instance, sorted by name."""
        query = sa.select(instances_table.c.name, instances_table.c.class_name).order_by(instances_table.c.name)
        with self.engine.connect() as conn, _driver_rows(conn, query) as rows:
            return dict(rows)

    def observations(self, *, instance: str | None = None) -> list[ObservationRow]:
        """Every observation (of one ``instance`` when given), in a stable order."""
        o = observations_table.c
        query = sa.select(observations_table).order_by(o.instance, o.repetition, o.experiment)
        if instance is not None:
            query = query.where(o.instance == instance)
        with self.engine.connect() as conn:
            return [ObservationRow(**r._mapping) for r in conn.execute(query)]

    def instance_robots(self) -> dict[str, set[str]]:
        """``{instance: robots that observed it}``."""
        o = observations_table.c
        out: dict[str, set[str]] = {}
        with self.engine.connect() as conn:
            for instance, robot in conn.execute(sa.select(o.instance, o.robot).distinct()):
                out.setdefault(instance, set()).add(robot)
        return out

    def robots(self) -> dict[str, int]:
        """``{robot: number of observations}`` of the store ('' for observations of an unknown robot)."""
        o = observations_table.c
        with self.engine.connect() as conn:
            return dict(conn.execute(sa.select(o.robot, sa.func.count()).group_by(o.robot).order_by(o.robot)).all())

    def measurements(self, *, include_failed: bool = False, instance: str | None = None, robot: str | None = None) -> list[MeasurementRow]:
        """Every measurement joined with its observation (of one ``instance``, of one
        ``robot``, when given), in a stable order."""
        o, m, i = observations_table.c, measurements_table.c, instances_table.c
        query = (
            sa.select(o.instance, i.class_name, o.repetition, o.experiment, m.property, m.dimension, m.value, m.status, m.reason)
            .select_from(measurements_table.join(observations_table, m.observation_id == o.id).join(instances_table, i.name == o.instance))
            .order_by(o.instance, o.repetition, m.property, m.dimension)
        )
        if not include_failed:
            query = query.where(m.status != Status.FAILED)
        if instance is not None:
            query = query.where(o.instance == instance)
        if robot is not None:
            query = query.where(o.robot == robot)
        with self.engine.connect() as conn:
            return [MeasurementRow(*r) for r in conn.execute(query)]

    def measured_columns(self, columns: list[tuple[str, str]], robot: str | None = None) -> MeasuredColumns:
        """Every measured value with a value that did not fail (of ``robot``'s observations,
        when given), column-wise: what knowledge generation reads.

        Three reads of one snapshot (the instances with their observation counts, the
        observations in instance order, the measurements) through the driver's cursor,
        with the (property, dimension) pair numbered by the database: at 10^6 instances
        a row object and a tuple of strings per measurement cost more than clustering them.

        Args:
            columns: the ``(property, dimension)`` pairs to number; a value of any other
                pair gets column -1.
        """
        import numpy as np  # here, not at the top: opening a store for a listing needs no numpy

        if not columns:
            raise ValueError("measured_columns needs at least one (property, dimension) column")
        o, m, i = observations_table.c, measurements_table.c, instances_table.c
        column = sa.case(*[((m.property == prop) & (m.dimension == dim), n) for n, (prop, dim) in enumerate(columns)], else_=-1)
        with self.engine.connect() as conn:
            if conn.dialect.name == "postgresql":  # one snapshot for the three reads, as SQLite's transaction is
                conn = conn.execution_options(isolation_level="REPEATABLE READ")
            with conn.begin():
                # Observations in instance order, numbers only, and how many each instance
                # has, with its class: a name per observation (4·10^6 at 10^6 instances) cost
                # a dict lookup each.
                of_robot = (o.robot == robot) if robot is not None else sa.true()
                per_instance = sa.select(o.instance, sa.func.count().label("observations")).where(of_robot).group_by(o.instance).subquery()
                with _driver_rows(conn, sa.select(per_instance.c.instance, i.class_name, per_instance.c.observations)
                                  .select_from(per_instance.join(instances_table, i.name == per_instance.c.instance)).order_by(per_instance.c.instance)) as rows:
                    rows = list(rows)
                names, classes = [r[0] for r in rows], [r[1] for r in rows]
                counts = np.fromiter((r[2] for r in rows), dtype=np.int64, count=len(rows))
                with _driver_rows(conn, sa.select(o.id, o.repetition).where(of_robot).order_by(o.instance)) as rows:
                    obs = np.fromiter(rows, dtype=[("id", np.int64), ("repetition", np.int64)])
                obs_instance = np.repeat(np.arange(len(names)), counts)
                values = sa.select(m.observation_id, column, m.value).where(m.status != str(Status.FAILED), m.value.is_not(None))
                with _driver_rows(conn, values) as rows:
                    measured = np.fromiter(rows, dtype=[("observation", np.int64), ("column", np.int64), ("value", np.float64)])
        position = _positions(obs["id"], measured["observation"])
        measured = measured[position >= 0]  # a measurement of an observation not read (another robot's) is left out
        position = position[position >= 0]
        # The instances with a value, numbered in name order.
        instance = obs_instance[position]
        present = np.flatnonzero(np.bincount(instance, minlength=len(names)))
        number = np.full(len(names), -1, dtype=np.int64)
        number[present] = np.arange(len(present))
        return MeasuredColumns(
            instances=[names[n] for n in present.tolist()],
            classes=[classes[n] for n in present.tolist()],
            instance=number[instance],
            repetition=obs["repetition"][position],
            observation=measured["observation"],
            column=measured["column"],
            value=measured["value"],
        )

    def counts(self) -> dict[str, int]:
        """Row counts of every table, for reports."""
        out = {}
        with self.engine.connect() as conn:
            for table in (instances_table, observations_table, measurements_table, qualities_table, holds_table, memberships_table, runs_table):
                out[table.name] = conn.execute(sa.select(sa.func.count()).select_from(table)).scalar_one()
            out["classes"] = conn.execute(sa.select(sa.func.count(sa.distinct(instances_table.c.class_name)))).scalar_one()
        return out

    # -- knowledge -----------------------------------------------------------------------

    def replace_knowledge(self, conn: sa.Connection, *, run_id: str, qualities: list[dict], holds: Mapping[str, Mapping[str, str]], memberships: list[dict],
                          fits: list[dict] | None = None) -> None:
        """Replace the generated knowledge (inside the caller's transaction, best a
        :meth:`transaction` with ``bulk=True``).

        ``qualities`` rows: label, property, idx, centroid (list of floats);
        ``holds``: ``{instance: {property: quality}}`` (written fastest in name order);
        ``memberships`` rows: class_name, quality, proportion, count, class_size;
        ``fits`` rows: property, scaling, offset, scale, centers (lists of floats; centers
        of shape (k, d) in the scaled space, in label order).

        Raises:
            RocsError: a row that refers to an instance or a quality not stored, or a
                quality of another property; the caller's transaction then stores nothing.
        """
        take_write_lock(conn)
        quality_fits_table.create(conn, checkfirst=True)
        conn.execute(quality_fits_table.delete())
        conn.execute(memberships_table.delete())
        conn.execute(holds_table.delete())
        conn.execute(qualities_table.delete())
        if fits:
            conn.execute(
                quality_fits_table.insert(),
                [{"property": f["property"], "scaling": f["scaling"], "offset": json.dumps(list(f["offset"])), "scale": json.dumps(list(f["scale"])),
                  "centers": json.dumps([list(c) for c in f["centers"]]), "run_id": run_id} for f in fits],
            )
        if qualities:
            conn.execute(qualities_table.insert(), [{**q, "centroid": json.dumps(list(q["centroid"])), "run_id": run_id} for q in qualities])
        self._insert_holds(conn, holds)
        if memberships:
            conn.execute(memberships_table.insert(), memberships)
        if conn.dialect.name == "sqlite":
            # In a bulk transaction nothing checked these references on insert (holds are
            # checked as they are written); the tables are small.
            for table in (qualities_table, memberships_table):
                broken = conn.exec_driver_sql(f"PRAGMA foreign_key_check({table.name})").all()
                if broken:
                    raise RocsError(f"{self.location}: the knowledge base was not stored, the previous one is kept: "
                                    f"{len(broken)} {table.name} row(s) refer to rows not stored (in {broken[0][2]})")

    def _insert_holds(self, conn: sa.Connection, holds: Mapping[str, Mapping[str, str]]) -> None:
        expected = sum(map(len, holds.values()))
        try:
            if conn.dialect.name == "sqlite":
                inserted = _insert_holds_sqlite(conn, holds)
            else:
                _insert_many(conn, holds_table, ((i, p, q) for i, by_property in holds.items() for p, q in by_property.items()))
                inserted = expected
        except conn.dialect.loaded_dbapi.Error as exc:
            raise RocsError(f"{self.location}: the knowledge base was not stored, the previous one is kept: a holds row was refused ({exc})") from None
        if inserted != expected:
            raise RocsError(f"{self.location}: the knowledge base was not stored, the previous one is kept: {_refused_holds(conn, holds)}")

    def qualities(self) -> list[QualityRow]:
        q = qualities_table.c
        with self.engine.connect() as conn:
            rows = conn.execute(sa.select(qualities_table).order_by(q.property, q.idx))
            return [QualityRow(**{**r._mapping, "centroid": json.loads(r.centroid)}) for r in rows]

    def quality_fits(self) -> dict[str, QualityFitRow]:
        """``{property: QualityFitRow}`` of the last build; empty for a store built before
        fits were stored."""
        with self.engine.connect() as conn:
            if not sa.inspect(conn).has_table("quality_fits"):
                return {}
            rows = conn.execute(sa.select(quality_fits_table))
            return {r.property: QualityFitRow(r.property, r.scaling, json.loads(r.offset), json.loads(r.scale), json.loads(r.centers), r.run_id) for r in rows}

    def add_holds(self, conn: sa.Connection, holds: list[dict]) -> None:
        """Add ``{instance, property, quality}`` rows for instances the knowledge was not
        built from (inside the caller's transaction); qualities and memberships stay.

        Raises:
            RocsError: an instance already holds a quality of that property.
        """
        take_write_lock(conn)
        h = holds_table.c
        names = sorted({row["instance"] for row in holds})
        held: set[tuple[str, str]] = set()
        for chunk in _chunks(names):
            held.update((r.instance, r.property) for r in conn.execute(sa.select(h.instance, h.property).where(h.instance.in_(chunk))))
        for row in holds:
            if (row["instance"], row["property"]) in held:
                raise RocsError(f"instance {row['instance']!r} already holds a quality of {row['property']}; rebuild the knowledge base to change it")
        if holds:
            conn.execute(holds_table.insert(), holds)

    def observation_records(self, instances: Iterable[str] | None = None) -> list[ObservationRecord]:
        """The stored observations (of ``instances``, or all) as records, with every
        measurement, failed ones included: what :meth:`add_observations` takes."""
        o, i = observations_table.c, instances_table.c
        query = sa.select(observations_table, i.class_name).select_from(observations_table.join(instances_table, i.name == o.instance)).order_by(o.instance, o.repetition, o.experiment)
        if instances is not None:
            query = query.where(o.instance.in_(sorted(set(instances))))
        with self.engine.connect() as conn:
            rows = list(conn.execute(query))
            values = self._values_of_many(conn, [r.id for r in rows])
        return [
            ObservationRecord(instance=r.instance, class_name=r.class_name, repetition=r.repetition, experiment=r.experiment, backend=r.backend,
                              seed=r.seed, status=r.status, reason=r.reason, values=values[r.id], robot=r.robot, robot_hash=r.robot_hash)
            for r in rows
        ]

    def holds(self) -> list[HoldsRow]:
        return [HoldsRow(*row) for row in self.holds_tuples()]

    def holds_by_instance(self) -> dict[str, dict[str, str]]:
        """``{instance: {property: quality}}`` of every holds row, both sorted by name.

        On SQLite the database makes one JSON object of them, which one ``json.loads``
        turns into the dicts: 2.4 times faster than a tuple per row (10^7 rows at 10^6
        instances; what ``rocs serve`` waits for on start).
        """
        if self.engine.dialect.name != "sqlite":
            holds: dict[str, dict[str, str]] = {}
            for instance, prop, quality in self.holds_tuples():
                holds.setdefault(instance, {})[prop] = quality
            return holds
        with self.engine.connect() as conn:
            text = conn.exec_driver_sql(_HOLDS_AS_JSON).scalar_one()
        holds = json.loads(text) if text else {}
        # SQLite aggregates in the order the index gives (names sorted), which it does not
        # promise: checked, and sorted when it did not.
        names = list(holds)
        if any(a >= b for a, b in zip(names, names[1:])):
            holds = {name: holds[name] for name in sorted(names)}
        for name, by_property in holds.items():
            props = list(by_property)
            if any(a >= b for a, b in zip(props, props[1:])):
                holds[name] = {p: by_property[p] for p in sorted(props)}
        return holds

    def holds_tuples(self) -> Iterator[tuple[str, str, str]]:
        """``(instance, property, quality)`` of every holds row, sorted, streamed as the
        driver's tuples (10^7 rows at 10^6 instances, where a row object each cost seconds)."""
        h = holds_table.c
        with self.engine.connect() as conn, _driver_rows(conn, sa.select(h.instance, h.property, h.quality).order_by(h.instance, h.property)) as rows:
            yield from rows

    def memberships(self) -> list[MembershipRow]:
        m = memberships_table.c
        with self.engine.connect() as conn:
            return [MembershipRow(**r._mapping) for r in conn.execute(sa.select(memberships_table).order_by(m.class_name, m.quality))]

    # -- ground truth (simulating backends) --------------------------------------------

    def add_ground_truth(self, rows: Iterable[GroundTruthRow], *, conn: sa.Connection) -> int:
        """Insert ground-truth rows inside the caller's transaction; a row already stored
        with the same value is skipped, one with another value is an error. Returns the
        number inserted."""
        ground_truth_table.create(conn, checkfirst=True)
        g = ground_truth_table.c
        rows = list(rows)
        stored: dict[tuple[str, int, str], float] = {}
        for chunk in _chunks(sorted({row.instance for row in rows})):
            found = conn.execute(sa.select(g.instance, g.repetition, g.quantity, g.value).where(g.instance.in_(chunk)))
            stored.update({(r.instance, r.repetition, r.quantity): r.value for r in found})
        new: dict[tuple[str, int, str], GroundTruthRow] = {}
        for row in rows:
            key = (row.instance, row.repetition, row.quantity)
            before = stored.get(key, new[key].value if key in new else None)
            if before is None:
                new[key] = row
            elif before != row.value:
                raise RocsError(f"ground truth {row.quantity} of {row.instance} repetition {row.repetition} is stored as {before}, not {row.value}")
        if new:
            conn.execute(ground_truth_table.insert(), [asdict(row) for row in new.values()])
        return len(new)

    def ground_truth(self) -> list[GroundTruthRow]:
        """Every ground-truth row (instance, repetition, quantity, value), sorted; empty
        when no simulating backend wrote any."""
        g = ground_truth_table.c
        with self.engine.connect() as conn:
            if not sa.inspect(conn).has_table("ground_truth"):
                return []
            rows = conn.execute(sa.select(ground_truth_table).order_by(g.instance, g.repetition, g.quantity))
            return [GroundTruthRow(**r._mapping) for r in rows]


# Each instance's holds as one JSON object, unpacked by SQLite: the instance is looked up
# once for all its properties and the quality once per row, where binding three strings per
# row and the per-row foreign-key checks took most of the time of writing 10^7 rows. A row
# whose instance or quality (of that property) is not stored is not inserted: the caller
# compares the count.
_HOLDS_FROM_JSON = """
INSERT INTO holds (instance, property, quality)
SELECT i.name, q.property, q.label
FROM json_each(?) AS r CROSS JOIN instances AS i CROSS JOIN json_each(r.value) AS c CROSS JOIN qualities AS q
WHERE i.name = r.key AND q.label = c.value AND q.property = c.key
"""
_HOLDS_ONE_ROW = """
INSERT INTO holds (instance, property, quality)
SELECT i.name, q.property, q.label FROM instances AS i CROSS JOIN qualities AS q WHERE i.name = ? AND q.label = ? AND q.property = ?
"""
# Read back the same way: one JSON object of one object per instance.
_HOLDS_AS_JSON = """
SELECT json_group_object(instance, json(by_property))
FROM (SELECT instance, json_group_object(property, quality) AS by_property FROM holds GROUP BY instance ORDER BY instance)
"""
_HOLDS_PER_STATEMENT = 20_000  # instances: one JSON text of a few megabytes


def _insert_holds_sqlite(conn: sa.Connection, holds: Mapping[str, Mapping[str, str]]) -> int:
    """Insert ``holds`` ({instance: {property: quality}}) on SQLite; returns the rows inserted."""
    cursor = conn.connection.cursor()
    inserted = 0
    items = iter(holds.items())
    try:
        while chunk := dict(itertools.islice(items, _HOLDS_PER_STATEMENT)):
            text = json.dumps(chunk, ensure_ascii=False, check_circular=False)
            if "\\u0000" in text:
                # SQLite's JSON functions end a text at an escaped NUL: such names go in
                # one row at a time, through the same checks.
                cursor.executemany(_HOLDS_ONE_ROW, ((i, q, p) for i, by_property in chunk.items() for p, q in by_property.items()))
            else:
                cursor.execute(_HOLDS_FROM_JSON, (text,))
            inserted += cursor.rowcount
    finally:
        cursor.close()
    return inserted


def _refused_holds(conn: sa.Connection, holds: Mapping[str, Mapping[str, str]]) -> str:
    """What is wrong with ``holds`` whose rows were not all inserted: the first row that
    refers to an instance or a quality not stored."""
    i, q = instances_table.c, qualities_table.c
    labels = dict(conn.execute(sa.select(q.label, q.property)).all())
    names = sorted(holds)
    stored: set[str] = set()
    for chunk in _chunks(names):
        stored.update(conn.execute(sa.select(i.name).where(i.name.in_(chunk))).scalars())
    for instance in names:
        for prop, quality in holds[instance].items():
            if instance not in stored:
                return f"holds row ({instance!r}, {prop!r}, {quality!r}) is of an instance not stored"
            if quality not in labels:
                return f"holds row ({instance!r}, {prop!r}, {quality!r}) is of a quality not stored"
            if labels[quality] != prop:
                return f"holds row ({instance!r}, {prop!r}, {quality!r}): {quality!r} is a quality of {labels[quality]}, not of {prop}"
    return "holds rows were lost on insert"


def _insert_many(conn: sa.Connection, table: sa.Table, rows: Iterable[tuple]) -> None:
    """Insert ``rows`` (tuples in the table's column order, any iterable) with one driver
    executemany, inside the connection's transaction.

    SQLAlchemy's executemany builds and processes a parameter dict per row and needs a
    list, which doubled the time of writing 10^7 holds rows and held them all in memory;
    the driver's cursor takes the rows as they come. The statement is still compiled by
    SQLAlchemy for the connection's dialect, so the same code serves SQLite and PostgreSQL.
    """
    names = [c.name for c in table.columns]
    compiled = table.insert().compile(dialect=conn.dialect, column_keys=names)
    if compiled.positional:
        order = [names.index(name) for name in compiled.positiontup]
        params = rows if order == list(range(len(names))) else (tuple(r[i] for i in order) for r in rows)
    else:
        params = (dict(zip(names, r)) for r in rows)
    cursor = conn.connection.cursor()
    try:
        cursor.executemany(str(compiled), params)
    finally:
        cursor.close()


@contextmanager
def _driver_rows(conn: sa.Connection, query: sa.Select) -> Iterator[Iterator[tuple]]:
    """The rows of ``query`` as the driver's cursor: an iterator of plain tuples.

    For bulk reads of numbers and names (columns that need no result processing): a
    SQLAlchemy Row per row cost more than the query at 10^7 rows, and numpy.fromiter
    takes a cursor's rows without a Python loop. The query is compiled by SQLAlchemy for
    the connection's dialect and runs in the connection's transaction; on PostgreSQL
    through a server-side cursor, so that the client holds one batch at a time.
    """
    compiled = query.compile(dialect=conn.dialect)
    params = compiled.params
    if compiled.positional:
        params = tuple(params[name] for name in compiled.positiontup)
    if conn.dialect.name == "postgresql":
        cursor = conn.connection.cursor(name="rocs_bulk_read")
        cursor.itersize = 50_000
    else:
        cursor = conn.connection.cursor()
    try:
        cursor.execute(str(compiled), params)
        yield cursor
    finally:
        cursor.close()


def _positions(ids: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """The index in ``ids`` (distinct integers) of each of ``wanted``, -1 where absent."""
    import numpy as np

    if not len(ids) or not len(wanted):
        return np.full(len(wanted), -1, dtype=np.int64)
    low, high = int(min(ids.min(), wanted.min())), int(max(ids.max(), wanted.max()))
    if high - low < 4 * (len(ids) + len(wanted)):  # dense ids (autoincrement): one lookup table
        table = np.full(high - low + 1, -1, dtype=np.int64)
        table[ids - low] = np.arange(len(ids))
        return table[wanted - low]
    order = np.argsort(ids, kind="stable")
    at = np.minimum(np.searchsorted(ids, wanted, sorter=order), len(ids) - 1)
    return np.where(ids[order[at]] == wanted, order[at], -1)


def _chunks(items: list, size: int = 1000) -> Iterator[list]:
    """``items`` in slices short enough for one SQL ``IN (...)`` list."""
    for start in range(0, len(items), size):
        yield items[start : start + size]


def _changed(rec: ObservationRecord) -> RocsError:
    return RocsError(
        f"observation {rec.instance} repetition {rec.repetition} ({rec.experiment}) is already stored "
        "with different values; refusing to overwrite it"
    )


def _same_values(a: dict, b: dict) -> bool:
    if a.keys() != b.keys():
        return False
    for key, (va, sa_, ra) in a.items():
        vb, sb, rb = b[key]
        if sa_ != sb or ra != rb:
            return False
        if (va is None) != (vb is None):
            return False
        if va is not None and va != vb:
            return False
    return True


def _sqlite_begin(conn: sa.Connection) -> None:
    options = conn.get_execution_options()
    if options.get("rocs_bulk"):
        # Only outside a transaction does SQLite take this; Store.transaction(bulk=True) sets it back.
        conn.exec_driver_sql("PRAGMA foreign_keys=OFF")
    conn.exec_driver_sql("BEGIN IMMEDIATE" if options.get("rocs_writer") else "BEGIN")


RECOVERY = (
    "to recover, restore the run directory from a backup, or import its data again into a new run directory "
    "(sqlite3 store.sqlite .recover | sqlite3 recovered.sqlite salvages what is readable)"
)


def _check_store_path(path: Path, create: bool) -> None:
    parent = path.parent
    if parent.exists() and not parent.is_dir():
        raise RocsError(f"{parent}: is a file, expected a run directory (give a directory, or a path that does not exist yet)")
    if path.exists() and not path.is_file():
        raise RocsError(f"{path}: not a file; a run directory's store is a regular file {STORE_FILE}")


def _writable(path: Path) -> bool:
    # A WAL store's writer also creates store.sqlite-wal and -shm beside it.
    return os.access(path, os.W_OK) and os.access(path.parent, os.W_OK | os.X_OK)


def _sqlite_pragmas(dbapi_conn, _record) -> None:
    dbapi_conn.isolation_level = None  # BEGIN is emitted by the "begin" listener
    cursor = dbapi_conn.cursor()
    # No journal_mode here: it writes, and a store only being read must stay unchanged.
    cursor.execute("PRAGMA foreign_keys=ON")
    cursor.execute("PRAGMA synchronous=NORMAL")
    # Up to 256 MB of page cache (the default is 2 MB): replacing 10^7 holds rows spilled
    # the cache on every batch and took a third longer.
    cursor.execute("PRAGMA cache_size=-262144")
    cursor.close()


__all__ = [
    "SCHEMA_VERSION",
    "REAL_ROBOT",
    "STORE_FILE",
    "GroundTruthRow",
    "HoldsRow",
    "MeasuredColumns",
    "MeasurementRow",
    "MembershipRow",
    "ObservationRecord",
    "ObservationRow",
    "QualityFitRow",
    "QualityRow",
    "RunInfo",
    "Store",
    "store_url",
    "versions",
]
