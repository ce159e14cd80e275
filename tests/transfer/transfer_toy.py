"""A toy second robot for transfer tests: a copy of a run with every value passed through a
monotone function of the tests' choosing. Only a mapping test: these are not measurements
of any robot."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from rocs.core.records import MeasuredValue, ObservationRecord
from rocs.properties import KNOWLEDGE
from rocs.store import Store


def physical_of(prop: str, dim: str) -> tuple[str, str, int]:
    """The physical (property, dimension) a dimension is made of, and its sign."""
    definition = KNOWLEDGE[prop]
    if not definition.composition:
        return prop, dim, 1
    return definition.composition[definition.dimensions.index(dim)]


def distorted_copy(src: Path, dst: Path, distort: dict[tuple[str, str], Callable[[float], float]], *, drop: set[str] = frozenset()) -> Path:
    """Copy ``src``'s observations into a new store at ``dst``, each value of a physical
    ``(property, dimension)`` in ``distort`` passed through its function (functional
    dimensions follow their physical one, negation included); instances in ``drop`` are
    left out."""
    records: dict[tuple, ObservationRecord] = {}
    with Store(src) as store:
        obs = {(o.instance, o.repetition, o.experiment): o for o in store.observations()}
        values: dict[tuple, dict] = {}
        classes = {}
        for row in store.measurements(include_failed=True):
            if row.instance in drop:
                continue
            classes[row.instance] = row.class_name
            value = row.value
            if value is not None:
                prop, dim, sign = physical_of(row.property, row.dimension)
                f = distort.get((prop, dim))
                if f is not None:
                    value = sign * f(sign * value)
            values.setdefault((row.instance, row.repetition, row.experiment), {})[(row.property, row.dimension)] = MeasuredValue(value, row.status, row.reason)
    for key, vals in values.items():
        o = obs[key]
        records[key] = ObservationRecord(o.instance, classes[o.instance], o.repetition, o.experiment, "toy", o.seed, o.status, o.reason, vals)
    with Store(dst, create=True) as out, out.transaction() as conn:
        run_id = out.begin_run(conn, "import-rocs", config={}, config_hash="toy", seeds={})
        out.add_observations(records.values(), run_id=run_id, conn=conn)
    return dst
