"""The prepared substitution (ersatz.lp ground once per tool and task) gives the one-shot
answer, field for field, on random questions on the real KB."""

from __future__ import annotations

import numpy as np
import pytest

from reasoning.prepared import PreparedSubstitution
from reasoning.substitution import substitute
from rocs.core.errors import RocsError
from rocs.knowledge import load_kb
from rocs.store import Store

from reasoning_kbs import kb_from_instances

# no task; a weighting-only task; requirements that decide adequacy (hold_liquid, wipe);
# requirements with a task's needs (pack_items)
TASKS = [None, "serve", "hold_liquid", "pack_items", "wipe"]


@pytest.fixture(scope="module")
def real_kb(real_run):
    with Store(real_run) as store:
        return load_kb(store)


def random_questions(kb, n: int, seed: int) -> list[tuple[str, list[str], str | None]]:
    """``n`` questions: a missing class, 1-8 available classes and instances (none of the
    missing tool's), a task or none."""
    rng = np.random.default_rng(seed)
    instances = sorted(kb.holds)
    out = []
    for _ in range(n):
        missing = str(rng.choice(kb.classes))
        pool = [c for c in kb.classes if c != missing] + [i for i in instances if kb.instances[i] != missing]
        size = int(rng.integers(1, 9))
        available = [str(x) for x in rng.choice(pool, size=size, replace=False)]
        out.append((missing, available, TASKS[int(rng.integers(len(TASKS)))]))
    return out


def test_prepared_answers_are_the_one_shot_answers_on_the_real_kb(real_kb, rocs_config):
    prepared = PreparedSubstitution(real_kb, rocs_config.substitution, rocs_config.tasks, prepare_after=1)
    questions = random_questions(real_kb, 300, seed=7)
    seen = {"tie": 0, "declined": 0, "none_eligible": 0, "requirements": 0}
    for missing, available, task in questions:
        fast = prepared.substitute(missing, available, task=task)
        assert prepared.is_prepared(missing, task)
        one_shot = substitute(real_kb, missing, available, task=task, config=rocs_config.substitution, tasks=rocs_config.tasks)
        assert fast.to_json() == one_shot.to_json(), (missing, available, task)
        assert fast == one_shot  # the dataclasses too: kinds, tuples, order of shared qualities
        seen["tie"] += len(fast.ties) > 1
        seen["declined"] += fast.substitute is None and bool(fast.ties)
        seen["none_eligible"] += not fast.ties
        seen["requirements"] += bool(fast.requirements)
    # the random questions reach every kind of answer
    assert all(count > 0 for count in seen.values()), seen


def test_questions_asked_again_in_any_order_keep_their_answers(real_kb, rocs_config):
    # one ground program answers many questions in turn: nothing of one solve (learnt
    # constraints, the optimum found) may leak into the next
    prepared = PreparedSubstitution(real_kb, rocs_config.substitution, rocs_config.tasks, prepare_after=1)
    questions = [q for q in random_questions(real_kb, 120, seed=11) if q[0] == "cup"] or [("cup", ["bowl", "plate"], None)]
    first = [prepared.substitute(*q[:2], task=q[2]).to_json() for q in questions]
    again = [prepared.substitute(*q[:2], task=q[2]).to_json() for q in reversed(questions)]
    assert again[::-1] == first


def test_a_tool_is_prepared_at_its_second_question_by_default(real_kb, rocs_config):
    prepared = PreparedSubstitution(real_kb, rocs_config.substitution, rocs_config.tasks)
    first = prepared.substitute("tray", ["plate", "book", "ball"])
    assert not prepared.is_prepared("tray")
    second = prepared.substitute("tray", ["plate", "book", "ball"])
    assert prepared.is_prepared("tray") and not prepared.is_prepared("tray", "serve")
    assert first == second and second.substitute == "book"


