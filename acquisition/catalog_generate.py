"""Generated catalogs: new instances sampled from the class distributions of a catalog.

A class's distribution is learned from the instances the catalog lists for it:

- instances are grouped by their discrete parameters (a cup with a handle and one without
  are different shapes), and a group is drawn with its frequency in the class;
- the continuous parameters of the group follow a multivariate normal, in log space for
  parameters that are positive in every listed instance (sizes, masses, stiffnesses span
  decades and are never negative), with each parameter's listed spread and the listed
  correlations (shrunk by 5 % toward independence, so that a class with fewer instances
  than parameters still has a proper distribution): what goes together in the listed
  instances (a bigger box is heavier) goes together in the drawn ones;
- parameters equal in every listed instance stay equal (a ball's length, width and height
  are its diameter), constants stay constant;
- a draw is kept only within the listed range widened by a quarter of its width on each
  side, in the same space, and only when it is a valid instance of the twin's catalog; so
  no class gets a 3 m cup or a vessel without a floor.

Every instance has its own random stream, seeded by ``(seed, class, number)``: instance
``cup_7`` is the same in a catalog of 10 cups and in one of 10^4, and a class's instances do
not depend on which other classes are generated.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from pydantic import ValidationError

from acquisition.twin.catalog import Catalog, ClassSpec, InstanceSpec, load_catalog
from rocs.core.errors import RocsError

# A draw outside the listed range widened by this share of the range (each side) is redrawn.
RANGE_MARGIN = 0.25
# Draws per instance before giving up: valid draws are common, so hitting this means the
# class's listed instances do not describe a distribution (say, contradictory parameters).
MAX_DRAWS = 1000
SIGNIFICANT_DIGITS = 6
# Share of each listed correlation given up for independence (see _fit_group).
CORRELATION_SHRINKAGE = 0.05


@dataclass(frozen=True)
class _Column:
    """One continuous scalar of an instance: a float field, or one element of a tuple field."""

    field: str
    index: int | None  # element of a tuple field, None for a scalar field


@dataclass
class _GroupModel:
    """The continuous distribution of one discrete group of a class."""

    discrete: dict[str, object]
    weight: int
    columns: list[_Column]  # sampled (varying, untied) columns
    log: np.ndarray  # bool per sampled column: sampled in log space
    mean: np.ndarray
    cov: np.ndarray
    low: np.ndarray
    high: np.ndarray
    constants: dict[_Column, float]
    ties: dict[_Column, _Column]  # column -> the sampled or constant column it equals


def _field_kinds() -> tuple[list[str], list[str], dict[str, int]]:
    """InstanceSpec's fields as (float fields, discrete fields, tuple fields with lengths)."""
    floats, discrete, tuples = [], [], {}
    unknown = None
    for name, info in InstanceSpec.model_fields.items():
        if name == "name":
            continue
        ann = info.annotation
        origin = getattr(ann, "__origin__", None)
        if ann is float:
            floats.append(name)
        elif origin is tuple and all(a is float for a in ann.__args__):
            tuples[name] = len(ann.__args__)
        elif ann in (bool, int, str):
            discrete.append(name)
        else:
            unknown = name
    if unknown is not None:
        raise RocsError(f"catalog field {unknown!r} has a type the generator cannot sample ({InstanceSpec.model_fields[unknown].annotation})")
    return floats, discrete, tuples


def _value(inst: InstanceSpec, col: _Column) -> float:
    v = getattr(inst, col.field)
    return float(v if col.index is None else v[col.index])


def _fit_group(members: list[InstanceSpec], pool: list[InstanceSpec], discrete: dict, columns: list[_Column]) -> _GroupModel:
    """Fit a group's distribution; a group too small to have one borrows its class's."""
    basis = members if len(members) >= 2 else pool
    data = np.array([[_value(i, c) for c in columns] for i in basis])
    constants: dict[_Column, float] = {}
    ties: dict[_Column, _Column] = {}
    sampled: list[int] = []
    for j, col in enumerate(columns):
        if np.all(data[:, j] == data[0, j]):
            constants[col] = float(data[0, j])
            continue
        twin = next((columns[k] for k in sampled if np.array_equal(data[:, k], data[:, j])), None)
        if twin is not None:
            ties[col] = twin
            continue
        sampled.append(j)
    x = data[:, sampled]
    log = np.all(x > 0, axis=0) if sampled else np.zeros(0, dtype=bool)
    z = np.where(log, np.log(np.where(x > 0, x, 1.0)), x)
    if sampled:
        sd = z.std(axis=0, ddof=1)
        corr = np.corrcoef(z, rowvar=False) if len(sampled) > 1 else np.ones((1, 1))
        # A little shrinkage toward independence keeps the correlation matrix invertible
        # when a class lists fewer instances than it has parameters; the variances stay.
        corr = (1 - CORRELATION_SHRINKAGE) * corr + CORRELATION_SHRINKAGE * np.eye(len(sampled))
        mean, cov = z.mean(axis=0), corr * np.outer(sd, sd)
        lo, hi = z.min(axis=0), z.max(axis=0)
    else:
        mean, cov, lo, hi = np.zeros(0), np.zeros((0, 0)), np.zeros(0), np.zeros(0)
    margin = RANGE_MARGIN * (hi - lo)
    return _GroupModel(discrete, len(members), [columns[j] for j in sampled], log, mean, cov, lo - margin, hi + margin, constants, ties)


