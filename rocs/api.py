"""The Python API: one handle on a built knowledge base, shared by the CLI, the HTTP server
(``rocs serve``) and planners.

Open a run directory or a store URL once, then ask::

    import rocs.api

    with rocs.api.open("runs/real") as kb:
        answer = kb.substitute("tray", ["plate", "book", "ball"])
        answer.substitute            # 'book'
        answer.to_json()             # the object `rocs substitute --json` prints

Every answer is a frozen dataclass with ``to_json()``; substitution and ASP queries return
the reasoning layer's own :class:`~reasoning.substitution.Substitution` and
:class:`~reasoning.query.QueryResult`, so the CLI's ``--json``, the server's responses and a
planner's objects are one value and cannot drift. This module is the one place the
interfaces reach the library through: a new question (a task-aware option, a new export)
is added here once.

Errors are :class:`~rocs.core.errors.RocsError` with a message naming what was wrong.
"""

from __future__ import annotations

import io
import tempfile
import threading
import zipfile
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import ClassVar

from rocs.config import DEFAULT_CONFIG, RocsConfig, load_config
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase, Membership, Quality, load_kb
from rocs.properties import KNOWLEDGE
from rocs.store import Store

# The run kind whose id names a knowledge base build; a new one means new knowledge.
BUILD_KIND = "build-kb"
# Previews that `rocs acquire --preview` writes, per instance and repetition (rocs.pipeline).
PREVIEW_DIR = "preview"

# What a download of each export format is called; formats that write several files (a
# directory, or a file and its provenance) are downloaded as a zip of them.
EXPORT_FILES = {"asp": "kb.lp", "ttl": "kb.ttl", "nt": "kb.nt", "jsonld": "kb.jsonld", "owl": "kb.owl", "tuples": "kb.csv", "rocs-json": "rocs-json", "rocs-csv": "rocs-csv"}
MEDIA_TYPES = {
    ".lp": "text/plain; charset=utf-8",
    ".ttl": "text/turtle; charset=utf-8",
    ".nt": "application/n-triples; charset=utf-8",
    ".jsonld": "application/ld+json",
    ".owl": "application/rdf+xml",
    ".csv": "text/csv; charset=utf-8",
    ".zip": "application/zip",
}


class NotFound(RocsError):
    """The name asked about is no class, instance, preview or export format of the KB."""


def _plain(value):
    """Dataclass fields as JSON values: rows by their own ``to_json``, tuples as lists,
    recursively."""
    if isinstance(value, _Json):
        return value.to_json()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


class _Json:
    # JSON keys in this order when set (an extended knowledge row adds its field last, and
    # the server's clients read the keys in the order they have always had)
    json_order: ClassVar[tuple[str, ...]] = ()

    def to_json(self) -> dict:
        names = self.json_order or tuple(f.name for f in fields(self))
        return {name: _plain(getattr(self, name)) for name in names}


def _fields_of(row) -> dict:
    """A dataclass row's fields by name: what an extending row is made from."""
    return {f.name: getattr(row, f.name) for f in fields(row)}


@dataclass(frozen=True)
class QualityInfo(Quality, _Json):
    """A :class:`~rocs.knowledge.Quality` of the KB with its property's dimensions.

    Attributes:
        label: ``<property>_<index>``.
        property: the property it is a quality of.
        index: rank among the property's qualities (0 = lowest centroid).
        centroid: the cluster centre, one value per dimension, in the property's units.
        dimensions: the property's dimensions, in order.
    """

    dimensions: tuple[str, ...]
    json_order: ClassVar[tuple[str, ...]] = ("label", "property", "index", "dimensions", "centroid")

    @classmethod
    def of(cls, quality: Quality) -> "QualityInfo":
        row = _fields_of(quality) | {"centroid": tuple(quality.centroid)}
        return cls(**row, dimensions=tuple(KNOWLEDGE[quality.property].dimensions))


@dataclass(frozen=True)
class MembershipInfo(Membership, _Json):
    """A :class:`~rocs.knowledge.Membership` (``proportion = count / class_size`` of a
    class's instances that hold ``quality``) with the property of the quality."""

    property: str
    json_order: ClassVar[tuple[str, ...]] = ("class_name", "quality", "property", "proportion", "count", "class_size")

    @classmethod
    def of(cls, membership: Membership, prop: str) -> "MembershipInfo":
        return cls(**_fields_of(membership), property=prop)


