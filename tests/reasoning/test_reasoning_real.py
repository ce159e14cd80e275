"""Substitution on the KB built from the real RoCS dataset with the default parameters."""

from __future__ import annotations

import pytest

from reasoning import baseline
from reasoning.substitution import substitute
from rocs.knowledge import load_kb
from rocs.store import Store

BOXES = {"metal_box", "paper_box", "plastic_box"}


@pytest.fixture(scope="module")
def answers(real_run, rocs_config):
    with Store(real_run) as store:
        kb = load_kb(store)
    out = {}
    for missing in kb.classes:
        others = [c for c in kb.classes if c != missing]
        answer = substitute(kb, missing, others, config=rocs_config.substitution)
        assert answer.to_json() == baseline.substitute(kb, missing, others, config=rocs_config.substitution).to_json()
        out[missing] = answer
    return out


def test_every_class_finds_an_adequate_substitute_among_the_other_ten(answers):
    assert len(answers) == 11
    for missing, answer in answers.items():
        assert answer.adequate and answer.substitute is not None, missing
        assert len(answer.ranking) == 10
        assert answer.ranking[0].shared, missing


def test_substitutes_match_what_the_objects_are_for(answers):
    # pairs a person would name: containers for containers, flat carriers for flat carriers
    chosen = {m: set(a.ties) for m, a in answers.items()}
    assert chosen["cup"] == {"to_go_cup"} and chosen["to_go_cup"] == {"cup"}
    assert chosen["bowl"] == {"plate"} and chosen["plate"] == {"bowl"}
    assert chosen["tray"] == {"book"} and chosen["book"] == {"tray"}
    for box in BOXES:
        assert chosen[box] <= BOXES - {box}, box


def test_a_task_reweights_the_real_ranking(real_run, rocs_config):
    with Store(real_run) as store:
        kb = load_kb(store)
    plain = substitute(kb, "tray", ["plate", "book", "ball"], config=rocs_config.substitution)
    served = substitute(kb, "tray", ["plate", "book", "ball"], task="serve", config=rocs_config.substitution)
    support = {c.candidate: c.contributions["support"] for c in plain.ranking}
    served_support = {c.candidate: c.contributions["support"] for c in served.ranking}
    # serve needs support: its contribution doubles (task_weight 4 / functional_weight 2)
    assert served_support == {c: 2 * v for c, v in support.items()}
    assert served.self_score > plain.self_score