@dataclass
class ClassModel:
    """The distribution of one class, learned from its listed instances."""

    name: str
    spec: ClassSpec
    groups: list[_GroupModel]

    def sample(self, number: int, seed: int) -> InstanceSpec:
        """Instance ``<class>_<number>``, drawn from its own stream ``(seed, class, number)``."""
        rng = np.random.default_rng([seed, zlib.crc32(self.name.encode()), number])
        weights = np.array([g.weight for g in self.groups], dtype=float)
        for _ in range(MAX_DRAWS):
            group = self.groups[rng.choice(len(self.groups), p=weights / weights.sum())]
            if group.columns:
                z = rng.multivariate_normal(group.mean, group.cov, method="cholesky")
                if np.any(z < group.low) or np.any(z > group.high):
                    continue
                x = np.where(group.log, np.exp(z), z)
            else:
                x = np.zeros(0)
            values = {c: _round(float(v)) for c, v in zip(group.columns, x)}
            values.update(group.constants)
            for col, twin in group.ties.items():
                values[col] = values[twin]
            inst = self._build(number, group.discrete, values)
            if inst is not None:
                return inst
        raise RocsError(f"class {self.name!r}: no valid instance in {MAX_DRAWS} draws; its listed instances do not describe a usable distribution")

    def _build(self, number: int, discrete: dict, values: dict[_Column, float]) -> InstanceSpec | None:
        fields: dict[str, object] = {"name": f"{self.name}_{number}", **discrete}
        tuples: dict[str, dict[int, float]] = {}
        for col, v in values.items():
            if col.index is None:
                fields[col.field] = v
            else:
                tuples.setdefault(col.field, {})[col.index] = v
        for name, elements in tuples.items():
            fields[name] = tuple(elements[i] for i in sorted(elements))
        try:
            inst = InstanceSpec(**fields)
            # The class-level rules (vessel floor below the rim, ...) live on Catalog.
            Catalog(classes={self.name: self.spec.model_copy(update={"instances": [inst]})})
        except ValidationError:
            return None
        return inst


def _round(value: float) -> float:
    # Six significant digits: 0.1 mm on a 1 m object, far below the twin's placement error.
    return float(f"{value:.{SIGNIFICANT_DIGITS}g}")


def fit_class(name: str, spec: ClassSpec) -> ClassModel:
    """Learn a class's distribution from the instances the catalog lists for it.

    Raises:
        RocsError: when the class lists fewer than two instances (no distribution).
    """
    if len(spec.instances) < 2:
        raise RocsError(f"class {name!r} lists {len(spec.instances)} instance(s); at least 2 are needed to sample new ones")
    floats, discrete_fields, tuples = _field_kinds()
    columns = [_Column(f, None) for f in floats] + [_Column(f, i) for f, n in tuples.items() for i in range(n)]
    groups: dict[tuple, list[InstanceSpec]] = {}
    for inst in spec.instances:
        groups.setdefault(tuple(getattr(inst, f) for f in discrete_fields), []).append(inst)
    models = [_fit_group(members, spec.instances, dict(zip(discrete_fields, key)), columns) for key, members in sorted(groups.items(), key=lambda kv: repr(kv[0]))]
    return ClassModel(name, spec, models)


def generate_catalog(source: Catalog, classes: int, instances: int, seed: int, source_name: str = "") -> Catalog:
    """A catalog of ``instances`` new instances for each of the first ``classes`` classes.

    Raises:
        RocsError: for more classes than the source has, or fewer than one instance.
    """
    names = list(source.classes)
    if classes < 1 or classes > len(names):
        raise RocsError(f"--classes {classes}: the catalog {source_name or ''} has {len(names)} classes ({', '.join(names)})".replace("  ", " "))
    if instances < 1:
        raise RocsError(f"--instances {instances}: expected at least 1 instance per class")
    out = {}
    for name in names[:classes]:
        model = fit_class(name, source.classes[name])
        out[name] = source.classes[name].model_copy(update={"instances": [model.sample(n, seed) for n in range(1, instances + 1)]})
    description = f"generated by rocs catalog generate from {source_name or 'a catalog'}: {classes} classes, {instances} instances each, seed {seed}"
    return Catalog(description=description, classes=out)


def write_catalog(catalog: Catalog, out: Path) -> None:
    """Write a catalog as YAML that :func:`load_catalog` reads back to the same values."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    data = catalog.model_dump(mode="json")
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    text = yaml.dump(data, Dumper=dumper, sort_keys=False, default_flow_style=None, width=120)
    out.write_text(text, encoding="utf-8")


def summary(catalog: Catalog) -> dict:
    """Per-class instance counts and parameter ranges, for the report."""
    per_class = {}
    for name, spec in catalog.classes.items():
        sizes = np.array([i.size for i in spec.instances])
        masses = np.array([i.mass for i in spec.instances])
        per_class[name] = {
            "instances": len(spec.instances),
            "size_min_m": [float(v) for v in sizes.min(axis=0)],
            "size_max_m": [float(v) for v in sizes.max(axis=0)],
            "mass_range_kg": [float(masses.min()), float(masses.max())],
        }
    return {"classes": len(catalog.classes), "instances": sum(c["instances"] for c in per_class.values()), "per_class": per_class}


__all__ = ["ClassModel", "fit_class", "generate_catalog", "load_catalog", "summary", "write_catalog"]