@dataclass(frozen=True)
class ClassSummary(_Json):
    """A class and how many observed instances it has."""

    name: str
    instances: int


@dataclass(frozen=True)
class ClassInfo(_Json):
    """A class: its instances and its memberships, by property in canonical order and by
    quality index (qualities no instance holds are absent: membership 0)."""

    name: str
    instances: tuple[str, ...]
    memberships: tuple[MembershipInfo, ...]


@dataclass(frozen=True)
class MeasurementInfo(_Json):
    """One measured value of one repetition.

    Attributes:
        repetition: the repetition number.
        experiment: the experiment that measured it (visual, rigidity, roughness, weight).
        property, dimension: what was measured.
        value: the value in the property's units (``None`` for a failed measurement).
        status: ``ok``, ``sanitized`` or ``failed``; ``reason`` says why when not ``ok``.
    """

    repetition: int
    experiment: str
    property: str
    dimension: str
    value: float | None
    status: str
    reason: str


@dataclass(frozen=True)
class ObservationInfo(_Json):
    """Provenance of one experiment on the instance: which backend and seed, which run."""

    repetition: int
    experiment: str
    backend: str
    seed: int | None
    status: str
    reason: str
    run_id: str


@dataclass(frozen=True)
class InstanceInfo(_Json):
    """An observed instance.

    Attributes:
        name, class_name: the instance and its class.
        qualities: ``{property: quality}`` it holds, in canonical property order.
        measurements: every stored value, failed ones too, by repetition.
        observations: one per (repetition, experiment), with its provenance.
        previews: file names under the run directory's ``preview/`` (``--preview``).
    """

    name: str
    class_name: str
    qualities: dict[str, str]
    measurements: tuple[MeasurementInfo, ...]
    observations: tuple[ObservationInfo, ...]
    previews: tuple[str, ...] = ()


@dataclass(frozen=True)
class Export:
    """An export as a download: its file name, media type and bytes."""

    filename: str
    media_type: str
    data: bytes = field(repr=False)


def _config(config: RocsConfig | Path | str | None) -> RocsConfig:
    if isinstance(config, RocsConfig):
        return config
    if config is None:
        # A planner may run anywhere: without config/rocs.yaml at hand, the defaults.
        return load_config(DEFAULT_CONFIG) if DEFAULT_CONFIG.is_file() else RocsConfig()
    return load_config(Path(config))


