"""Latency of ERSATZ-style substitution: clingo (ersatz.lp) against the NumPy baseline.

Two settings, as the reasoning issue asks:

* 5 available classes on the 11-class KB built from ``data/rocs-dataset`` with the default
  configuration (one question per class as the missing tool, candidates drawn seeded);
* 100 available classes on a generated 1,000-class KB (``rocs.synthetic`` data through the
  real import and knowledge generation).

Each question is answered ``--repeats`` times; the median per question is reported, and the
median over questions. Both paths include validation and result assembly, so the ratio is
what a caller of ``substitute`` pays. Wall-clock and CPU time are both printed. ``clingo_full_facts`` answers the same question with
every fact of the KB given to clingo instead of the part the question reads;
``clingo_prepared`` by one solve on ``ersatz.lp`` ground once per missing tool
(``reasoning/prepared.py``, on a KB of at most 2000 classes and instances).

Usage: ``.venv/bin/python benchmarks/bench_substitution.py [--repeats N] [--seed S]``
Prints ``name: value unit`` lines.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from kb_exporters.asp import facts
from reasoning import baseline
from reasoning.prepared import PreparedSubstitution
from reasoning.substitution import make_request, solve, substitute
from rocs.config import KnowledgeConfig, load_config
from rocs.dataset import import_rocs
from rocs.knowledge import build_kb
from rocs.store import Store
from rocs.synthetic import generate_rocs_dataset

ROOT = Path(__file__).resolve().parents[1]


def _median_seconds(fn, repeats: int) -> tuple[float, float]:
    """Median wall-clock and CPU seconds of ``fn``. clingo runs single-threaded in this
    process, so CPU time stays meaningful when other jobs share the machine."""
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return statistics.median(wall), statistics.median(cpu)


def _kb(src: Path, work: Path, knowledge: KnowledgeConfig):
    cfg = load_config(ROOT / "config" / "rocs.yaml")
    with Store(work, create=True) as store:
        import_rocs(src, store, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
        return build_kb(store, knowledge, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())


def _questions(classes: list[str], n_candidates: int, n_questions: int, rng: np.random.Generator):
    out = []
    for missing in rng.choice(classes, size=min(n_questions, len(classes)), replace=False):
        others = [c for c in classes if c != missing]
        out.append((str(missing), [str(c) for c in rng.choice(others, size=n_candidates, replace=False)]))
    return out


def _bench(label: str, kb, questions, config, repeats: int, full_facts: bool) -> None:
    clingo_t, numpy_t, full_t, prepared_t = [], [], [], []
    # ersatz.lp ground once per missing tool (reasoning/prepared.py), on a KB small enough
    prepared = PreparedSubstitution(kb, config, prepare_after=1)
    for missing, available in questions:
        a = substitute(kb, missing, available, config=config)
        b = baseline.substitute(kb, missing, available, config=config)
        if a.to_json() != b.to_json():
            raise SystemExit(f"{label}: clingo and NumPy disagree on {missing} among {available}")
        if prepared.applies:
            if prepared.substitute(missing, available) != a:
                raise SystemExit(f"{label}: prepared and one-shot clingo disagree on {missing} among {available}")
            prepared_t.append(_median_seconds(lambda: prepared.substitute(missing, available), repeats))
        clingo_t.append(_median_seconds(lambda: substitute(kb, missing, available, config=config), repeats))
        numpy_t.append(_median_seconds(lambda: baseline.substitute(kb, missing, available, config=config), repeats))
        if full_facts:
            request = make_request(kb, missing, available, None, config)
            text = facts(kb)
            full_t.append(_median_seconds(lambda: solve(text, request, kb), max(1, repeats // 5)))
    print(f"{label}_questions: {len(questions)} questions")
    for clock, k in (("wall", 0), ("cpu", 1)):
        c, n = statistics.median(t[k] for t in clingo_t), statistics.median(t[k] for t in numpy_t)
        print(f"{label}_clingo_{clock}: {c * 1e3:.2f} ms")
        print(f"{label}_numpy_{clock}: {n * 1e3:.2f} ms")
        print(f"{label}_clingo_over_numpy_{clock}: {c / n:.1f} x")
        if full_t:
            print(f"{label}_clingo_full_facts_{clock}: {statistics.median(t[k] for t in full_t) * 1e3:.1f} ms")
        if prepared_t:
            print(f"{label}_clingo_prepared_{clock}: {statistics.median(t[k] for t in prepared_t) * 1e3:.2f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20, help="timed repetitions per question")
    parser.add_argument("--seed", type=int, default=0, help="seed of the questions and of the generated KB")
    parser.add_argument("--questions", type=int, default=11, help="questions per setting")
    args = parser.parse_args()
    cfg = load_config(ROOT / "config" / "rocs.yaml")
    rng = np.random.default_rng(args.seed)

    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        kb = _kb(ROOT / "data" / "rocs-dataset", Path(tmp) / "real", cfg.knowledge)
        print(f"real_kb_build: {time.perf_counter() - start:.1f} s")
        print(f"real_kb_classes: {len(kb.classes)} classes")
        _bench("real_11_classes_5_candidates", kb, _questions(kb.classes, 5, args.questions, rng), cfg.substitution, args.repeats, full_facts=False)

        # Fewer k-means restarts than the default: the benchmark is about substitution, and
        # 10 restarts already give a usable partition of 5,000 generated instances.
        knowledge = cfg.knowledge.model_copy(update={"n_init": 10})
        classes = [f"class_{i:04d}" for i in range(1000)]
        start = time.perf_counter()
        src = generate_rocs_dataset(Path(tmp) / "gen_src", classes, instances=5, repetitions=1, seed=args.seed)
        big = _kb(src, Path(tmp) / "gen", knowledge)
        print(f"generated_kb_build: {time.perf_counter() - start:.1f} s")
        print(f"generated_kb_classes: {len(big.classes)} classes")
        print(f"generated_kb_instances: {len(big.holds)} instances")
        _bench("generated_1000_classes_100_candidates", big, _questions(big.classes, 100, args.questions, rng), cfg.substitution, max(1, args.repeats // 2), full_facts=True)


if __name__ == "__main__":
    main()
