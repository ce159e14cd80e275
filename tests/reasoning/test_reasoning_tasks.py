"""Tasks as requirements: a requirement excludes what similarity would pick, a question is
declined when nothing meets them, and clingo and NumPy decide tasks alike."""

from __future__ import annotations

import numpy as np
import pytest

from reasoning import baseline
from reasoning.substitution import substitute
from reasoning_kbs import kb_from_instances
from rocs.config import RequirementConfig, RocsConfig, SubstitutionConfig, TaskSpec, validate
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase, Quality
from rocs.properties import ALL, KNOWLEDGE

CONFIG = SubstitutionConfig()


def _kb() -> KnowledgeBase:
    """A plate that is like a bowl but shallow, a cup unlike a bowl but deep."""
    kb = kb_from_instances({
        "bowl": [{"hollowness": 2, "size": 1, "flatness": 0, "cavity_depth": 2, "capacity": 2}] * 2,
        "plate": [{"hollowness": 2, "size": 1, "flatness": 0, "cavity_depth": 1, "capacity": 1}] * 2,
        "cup": [{"hollowness": 2, "size": 0, "flatness": 1, "cavity_depth": 2, "capacity": 1}, {"hollowness": 1, "size": 0, "flatness": 1, "cavity_depth": 2, "capacity": 1}],
        "book": [{"hollowness": 0, "size": 1, "flatness": 1, "cavity_depth": 0, "capacity": 0}],
    })
    # centroids in the properties' units: depth in metres, capacity in ml
    units = {"cavity_depth": (0.0, 0.02, 0.08), "capacity": (0.0, 300.0, 900.0), "hollowness": (0.0, 0.4, 0.8)}
    qualities = {label: Quality(label, q.property, q.index, (units[q.property][q.index],) if q.property in units else q.centroid) for label, q in kb.qualities.items()}
    return KnowledgeBase(kb.instances, qualities, kb.holds, kb.memberships)


HOLD = TaskSpec(needs=["containment"], requires=[
    RequirementConfig(property="hollowness", at_least=0.5),
    RequirementConfig(property="cavity_depth", at_least=0.04),
    RequirementConfig(property="capacity", at_least=150),
])


@pytest.mark.parametrize("solve", [substitute, baseline.substitute], ids=["clingo", "numpy"])
def test_a_requirement_excludes_the_candidate_similarity_would_pick(solve):
    kb = _kb()
    plain = solve(kb, "bowl", ["plate", "cup", "book"], config=CONFIG)
    assert plain.substitute == "plate"
    task = solve(kb, "bowl", ["plate", "cup", "book"], task="hold", config=CONFIG, tasks={"hold": HOLD})
    assert task.substitute == "cup" and task.adequate
    plate = next(c for c in task.ranking if c.candidate == "plate")
    assert plate.misses == ("cavity_depth >= 0.04 m",) and not plate.eligible
    # the plate still scores more than the cup: similarity did not change, the requirement decided
    assert plate.score > task.ranking[0].score
    cup = task.ranking[0]
    assert cup.meets == ("hollowness >= 0.5", "cavity_depth >= 0.04 m", "capacity >= 150 ml") and cup.shared
    report = task.to_json()
    assert report["requirements"] == list(cup.meets) and report["ranking"][0]["misses"] == []


@pytest.mark.parametrize("solve", [substitute, baseline.substitute], ids=["clingo", "numpy"])
def test_declined_with_the_reason_when_no_candidate_meets_the_requirements(solve):
    result = solve(_kb(), "bowl", ["plate", "book"], task="hold", config=CONFIG, tasks={"hold": HOLD})
    assert result.substitute is None and not result.adequate and result.ties == ()
    assert "every candidate misses a requirement" in result.declined_reason and "plate misses cavity_depth >= 0.04 m" in result.declined_reason


def test_a_class_meets_a_requirement_by_the_share_of_its_instances():
    # one of the two cups holds hollowness_1 (0.4): half the class meets hollowness >= 0.5
    strict = TaskSpec(requires=[RequirementConfig(property="hollowness", at_least=0.5, share=0.75)])
    loose = TaskSpec(requires=[RequirementConfig(property="hollowness", at_least=0.5, share=0.5)])
    kb = _kb()
    assert substitute(kb, "bowl", ["cup"], task="t", config=CONFIG, tasks={"t": strict}).substitute is None
    assert substitute(kb, "bowl", ["cup"], task="t", config=CONFIG, tasks={"t": loose}).substitute == "cup"
    # an observed instance meets it by the quality it holds
    assert substitute(kb, "bowl", ["cup_1", "cup_2"], task="t", config=CONFIG, tasks={"t": strict}).substitute == "cup_1"


def test_requirements_on_properties_the_kb_lacks_are_not_evaluable_not_missed():
    kb = _kb()
    ten = KnowledgeBase(kb.instances, {l: q for l, q in kb.qualities.items() if q.property in ALL},
                        {i: {p: q for p, q in h.items() if p in ALL} for i, h in kb.holds.items()},
                        {c: {l: m for l, m in ms.items() if kb.qualities[l].property in ALL} for c, ms in kb.memberships.items()})
    result = substitute(ten, "bowl", ["plate", "cup", "book"], task="hold", config=CONFIG, tasks={"hold": HOLD})
    assert result.unevaluable == ("cavity_depth >= 0.04 m", "capacity >= 150 ml")
    assert result.requirements == ("hollowness >= 0.5",) and result.substitute == "plate"


