"""The transfer's map on a toy monotone distortion of the real run, and what a transfer costs.

A mapping test, not a second robot: the real dataset's run is copied with three monotone,
non-linear distortions (a saturating press on rigidity, a square-root scale, a shrunk and
shifted length), and the isotonic map, a least-squares line and no map are scored on the
held-out pairs (2 shared objects per class, 5 draws), as `rocs evaluate transfer` scores them.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# The toy distortion lives with the tests that use it; it is no part of the library.
sys.path.insert(0, str(ROOT / "tests" / "transfer"))

from transfer_toy import distorted_copy  # noqa: E402

from rocs.config import load_config  # noqa: E402
from rocs.dataset import import_rocs  # noqa: E402
from rocs.evaluation.transfer import agreement  # noqa: E402
from rocs.knowledge import build_kb  # noqa: E402
from rocs.knowledge.transfer import attribute, common_instances, draw_shared, fit_mapping, load_robot, transfer  # noqa: E402
from rocs.store import Store  # noqa: E402

DISTORTION = {
    ("rigidity", "rigidity"): lambda v: 1 - (1 - v) ** 3,
    ("heaviness", "weight"): lambda v: v ** 0.5,
    ("size", "length"): lambda v: 0.8 * v + 0.05,
}


def main() -> None:
    cfg = load_config(ROOT / "config" / "rocs.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        real, toy = Path(tmp) / "real", Path(tmp) / "toy"
        with Store(real, create=True) as store:
            import_rocs(ROOT / "data" / "rocs-dataset", store, config_json={}, config_hash="bench")
            build_kb(store, cfg.knowledge)
        distorted_copy(real, toy, DISTORTION)
        with Store(toy) as store:
            build_kb(store, cfg.knowledge)
        with Store(real) as sa_, Store(toy) as sb:
            start = time.perf_counter()
            a, b = load_robot(sa_), load_robot(sb)
            loaded = time.perf_counter() - start
        common = common_instances(a, b)
        shares: dict[str, list[float]] = {"isotonic": [], "linear": [], "no_mapping": []}
        for seed in range(5):
            shared = draw_shared(a, b, 2, seed)
            held_out = [i for i in common if i not in shared]
            for name, holds in (("isotonic", attribute(a, b, fit_mapping(a, b, shared, "isotonic"))),
                                ("linear", attribute(a, b, fit_mapping(a, b, shared, "linear"))), ("no_mapping", attribute(a, b, None))):
                counts = agreement(holds, a.kb.holds, held_out, a.kb.properties)
                shares[name].append(float(np.mean([s / t for s, t in counts.values()])))
        start = time.perf_counter()
        transfer(a, b, draw_shared(a, b, 2, 0))
        fitted = time.perf_counter() - start
    for name, values in shares.items():
        print(f"toy_distortion_agreement_{name}: {np.mean(values):.4f} (mean over properties and 5 draws, 2 shared per class)")
    print(f"transfer_load_two_robots: {loaded:.2f} s")
    print(f"transfer_fit_and_attribute: {fitted * 1000:.1f} ms")


if __name__ == "__main__":
    main()
