"""Planner queries: the shipped examples on a small KB with known answers, and errors."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import pytest

from reasoning.query import parse_consts, run_query
from rocs.core.errors import RocsError

from reasoning_kbs import kb_from_instances

QUERIES = Path(str(resources.files("reasoning") / "queries"))


@pytest.fixture
def kb():
    return kb_from_instances({
        "cup": [{"size": 1, "flatness": 0, "hollowness": 1, "support": 0}] * 2,
        "bowl": [{"size": 2, "flatness": 0, "hollowness": 1, "support": 0}, {"size": 2, "flatness": 0, "hollowness": 0, "support": 0}],
        "plate": [{"size": 2, "flatness": 1, "hollowness": 0, "support": 1}, {"size": 0, "flatness": 1, "hollowness": 0, "support": 1}],
        "book": [{"size": 0, "flatness": 1, "hollowness": 0, "support": 1}] * 2,
    }, k={"size": 3, "flatness": 2, "hollowness": 2, "support": 2})


def _atoms(result) -> list[list[str]]:
    return [[str(a) for a in atoms] for atoms in result.answer_sets]


def test_can_contain_lists_the_hollow_available_objects(kb):
    available = ["cup", "bowl", "plate", "book", "plate_1", "cup_1"]
    assert _atoms(run_query(kb, QUERIES / "can_contain.lp", available=available)) == [["can_contain(bowl,500)", "can_contain(cup,1000)", "can_contain(cup_1,1000)"]]
    strict = run_query(kb, QUERIES / "can_contain.lp", available=available, consts={"share": "600"})
    assert _atoms(strict) == [["can_contain(cup,1000)", "can_contain(cup_1,1000)"]]


def test_supports_by_size_needs_a_flat_top_and_at_least_the_targets_size_rank(kb):
    available = ["plate", "book", "bowl", "plate_2"]
    # cup's size rank is 1; plate's is 2 (a tie of size_0 and size_2 goes to the higher);
    # book and plate_2 rank 0; bowl ranks 2 but is not flat
    assert _atoms(run_query(kb, QUERIES / "supports_by_size.lp", available=available)) == [["supports(plate,2,1)"]]
    for_book = run_query(kb, QUERIES / "supports_by_size.lp", available=available, consts={"target": "book"})
    assert _atoms(for_book) == [["supports(plate,2,0)", "supports(plate_2,0,0)"]]
    with pytest.raises(RocsError, match="unsatisfiable"):
        run_query(kb, QUERIES / "supports_by_size.lp", available=available, consts={"target": "mug"})


def test_instance_qualities_lists_what_an_instance_holds(kb):
    result = run_query(kb, QUERIES / "instance_qualities.lp", consts={"target": "plate_2"})
    assert _atoms(result) == [["quality_of(flatness,flatness_1,1)", "quality_of(hollowness,hollowness_0,0)", "quality_of(size,size_0,0)", "quality_of(support,support_1,1)"]]
    with pytest.raises(RocsError, match="unsatisfiable"):
        run_query(kb, QUERIES / "instance_qualities.lp", consts={"target": "plate_9"})


def test_classes_above_a_membership_threshold(kb):
    assert _atoms(run_query(kb, QUERIES / "classes_above.lp", consts={"q": "flatness_1"})) == [["above(book,1000)", "above(plate,1000)"]]
    assert _atoms(run_query(kb, QUERIES / "classes_above.lp", consts={"q": "hollowness_1", "threshold": "400"})) == [["above(bowl,500)", "above(cup,1000)"]]
    assert _atoms(run_query(kb, QUERIES / "classes_above.lp", consts={"q": "hollowness_1"})) == [["above(cup,1000)"]]


def test_answer_sets_as_json_with_typed_arguments():
    kb = kb_from_instances({"Red Cup": [{"size": 0}], "plate": [{"size": 0}]})
    result = run_query(kb, "pick(X,M) :- membership(X,size_0,M). #show pick/2.", name="inline")
    report = result.to_json()
    assert report["count"] == 1 and report["exhausted"] and report["program"] == "inline"
    # clingo's symbol order: constants before strings
    assert report["answer_sets"][0] == [
        {"atom": "pick(plate,1000)", "predicate": "pick", "args": ["plate", 1000]},
        {"atom": 'pick("Red Cup",1000)', "predicate": "pick", "args": ["Red Cup", 1000]},
    ]


def test_every_answer_set_or_the_first_n(kb):
    program = "1 { pick(X) : class(X) } 1. #show pick/1."
    assert sorted(_atoms(run_query(kb, program))) == [["pick(book)"], ["pick(bowl)"], ["pick(cup)"], ["pick(plate)"]]
    first_two = run_query(kb, program, max_models=2)
    assert len(first_two.answer_sets) == 2 and not first_two.exhausted


def test_optimization_returns_only_the_optimal_answer_sets(kb):
    program = "1 { pick(X) : class(X) } 1. #maximize { M,X : pick(X), membership(X,flatness_1,M) }. #show pick/1."
    assert sorted(_atoms(run_query(kb, program))) == [["pick(book)"], ["pick(plate)"]]


def test_syntax_errors_name_the_file_and_line(kb, tmp_path):
    bad = tmp_path / "bad.lp"
    bad.write_text("ok.\na(1 :- .\n")
    with pytest.raises(RocsError, match=r"bad\.lp:2:5.*syntax error"):
        run_query(kb, bad)
    with pytest.raises(RocsError, match="program file not found"):
        run_query(kb, tmp_path / "absent.lp")


def test_unsatisfiable_programs_are_errors(kb):
    with pytest.raises(RocsError, match="inline: no answer set.*unsatisfiable"):
        run_query(kb, ":- class(cup).", name="inline")


def test_undefined_atoms_are_reported_as_warnings(kb):
    result = run_query(kb, "x(C) :- class(C), clas(C). #show x/1.")
    assert result.answer_sets == [[]]
    assert any("clas(C)" in w for w in result.warnings)


@pytest.mark.parametrize(
    ("items", "message"),
    [(["target"], "expected NAME=VALUE"), (["Target=cup"], "not a clingo constant name"), (["t="], "expected NAME=VALUE")],
)
def test_bad_constants(items, message):
    with pytest.raises(RocsError, match=message):
        parse_consts(items)


def test_malformed_constant_values_and_unknown_objects(kb):
    with pytest.raises(RocsError, match="not a clingo term"):
        run_query(kb, QUERIES / "classes_above.lp", consts={"q": "foo("})
    with pytest.raises(RocsError, match="unknown object 'mug'"):
        run_query(kb, QUERIES / "can_contain.lp", available=["cup", "mug"])