class KBHandle:
    """An opened knowledge base: the KB loaded once, the store kept open for lookups.

    Use :func:`open`. Thread-safe for reading: the KB is not changed after opening, and
    the SPARQL store is built once, on first use.

    Attributes:
        location: the run directory or store URL it was opened from.
        config: the configuration (substitution weights and tasks, the export base IRI).
        kb: the :class:`~rocs.knowledge.KnowledgeBase` as loaded.
        build_id: the id of the ``build-kb`` run that made it (``None`` for a KB written
            without one).
    """

    def __init__(self, location: Path | str, config: RocsConfig | Path | str | None = None, *, prepare_after: int = 2):
        self.location = location
        self.config = _config(config)
        self._store = Store(location)
        try:
            # The build id first: a rebuild committing between the two reads then shows as
            # a newer id at the next check, never as an old id on new knowledge.
            self.build_id = self._store.latest_run_id(BUILD_KIND)
            self.kb: KnowledgeBase = load_kb(self._store)
        except BaseException:
            self._store.close()
            raise
        self._sparql = None
        self._sparql_lock = threading.Lock()
        self._exports: dict[str, Export] = {}
        self._prepare_after = prepare_after
        self._substitution = None
        self._substitution_lock = threading.Lock()

    # -- lifetime ---------------------------------------------------------------------

    def close(self) -> None:
        self._store.close()

    def __enter__(self) -> "KBHandle":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def current_build_id(self) -> str | None:
        """The store's latest build id now (one small query): differs from
        :attr:`build_id` once the knowledge was rebuilt."""
        return self._store.latest_run_id(BUILD_KIND)

    @property
    def provenance(self) -> dict:
        return self.kb.provenance

    # -- reading ----------------------------------------------------------------------

    def classes(self) -> list[ClassSummary]:
        counts: dict[str, int] = {}
        for cls in self.kb.instances.values():
            counts[cls] = counts.get(cls, 0) + 1
        return [ClassSummary(c, counts.get(c, 0)) for c in sorted(set(counts) | set(self.kb.memberships))]

    def qualities(self, prop: str | None = None) -> list[QualityInfo]:
        """Every quality (of one property when given), in property and index order."""
        if prop is not None and prop not in self.kb.properties:
            raise NotFound(f"unknown property {prop!r}; properties of this KB: {', '.join(self.kb.properties)}")
        props = [prop] if prop is not None else self.kb.properties
        return [QualityInfo.of(q) for p in props for q in self.kb.qualities_of(p)]

    def memberships(self, class_name: str | None = None) -> list[MembershipInfo]:
        """Memberships (of one class when given), by class, property and quality index."""
        if class_name is not None and class_name not in self.kb.memberships:
            raise NotFound(f"unknown class {class_name!r}; known classes: {', '.join(self.kb.classes)}")
        names = [class_name] if class_name is not None else sorted(self.kb.memberships)
        order = {q.label: n for n, q in enumerate(self.qualities())}
        out = []
        for cls in names:
            for label, m in sorted(self.kb.memberships[cls].items(), key=lambda kv: order.get(kv[0], len(order))):
                out.append(MembershipInfo.of(m, self.kb.qualities[label].property))
        return out

    def class_info(self, name: str) -> ClassInfo:
        if name not in self.kb.memberships:
            raise NotFound(f"unknown class {name!r}; known classes: {', '.join(self.kb.classes)}")
        return ClassInfo(name, tuple(sorted(self.kb.instances_of(name))), tuple(self.memberships(name)))

    def instances(self, class_name: str | None = None) -> list[str]:
        if class_name is not None:
            return sorted(self.class_info(class_name).instances)
        return sorted(self.kb.holds)

    def instance(self, name: str) -> InstanceInfo:
        """An instance's qualities, every measurement by repetition, and provenance."""
        if name not in self.kb.holds:
            examples = ", ".join(sorted(self.kb.holds)[:3])
            raise NotFound(f"unknown instance {name!r}; instances are named like {examples}")
        held = self.kb.holds[name]
        measurements = tuple(
            MeasurementInfo(r.repetition, r.experiment, r.property, r.dimension, r.value, str(r.status), r.reason or "")
            for r in self._store.measurements(include_failed=True, instance=name)
        )
        observations = tuple(
            ObservationInfo(r.repetition, r.experiment, r.backend, r.seed, str(r.status), r.reason or "", r.run_id)
            for r in self._store.observations(instance=name)
        )
        return InstanceInfo(name, self.kb.instances[name], {p: held[p] for p in KNOWLEDGE if p in held}, measurements, observations, self._previews(name))

    def _previews(self, name: str) -> tuple[str, ...]:
        folder = self.preview_dir()
        if folder is None:
            return ()
        # `<instance>_r<repetition>_<view>.png`; instance names contain underscores, so the
        # repetition marker right after the name is what tells cup_1 from cup_10.
        prefix = f"{name}_r"
        return tuple(sorted(p.name for p in folder.glob("*.png") if p.name.startswith(prefix) and p.name[len(prefix):].split("_", 1)[0].isdigit()))

    def preview_dir(self) -> Path | None:
        """The run directory's ``preview/`` folder, or ``None`` (a store URL has none)."""
        if "://" in str(self.location):
            return None
        folder = Path(self.location) / PREVIEW_DIR
        return folder if folder.is_dir() else None

    def preview(self, instance: str, filename: str) -> bytes:
        """The bytes of one of :attr:`InstanceInfo.previews`; any other name is refused
        (the name is looked up in the listing, never joined onto a path as given)."""
        if filename not in self._previews(instance):
            raise NotFound(f"no preview {filename!r} of instance {instance!r}")
        return (self.preview_dir() / filename).read_bytes()

    # -- reasoning --------------------------------------------------------------------

    @property
    def substitution(self):
        """The :class:`reasoning.prepared.PreparedSubstitution` of this KB (made on first
        use: clingo is imported only by what reasons)."""
        if self._substitution is not None:
            return self._substitution
        with self._substitution_lock:
            if self._substitution is None:
                from reasoning.prepared import PreparedSubstitution

                self._substitution = PreparedSubstitution(
                    self.kb, self.config.substitution, self.config.tasks, time_limit=self.config.limits.query_seconds, prepare_after=self._prepare_after
                )
            return self._substitution

    def substitute(self, missing: str, available, task: str | None = None):
        """Rank the available objects as substitutes for the missing tool (clingo).

        Args:
            missing: the missing tool, a class.
            available: names of available classes or observed instances.
            task: a task of the configuration's ``tasks`` or ``substitution.tasks``, or
                ``None``.

        The first questions on a missing tool and task are answered one-shot; from the
        ``prepare_after``-th on (:func:`open`), by one solve on a program ground once
        (:mod:`reasoning.prepared`), with the same answer.

        Returns:
            :class:`reasoning.substitution.Substitution`; ``to_json()`` is what
            ``rocs substitute --json`` prints.
        """
        return self.substitution.substitute(missing, available, task=task)

    def query(self, program: Path | str, *, available=(), consts: dict[str, str] | None = None, max_models: int = 0, time_limit: float | None = None, name: str = "<query>"):
        """Run an ASP program with the KB facts (see :func:`reasoning.query.run_query`).

        ``program`` is a ``.lp`` path or program text; ``time_limit`` bounds the search in
        seconds (grounding is not interruptible: :mod:`rocs.server` runs untrusted
        programs in a worker process it can stop).
        """
        from reasoning.query import run_query

        return run_query(self.kb, program, available=available, consts=consts, max_models=max_models, name=name, time_limit=time_limit)

    def sparql(self, query: str, *, max_rows: int = 10_000):
        """Run a read-only SPARQL 1.1 query over the KB's RDF graph (built on first use).

        Returns:
            :class:`rocs.sparql_engine.SparqlResult`; ``to_json()`` is SPARQL 1.1 Query
            Results JSON.
        """
        return self.sparql_engine().query(query, max_rows=max_rows)

    def sparql_engine(self):
        """The Oxigraph store of the KB's graph, built once."""
        with self._sparql_lock:
            if self._sparql is None:
                from rocs.sparql_engine import SparqlEngine

                self._sparql = SparqlEngine(self.kb, self.config.export.base_iri)
            return self._sparql

    # -- exports ----------------------------------------------------------------------

    def export(self, fmt: str) -> Export:
        """One export format as a download, the bytes ``rocs export FMT`` writes (with
        the default options); several files come as one zip. Kept once made."""
        from kb_exporters import EXPORTERS, ExportOptions, ExportSource

        if fmt not in EXPORTERS:
            raise NotFound(f"unknown export format {fmt!r}; expected one of {', '.join(sorted(EXPORTERS))}")
        if fmt in self._exports:
            return self._exports[fmt]
        options = ExportOptions(base_iri=self.config.export.base_iri)
        with tempfile.TemporaryDirectory(prefix="rocs-export-") as tmp:
            out = Path(tmp) / EXPORT_FILES[fmt]
            EXPORTERS[fmt].export(ExportSource(self._store, self.kb), out, options)
            files = sorted(p for p in Path(tmp).rglob("*") if p.is_file())
            if len(files) == 1:
                export = Export(files[0].name, MEDIA_TYPES.get(files[0].suffix, "application/octet-stream"), files[0].read_bytes())
            else:
                export = Export(f"{out.stem}.zip", MEDIA_TYPES[".zip"], _zip(files, Path(tmp)))
        self._exports[fmt] = export
        return export


