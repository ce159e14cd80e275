"""Evaluation report time on the real RoCS data (110 instances x 10 repetitions), per section.

Imports data/rocs-dataset into a temporary run, builds the knowledge base with the defaults,
then times each section of `rocs evaluate report` and the whole report with its files.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from rocs.config import load_config
from rocs.dataset import import_rocs
from rocs.evaluation import report
from rocs.knowledge import build_kb
from rocs.store import Store

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    cfg = load_config(ROOT / "config" / "rocs.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        run, out = Path(tmp) / "run", Path(tmp) / "report"
        with Store(run, create=True) as store:
            import_rocs(ROOT / "data" / "rocs-dataset", store, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
            build_kb(store, cfg.knowledge, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
            timings = {}
            original = dict(report.BUILDERS)
            for key, build in original.items():
                def timed(ctx, key=key, build=build):
                    start = time.perf_counter()
                    try:
                        return build(ctx)
                    finally:
                        timings[key] = time.perf_counter() - start
                report.BUILDERS[key] = timed
            start = time.perf_counter()
            try:
                summary = report.write_report(store, out, cfg)
            finally:
                report.BUILDERS.update(original)
            total = time.perf_counter() - start
        for key, seconds in timings.items():
            print(f"report_section_{key}: {seconds:.2f} s ({summary['sections'][key]['status']})")
        print(f"report_total_real_data: {total:.2f} s ({len(summary['figures'])} figures, {len(summary['tables'])} table files)")


if __name__ == "__main__":
    main()
