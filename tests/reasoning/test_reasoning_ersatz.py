"""Substitution on hand-made KBs whose right answers are worked out by hand."""

from __future__ import annotations

import pytest

from kb_exporters.asp import facts
from reasoning import baseline
from reasoning.solving import Solver
from reasoning.substitution import ersatz_program, make_request, solve, substitute
from rocs.config import SubstitutionConfig, TaskConfig
from rocs.core.errors import RocsError

from reasoning_kbs import kb_from_instances

TRAY = {"size": 0, "flatness": 1, "support": 1, "containment": 0}
ROUND = {"size": 1, "flatness": 1, "support": 1, "containment": 1}
BALL = {"size": 1, "flatness": 0, "support": 0, "containment": 1}
SERVE = SubstitutionConfig(tasks={"serve": TaskConfig(needs=["support"])})


@pytest.fixture
def tray_kb():
    # tray self-similarity, weights 1/2/4: size 1000 + flatness 1000 + 2 x (support 1000 + containment 1000) = 6000
    return kb_from_instances({"tray": [TRAY, TRAY], "plate": [TRAY, ROUND], "board": [ROUND, TRAY], "ball": [BALL, BALL]})


def test_plate_substitutes_tray_with_hand_computed_score_and_explanation(tray_kb):
    result = substitute(tray_kb, "tray", ["plate", "ball"])
    assert result.substitute == "plate" and result.adequate and result.ties == ("plate",)
    assert result.self_score == 6000
    plate, ball = result.ranking
    # size_0 min(1000, 500) + flatness_1 1000 + 2 x support_1 1000 + 2 x containment_0 min(1000, 500)
    assert plate.score == 500 + 1000 + 2000 + 1000
    assert plate.contributions == {"size": 500, "flatness": 1000, "support": 2000, "containment": 1000}
    assert [(s.quality, s.overlap, s.contribution) for s in plate.shared] == [
        ("support_1", 1000, 2000), ("containment_0", 500, 1000), ("flatness_1", 1000, 1000), ("size_0", 500, 500)
    ]
    assert (ball.candidate, ball.score, ball.shared) == ("ball", 0, ())


def test_identical_candidates_are_reported_as_a_tie(tray_kb):
    result = substitute(tray_kb, "tray", ["plate", "ball", "board"])
    assert result.ties == ("board", "plate")
    assert result.substitute == "board"  # the first of the tie in name order, and the tie is reported
    assert [(c.candidate, c.score) for c in result.ranking] == [("board", 4500), ("plate", 4500), ("ball", 0)]


def test_a_task_changes_the_answer():
    missing = {"size": 0, "flatness": 0, "support": 0, "containment": 0}
    # box shares size, flatness and containment; board shares size and support
    box = {"size": 0, "flatness": 0, "support": 1, "containment": 0}
    board = {"size": 0, "flatness": 1, "support": 0, "containment": 1}
    kb = kb_from_instances({"tool": [missing], "box": [box], "board": [board]})
    plain = substitute(kb, "tool", ["box", "board"], config=SERVE)
    served = substitute(kb, "tool", ["box", "board"], task="serve", config=SERVE)
    assert [(c.candidate, c.score) for c in plain.ranking] == [("box", 4000), ("board", 3000)]
    assert [(c.candidate, c.score) for c in served.ranking] == [("board", 5000), ("box", 4000)]
    assert (plain.substitute, served.substitute, served.task) == ("box", "board", "serve")
    assert served.self_score == 1000 + 1000 + 4000 + 2000


def test_declines_when_nothing_shares_enough(tray_kb):
    result = substitute(tray_kb, "tray", ["ball"])
    assert (result.substitute, result.adequate, result.best_score, result.ties) == (None, False, 0, ("ball",))
    assert result.to_json()["substitute"] is None


def test_adequacy_threshold_is_inclusive(tray_kb):
    # plate reaches 4500 / 6000 = 0.75 of the self-similarity
    assert substitute(tray_kb, "tray", ["plate"], config=SubstitutionConfig(adequacy=0.75)).substitute == "plate"
    declined = substitute(tray_kb, "tray", ["plate"], config=SubstitutionConfig(adequacy=0.76))
    assert (declined.substitute, declined.adequate, declined.best_score) == (None, False, 4500)


def test_observed_instances_have_full_membership_of_what_they_hold(tray_kb):
    result = substitute(tray_kb, "tray", ["plate_1", "plate_2", "ball"])
    assert [(c.candidate, c.kind, c.score) for c in result.ranking] == [
        ("plate_1", "instance", 6000),  # holds exactly the tray's qualities
        ("plate_2", "instance", 1000 + 2000),  # flatness_1 and support_1
        ("ball", "class", 0),
    ]