def test_absolute_properties_weigh_nothing_unless_a_task_prefers_them():
    kb = _kb()
    plain = substitute(kb, "bowl", ["plate"], config=CONFIG).ranking[0]
    assert plain.contributions["capacity"] == 0 and plain.contributions["cavity_depth"] == 0
    prefers = TaskSpec(prefers={"capacity": 3})
    weighted = substitute(kb, "bowl", ["cup"], task="t", config=CONFIG, tasks={"t": prefers}).ranking[0]
    assert weighted.contributions["capacity"] == 0  # no capacity quality shared with the bowl
    weighted = substitute(kb, "plate", ["cup"], task="t", config=CONFIG, tasks={"t": prefers}).ranking[0]
    assert weighted.contributions["capacity"] == 3 * 1000


def test_legacy_tasks_keep_working_beside_the_vocabulary():
    config = SubstitutionConfig(tasks={"serve": {"needs": ["support"]}})
    result = substitute(_kb(), "bowl", ["plate", "cup"], task="serve", config=config, tasks={"hold": HOLD})
    assert result.task == "serve" and result.requirements == () and result.substitute == "plate"
    with pytest.raises(RocsError, match="unknown task 'cook'.*hold, serve"):
        substitute(_kb(), "bowl", ["plate"], task="cook", config=config, tasks={"hold": HOLD})


@pytest.mark.parametrize("requirement, message", [
    ({"property": "volume", "at_least": 1}, "unknown property 'volume'"),
    ({"property": "extent", "at_least": 0.1}, "name one with dimension"),
    ({"property": "capacity"}, "needs at_least, at_most or both"),
    ({"property": "capacity", "at_least": 5, "at_most": 1}, "nothing can meet it"),
])
def test_bad_requirements_are_clear_config_errors(tmp_path, requirement, message):
    with pytest.raises(RocsError, match=message):
        validate(RocsConfig, {"tasks": {"t": {"requires": [requirement]}}}, tmp_path / "rocs.yaml")


def test_a_task_name_in_both_places_is_an_error(tmp_path):
    with pytest.raises(RocsError, match="both in tasks and in substitution.tasks"):
        validate(RocsConfig, {"tasks": {"serve": {}}, "substitution": {"tasks": {"serve": {"needs": ["support"]}}}}, tmp_path / "rocs.yaml")


def test_the_task_vocabulary_leaves_the_digest_alone():
    assert RocsConfig().digest() == RocsConfig(tasks={"hold": HOLD}).digest()


def _random_task(rng, kb):
    props = kb.properties
    requires = []
    for _ in range(int(rng.integers(0, 3))):
        p = str(rng.choice(props))
        k = len(kb.qualities_of(p))
        bound = float(rng.integers(0, k + 1)) - 0.5
        bounds = {"at_least": bound} if rng.random() < 0.5 else {"at_most": bound}
        # the test KBs' centroids have one component: the first dimension's
        requires.append(RequirementConfig(property=p, dimension=KNOWLEDGE[p].dimensions[0], share=float(rng.choice([0.25, 0.5, 1.0])), **bounds))
    prefers = {str(p): int(rng.integers(0, 4)) for p in props if rng.random() < 0.3}
    return TaskSpec(requires=requires, prefers=prefers)


def test_clingo_and_numpy_decide_tasks_alike_on_random_kbs():
    rng = np.random.default_rng(18)
    excluded = none_eligible = 0
    for case in range(120):
        props = [p for p in ("size", "hollowness", "flatness", "support", "capacity", "top_area") if rng.random() < 0.6] or ["capacity"]
        k = {p: int(rng.integers(1, 5)) for p in props}
        classes = {f"c{c}": [{p: int(rng.integers(0, k[p])) for p in props} for _ in range(int(rng.integers(1, 5)))] for c in range(int(rng.integers(2, 7)))}
        kb = kb_from_instances(classes, k)
        missing = str(rng.choice(sorted(classes)))
        pool = [c for c in classes if c != missing] + [i for i, c in kb.instances.items() if c != missing]
        available = [str(x) for x in rng.choice(pool, size=int(rng.integers(1, len(pool) + 1)), replace=False)]
        tasks = {"job": _random_task(rng, kb)}
        clingo_answer = substitute(kb, missing, available, task="job", config=CONFIG, tasks=tasks)
        numpy_answer = baseline.substitute(kb, missing, available, task="job", config=CONFIG, tasks=tasks)
        assert clingo_answer.to_json() == numpy_answer.to_json(), f"case {case}: {missing} among {available}, {tasks}"
        excluded += any(c.misses for c in clingo_answer.ranking)
        none_eligible += not clingo_answer.ties
    assert excluded > 20 and none_eligible > 5, (excluded, none_eligible)
