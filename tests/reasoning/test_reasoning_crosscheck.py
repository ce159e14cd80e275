"""clingo's ranking equals the NumPy implementation of the same formula on random KBs."""

from __future__ import annotations

import numpy as np

from reasoning_kbs import kb_from_instances
from reasoning import baseline
from reasoning.substitution import substitute
from rocs.config import SubstitutionConfig, TaskConfig
from rocs.properties import ALL, FUNCTIONAL

CASES = 300


def _random_case(rng: np.random.Generator):
    props = [p for p in ALL if rng.random() < 0.6] or ["size"]
    k = {p: int(rng.integers(1, 5)) for p in props}
    classes = {}
    for c in range(int(rng.integers(2, 8))):
        # a class prefers some qualities, so that classes differ as real ones do
        prefs = {p: rng.dirichlet(np.full(k[p], 0.5)) for p in props}
        classes[f"c{c}"] = [{p: int(rng.choice(k[p], p=prefs[p])) for p in props} for _ in range(int(rng.integers(1, 5)))]
    kb = kb_from_instances(classes, k)
    missing = str(rng.choice(sorted(classes)))
    pool = [c for c in classes if c != missing] + [i for i, c in kb.instances.items() if c != missing]
    available = [str(x) for x in rng.choice(pool, size=int(rng.integers(1, len(pool) + 1)), replace=False)]
    needs = [p for p in FUNCTIONAL if rng.random() < 0.5] or ["support"]
    config = SubstitutionConfig(
        physical_weight=int(rng.integers(0, 4)),
        functional_weight=int(rng.integers(0, 6)),
        task_weight=int(rng.integers(0, 9)),
        adequacy=float(rng.choice([0.0, 0.25, 0.5, 0.75, 0.9, 1.0])),
        tasks={"job": TaskConfig(needs=needs)},
    )
    task = "job" if rng.random() < 0.5 else None
    return kb, missing, available, task, config


def test_clingo_ranking_equals_numpy_ranking_on_random_kbs():
    rng = np.random.default_rng(20210415)
    ties = declined = instances = 0
    for case in range(CASES):
        kb, missing, available, task, config = _random_case(rng)
        clingo_answer = substitute(kb, missing, available, task=task, config=config)
        numpy_answer = baseline.substitute(kb, missing, available, task=task, config=config)
        assert clingo_answer.to_json() == numpy_answer.to_json(), f"case {case}: {missing} among {available}, task {task}, {config}"
        ties += len(clingo_answer.ties) > 1
        declined += not clingo_answer.adequate
        instances += any(c.kind == "instance" for c in clingo_answer.ranking)
    # the random cases must exercise ties, declines and observed instances, or they prove little
    assert ties > 20 and declined > 20 and instances > 100, (ties, declined, instances)


def test_same_seed_same_answers():
    first = [substitute(*_random_case(np.random.default_rng(7))[:3]).to_json() for _ in range(2)]
    assert first[0] == first[1]