def test_a_large_kb_is_answered_one_shot(rocs_config):
    tray = {"size": 0, "flatness": 1, "support": 1, "containment": 0}
    ball = {"size": 1, "flatness": 0, "support": 0, "containment": 1}
    kb = kb_from_instances({"tray": [tray, tray], "plate": [tray, ball], "ball": [ball]})
    prepared = PreparedSubstitution(kb, prepare_after=1, max_objects=len(kb.classes) + len(kb.holds) - 1)
    answer = prepared.substitute("tray", ["plate", "ball_1"])
    assert not prepared.applies and not prepared.is_prepared("tray")
    assert answer == substitute(kb, "tray", ["plate", "ball_1"])


def test_bad_questions_get_the_one_shot_errors(real_kb, rocs_config):
    prepared = PreparedSubstitution(real_kb, rocs_config.substitution, rocs_config.tasks, prepare_after=1)
    prepared.prepare("tray")
    with pytest.raises(RocsError, match="unknown object 'spoon'"):
        prepared.substitute("tray", ["plate", "spoon"])
    with pytest.raises(RocsError, match="'tray_2' is an instance of the missing tool"):
        prepared.substitute("tray", ["plate", "tray_2"])
    with pytest.raises(RocsError, match="unknown task 'fly'"):
        prepared.prepare("tray", "fly")


def test_a_solve_past_its_time_limit_is_stopped(real_kb, rocs_config):
    question = ("tray", ["plate", "book", "ball", "cup", "bowl"])
    expected = substitute(real_kb, *question, config=rocs_config.substitution, tasks=rocs_config.tasks)
    prepared = PreparedSubstitution(real_kb, rocs_config.substitution, rocs_config.tasks, prepare_after=1, time_limit=0.0)
    prepared.prepare("tray")
    # A solve takes a fraction of a millisecond: with no time at all most are stopped, and
    # the few that end before the first check must still be right.
    stopped = 0
    for _ in range(30):
        try:
            assert prepared.substitute(*question) == expected
        except RocsError as exc:
            assert "longer than 0 s and was stopped (limits.query_seconds)" in str(exc)
            stopped += 1
    assert stopped > 0
    # an interrupted program answers the next question within a limit
    prepared.time_limit = 10.0
    assert prepared.substitute(*question) == expected


def test_names_that_are_not_clingo_constants_are_read_back():
    # the pair facts are read from clingo's text of each atom: quoted names with commas,
    # quotes, backslashes and newlines must come back as given
    tray = {"size": 0, "flatness": 1, "support": 1, "containment": 0}
    ball = {"size": 1, "flatness": 0, "support": 0, "containment": 1}
    evil = 'Box "A", b\\c\nevil :- x.'
    kb = kb_from_instances({"Red Tray": [tray, ball], evil: [tray], "ball": [ball]})
    prepared = PreparedSubstitution(kb, prepare_after=1)
    for missing, available in (("Red Tray", [evil, "ball", f"{evil}_1"]), (evil, ["Red Tray_2", "ball", "Red Tray"])):
        answer = prepared.substitute(missing, available)
        assert prepared.is_prepared(missing)
        assert answer == substitute(kb, missing, available)
    assert answer.ranking[0].candidate == "Red Tray"


def test_the_least_recently_asked_program_is_dropped_past_the_budget(real_kb, rocs_config):
    prepared = PreparedSubstitution(real_kb, rocs_config.substitution, rocs_config.tasks, prepare_after=1)
    prepared.max_programs = 2
    prepared.substitute("tray", ["plate", "book"])
    prepared.substitute("cup", ["bowl", "plate"])
    prepared.substitute("tray", ["plate", "ball"])  # tray asked last: cup is the oldest
    answer = prepared.substitute("bowl", ["plate", "cup"])
    assert [prepared.is_prepared(c) for c in ("tray", "cup", "bowl")] == [True, False, True]
    assert answer == substitute(real_kb, "bowl", ["plate", "cup"], config=rocs_config.substitution)