def _zip(files: list[Path], root: Path) -> bytes:
    """The files as a zip with fixed dates, so the same export gives the same bytes."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in files:
            info = zipfile.ZipInfo(str(path.relative_to(root)), date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, path.read_bytes())
    return buffer.getvalue()


def open(location: Path | str, *, config: RocsConfig | Path | str | None = None, prepare_after: int = 2) -> KBHandle:  # noqa: A001 - rocs.api.open reads as intended
    """Open the knowledge base of a run directory or a store URL.

    Args:
        location: a run directory (its ``store.sqlite``) or an SQLAlchemy URL.
        config: the configuration (a :class:`~rocs.config.RocsConfig` or a YAML path);
            when ``None``, ``config/rocs.yaml`` of the working directory if there is one,
            else the built-in defaults.
        prepare_after: substitution questions on one missing tool and task answered
            one-shot before its program is ground once for all the later ones (1: at
            once; a single question is cheaper one-shot, a planner's loop prepared).

    Raises:
        RocsError: no store there, or no knowledge base built yet.
    """
    return KBHandle(location, config, prepare_after=prepare_after)


__all__ = [
    "ClassInfo",
    "ClassSummary",
    "Export",
    "InstanceInfo",
    "KBHandle",
    "MeasurementInfo",
    "MembershipInfo",
    "NotFound",
    "ObservationInfo",
    "QualityInfo",
    "open",
]
