"""Substitution against the held-out human choices, on the real KB."""

from __future__ import annotations

import pytest

from rocs.core.errors import RocsError
from rocs.evaluation.human_agreement import DEFAULT_SCENARIOS, evaluate, load_scenarios, markdown
from rocs.knowledge import load_kb
from rocs.store import Store
from rocs_testing import ROOT


def test_real_kb_answers_every_scenario_three_ways(real_run, rocs_config):
    scenarios = load_scenarios(ROOT / DEFAULT_SCENARIOS)
    assert len(scenarios) == 11 and any(not s.human_choices for s in scenarios)
    with Store(real_run) as store:
        result = evaluate(load_kb(store), scenarios, rocs_config)
    assert result["n"] == 11 and not result["has_absolute"]
    for row in result["scenarios"]:
        # without absolute properties the task asks the same question either way
        assert row["task_ten"] == row["task_absolute"]
        for mode in ("similarity", "task_ten", "task_absolute"):
            answer = row[mode]
            assert answer["agrees"] == (answer["substitute"] in row["human_choices"] if row["human_choices"] else answer["substitute"] is None)
    assert result["agreement"]["task_ten"] == sum(r["task_ten"]["agrees"] for r in result["scenarios"])
    assert "not evaluable" in result["scenarios"][0]["task_absolute"]["explanation"]
    assert "published RoCS dataset has none" in markdown({"real": result}, "x")


def test_a_scenario_file_without_scenarios_is_a_clear_error(tmp_path):
    bad = tmp_path / "s.yaml"
    bad.write_text("scenarios:\n  - {id: 0, task: hold_liquid}\n")
    with pytest.raises(RocsError, match="scenario 0: missing or malformed field"):
        load_scenarios(bad)
