"""Listing the runs of a store and removing one, with everything it wrote.

A bad import (values that should never have been stored) must not poison a store for
good: removing its run takes out its observations and measurements, the instances left
with none, their ground truth, and the generated knowledge, which was computed from them
(``rocs build-kb`` makes it again). One transaction: a failure leaves the store as it was.
"""

from __future__ import annotations

import sqlalchemy as sa

from rocs.core.errors import RocsError
from rocs.store import (
    Store,
    ground_truth_table,
    holds_table,
    instances_table,
    measurements_table,
    memberships_table,
    observations_table,
    qualities_table,
    runs_table,
)
from rocs.store_postgres import take_write_lock


def list_runs(store: Store) -> list[dict]:
    """Every run with the number of observations it stored and the qualities it made."""
    o, q = observations_table.c, qualities_table.c
    with store.engine.connect() as conn:
        observations = dict(conn.execute(sa.select(o.run_id, sa.func.count()).group_by(o.run_id)).all())
        qualities = dict(conn.execute(sa.select(q.run_id, sa.func.count()).group_by(q.run_id)).all())
    return [
        {"id": r.id, "kind": r.kind, "started_at": r.started_at, "observations": observations.get(r.id, 0),
         "qualities": qualities.get(r.id, 0), "source": r.details.get("source")}
        for r in store.runs()
    ]


def remove_run(store: Store, run_id: str) -> dict:
    """Remove run ``run_id`` and what it stored; return what was removed.

    Raises:
        RocsError: for a run the store does not have.
    """
    o, m, i = observations_table.c, measurements_table.c, instances_table.c
    with store.transaction() as conn:
        take_write_lock(conn)
        known = [r for (r,) in conn.execute(sa.select(runs_table.c.id).order_by(runs_table.c.id))]
        if run_id not in known:
            raise RocsError(f"run {run_id!r} is not in {store.location}; its runs are {', '.join(known) or 'none'} (rocs runs list)")
        obs_ids = [r for (r,) in conn.execute(sa.select(o.id).where(o.run_id == run_id))]
        touched = sorted({r for (r,) in conn.execute(sa.select(o.instance).where(o.run_id == run_id).distinct())})
        measurements = 0
        for chunk in _chunks(obs_ids):
            measurements += conn.execute(measurements_table.delete().where(m.observation_id.in_(chunk))).rowcount
        conn.execute(observations_table.delete().where(o.run_id == run_id))
        made_knowledge = conn.execute(sa.select(sa.func.count()).select_from(qualities_table).where(qualities_table.c.run_id == run_id)).scalar_one()
        has_knowledge = conn.execute(sa.select(sa.func.count()).select_from(qualities_table)).scalar_one()
        knowledge_cleared = bool(has_knowledge and (made_knowledge or obs_ids))
        if knowledge_cleared:
            conn.execute(memberships_table.delete())
            conn.execute(holds_table.delete())
            conn.execute(qualities_table.delete())
        still_observed = set()
        for chunk in _chunks(touched):
            still_observed |= {r for (r,) in conn.execute(sa.select(o.instance).where(o.instance.in_(chunk)).distinct())}
        orphans = [name for name in touched if name not in still_observed]
        has_truth = sa.inspect(conn).has_table(ground_truth_table.name)
        for chunk in _chunks(orphans):
            if has_truth:
                conn.execute(ground_truth_table.delete().where(ground_truth_table.c.instance.in_(chunk)))
            conn.execute(holds_table.delete().where(holds_table.c.instance.in_(chunk)))
            conn.execute(instances_table.delete().where(i.name.in_(chunk)))
        conn.execute(runs_table.delete().where(runs_table.c.id == run_id))
    return {
        "run_id": run_id,
        "observations": len(obs_ids),
        "measurements": measurements,
        "instances": len(orphans),
        "knowledge_cleared": knowledge_cleared,
    }


def _chunks(items: list, size: int = 1000):
    for start in range(0, len(items), size):
        yield items[start : start + size]