def test_names_that_are_not_clingo_constants_round_trip():
    evil = 'Box "A". evil :- x.'
    kb = kb_from_instances({"Red Tray": [TRAY], evil: [TRAY], "ball": [BALL]})
    result = substitute(kb, "Red Tray", [evil, "ball", f"{evil}_1"])
    assert result.ties == (evil, f"{evil}_1")
    assert result.ranking[0].score == 6000
    assert baseline.substitute(kb, "Red Tray", [evil, "ball", f"{evil}_1"]).to_json() == result.to_json()


@pytest.mark.parametrize(
    ("missing", "available", "task", "message"),
    [
        ("mug", ["plate"], None, "missing tool: unknown object 'mug'"),
        ("tray", ["plate", "fork"], None, "available: unknown object 'fork'"),
        ("tray", [], None, "candidate list is empty"),
        ("tray", ["plate", "tray"], None, "missing tool 'tray' is among the available"),
        ("tray", ["tray_2"], None, "'tray_2' is an instance of the missing tool"),
        ("tray", ["plate", "plate"], None, "'plate' is listed twice"),
        ("plate_1", ["ball"], None, "the missing tool must be a class"),
        ("tray", ["plate"], "fly", "unknown task 'fly'"),
        ("tray", "plate", None, "expected a list of names, got the string 'plate'"),
    ],
)
def test_bad_questions_get_clear_errors(tray_kb, missing, available, task, message):
    with pytest.raises(RocsError, match=message.replace("(", r"\(")):
        substitute(tray_kb, missing, available, task=task, config=SERVE)


def test_weights_too_large_for_clingo_integers_are_refused(tray_kb):
    with pytest.raises(RocsError, match="too large"):
        substitute(tray_kb, "tray", ["plate"], config=SubstitutionConfig(functional_weight=10**6))


# --- ersatz.lp rule groups, each on a few facts --------------------------------------------

def _models(facts: str, show: str = "") -> list[set[str]]:
    solver = Solver(["0", "--opt-mode=optN"])
    solver.add(ersatz_program() + show, "ersatz.lp")
    solver.add(facts, "facts")
    solver.ground()
    models, _ = solver.models()
    return [{str(a) for a in m} for m in models]


BASE = "property(p). physical(p). quality(q0,p). quality(q1,p). weight(physical,1). weight(functional,2). weight(task,4). adequacy(500).\n"


def test_rule_group_memberships_classes_and_instances():
    facts = BASE + "class(t). membership(t,q0,300). membership(t,q1,0). instance(i). holds(i,q0). missing(t). available(i)."
    (model,) = _models(facts, "#show m/3.")
    assert {a for a in model if a.startswith("m(")} == {"m(t,q0,300)", "m(i,q0,1000)"}


def test_rule_group_weights_task_needs_override_functional():
    facts = BASE + "property(b). functional(b). property(c). functional(c). task(k). needs(k,b). class(t). missing(t). available(t2). class(t2)."
    (model,) = _models(facts, "#show weight_of/2.")
    assert {a for a in model if a.startswith("weight_of")} == {"weight_of(p,1)", "weight_of(b,4)", "weight_of(c,2)"}


def test_rule_group_overlap_takes_the_smaller_membership_either_way():
    facts = BASE + "class(t). class(x). membership(t,q0,700). membership(t,q1,300). membership(x,q0,200). membership(x,q1,800). missing(t). available(x)."
    (model,) = _models(facts)
    assert {"shared(x,q0,200,200)", "shared(x,q1,300,300)", "contribution(x,p,500)", "score(x,500)", "self_score(1000)"} <= model


def test_rule_group_selection_gives_one_optimal_answer_set_per_tied_candidate():
    facts = BASE + "class(t). class(x). class(y). class(z). membership(t,q0,1000). membership(x,q0,600). membership(y,q0,600). membership(z,q0,100). missing(t). available(x). available(y). available(z)."
    chosen = sorted(a for m in _models(facts) for a in m if a.startswith("choose"))
    assert chosen == ["choose(x)", "choose(y)"]


def test_rule_group_adequacy_declines_below_the_fraction():
    low = BASE + "class(t). class(x). membership(t,q0,1000). membership(x,q0,499). missing(t). available(x)."
    high = low.replace("499", "500")
    (declined,) = _models(low)
    (accepted,) = _models(high)
    assert "declined" in declined and "adequate" not in declined and not any(a.startswith("substitute") for a in declined)
    assert "adequate" in accepted and "substitute(x)" in accepted and "declined" not in accepted


def test_the_questions_part_of_the_kb_answers_as_the_whole_kb_does(tray_kb):
    request = make_request(tray_kb, "tray", ["plate", "board_1", "ball"], None, SubstitutionConfig())
    assert solve(facts(tray_kb), request, tray_kb).to_json() == substitute(tray_kb, "tray", ["plate", "board_1", "ball"]).to_json()
