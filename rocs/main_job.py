"""The main job, as users run it: acquire on the twin, extract, build the KB, export it in
every format, run the substitution experiment and write the report.

Every step reads what the previous one stored, so an interrupted job started again resumes
acquisition where it stopped (the store skips what is done) and redoes the cheap steps.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from rocs.config import RocsConfig
from rocs.core.errors import RocsError
from rocs.knowledge import build_kb, instance_values
from rocs.store import Store

# Where each format goes inside RUN_DIR/exports.
EXPORT_TARGETS = {
    "asp": "kb.lp",
    "ttl": "kb.ttl",
    "nt": "kb.nt",
    "jsonld": "kb.jsonld",
    "owl": "kb.owl",
    "tuples": "tuples.csv",
    "rocs-json": "rocs-json",
    "rocs-csv": "rocs-csv",
}


def default_run_dir(profile: str) -> Path:
    return Path("runs") / profile


def run_main_job(
    cfg: RocsConfig,
    profile: str,
    run_dir: Path,
    *,
    workers: int | None = None,
    on_acquired: Callable | None = None,
    on_step: Callable[[str], None] | None = None,
    report: bool = True,
) -> dict:
    """Run the whole chain for one acquisition profile into ``run_dir``.

    Args:
        cfg: the configuration.
        profile: a key of ``cfg.acquisition.profiles`` (``full``, ``quick``).
        run_dir: the run directory (resumed when it holds a store).
        workers: acquisition processes (default: the config's).
        on_acquired: progress callback of :func:`rocs.pipeline.acquire`.
        on_step: called with the name of each step as it starts.
        report: write the evaluation report (the slowest step after acquisition).

    Returns:
        A report: per-step summaries and the paths of everything written.
    """
    from rocs.evaluation.report import write_report
    from rocs.pipeline import acquire

    profiles = cfg.acquisition.profiles
    if profile not in profiles:
        raise RocsError(f"unknown profile {profile!r}; the config defines {', '.join(sorted(profiles))}")
    chosen = profiles[profile]
    run_dir = Path(run_dir)
    step = on_step or (lambda name: None)
    timings: dict[str, float] = {}

    def timed(name: str, fn):
        step(name)
        start = time.perf_counter()
        result = fn()
        timings[name] = round(time.perf_counter() - start, 2)
        return result

    acquisition = timed(
        "acquisition",
        lambda: acquire(
            cfg, run_dir, classes=chosen.classes, instances=chosen.instances, repetitions=chosen.repetitions,
            workers=workers or cfg.acquisition.workers, on_result=on_acquired,
        ),
    )
    acquisition.pop("timings", None)
    exports_dir = run_dir / "exports"
    with Store(run_dir) as store:
        # The KB and the instance values are computed once here and handed to the exports
        # and the report, which would otherwise each read them from the store again.
        def knowledge():
            values = instance_values(store, cfg.knowledge.aggregation)
            return values, build_kb(store, cfg.knowledge, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest(), values=values)

        values, kb = timed("knowledge", knowledge)
        options = ExportOptions(base_iri=cfg.export.base_iri)
        source = ExportSource(store, kb)

        def export_all() -> dict:
            written = {}
            for name, target in EXPORT_TARGETS.items():
                EXPORTERS[name].export(source, exports_dir / target, options)
                written[name] = str(exports_dir / target)
            return written

        exports = timed("exports", export_all)
        summary = timed("report", lambda: write_report(store, run_dir / "report", cfg, kb=kb, values=values)) if report else None
    return {
        "profile": profile,
        "run_dir": str(run_dir),
        "acquisition": acquisition,
        "knowledge": {"classes": len(kb.classes), "instances": len(kb.holds), "qualities": len(kb.qualities)},
        "exports": exports,
        "report": str(run_dir / "report" / "report.html") if report else None,
        "report_summary": summary,
        "step_seconds": timings,
    }
