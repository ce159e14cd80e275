"""ASP facts: clingo grounds the exported file, and its atoms are the stored knowledge."""

from __future__ import annotations

from dataclasses import replace

from collections import Counter

import clingo
import clingo.ast
import pytest

from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from kb_exporters.asp import facts, per_mille, symbol_name, term
from rocs.core.errors import RocsError
from rocs.store import Store


def ground(path) -> dict[str, list[tuple]]:
    """Every atom of the one model of the facts in ``path``, by predicate, with names
    decoded back to Python strings."""
    ctl = clingo.Control(["--warn=none"])
    ctl.load(str(path))
    ctl.ground([("base", [])])
    atoms: dict[str, list[tuple]] = {}
    with ctl.solve(yield_=True) as handle:
        models = list(handle)
        assert len(models) == 1
        for sym in models[0].symbols(atoms=True):
            args = tuple(a.number if a.type == clingo.SymbolType.Number else symbol_name(a) for a in sym.arguments)
            atoms.setdefault(f"{sym.name}/{len(sym.arguments)}", []).append(args)
    return atoms


def export_asp(run, tmp_path, **options):
    out = tmp_path / "kb.lp"
    with Store(run) as store:
        source = ExportSource(store)
        EXPORTERS["asp"].export(source, out, ExportOptions(**options))
        return source.kb, store.memberships(), store.holds(), store.measurements(), out


def test_membership_atoms_equal_stored_memberships(generated_run, tmp_path):
    kb, memberships, holds, _, out = export_asp(generated_run, tmp_path)
    atoms = ground(out)
    assert len(memberships) > len(kb.classes)  # some class splits over qualities
    assert len(atoms["membership/3"]) == len(memberships)
    assert sorted(atoms["membership/3"]) == sorted((m.class_name, m.quality, per_mille(m.proportion)) for m in memberships)
    assert sorted(atoms["holds/2"]) == sorted((h.instance, h.quality) for h in holds)
    assert sorted(atoms["class/1"]) == [(c,) for c in kb.classes]
    assert sorted(atoms["instance_of/2"]) == sorted(kb.instances.items())
    sizes = Counter(kb.instances.values())
    assert sorted(atoms["class_size/2"]) == sorted(sizes.items())
    assert len(atoms["quality/2"]) == len(kb.qualities)
    assert ("seed_kmeans", "0") in atoms["provenance/2"]


def test_per_mille_memberships_of_one_class_sum_to_1000_per_property(generated_run, tmp_path):
    kb, *_, out = export_asp(generated_run, tmp_path)
    atoms = ground(out)
    prop_of = {q: p for q, p in atoms["quality/2"]}
    totals = Counter()
    for cls, q, m in atoms["membership/3"]:
        totals[(cls, prop_of[q])] += m
    # 4 instances per class: proportions are multiples of 1/4, exact in per mille
    assert set(totals.values()) == {1000}
    assert len(totals) == len(kb.classes) * len(kb.properties)


def test_classes_only_leaves_out_instances_and_holds(generated_run, tmp_path):
    _, memberships, _, _, out = export_asp(generated_run, tmp_path, classes_only=True)
    atoms = ground(out)
    assert "holds/2" not in atoms and "instance/1" not in atoms and "instance_of/2" not in atoms
    assert len(atoms["membership/3"]) == len(memberships)


def test_measurements_are_integer_micro_units(generated_run, tmp_path):
    _, _, _, rows, out = export_asp(generated_run, tmp_path, measurements=True)
    atoms = ground(out)
    assert len(atoms["measured/5"]) == len(rows)
    row = rows[0]
    assert (row.instance, row.property, row.dimension, row.repetition, round(row.value * 1_000_000)) in atoms["measured/5"]


def test_a_name_ending_in_a_newline_is_quoted_not_pasted():
    # "abc\n" once matched the constant pattern (re's "$" matches before a final
    # newline) and came back from clingo as "abc".
    assert term("abc\n") == '"abc\\n"'
    assert term("abc") == "abc"


def test_a_nul_character_is_refused_with_a_clear_error():
    with pytest.raises(RocsError, match="NUL"):
        term("a\x00b")


def _stored_kb_and_rows(run):
    with Store(run) as store:
        source = ExportSource(store)
        return source.kb, store.measurements()


def test_a_crafted_property_name_of_a_measurement_adds_no_rule(generated_run, tmp_path):
    kb, rows = _stored_kb_and_rows(generated_run)
    # The store's property column is free text. Pasted, this name closes the fact, adds
    # a rule and opens a fact that the rest of the line completes.
    crafted = "x,d,1,1). evil :- measured(I,P,D,R,V). m(a"
    row = replace(rows[0], property=crafted)
    program = facts(kb, ExportOptions(), [row])
    statements = []
    clingo.ast.parse_string(program, statements.append)
    rules = [s for s in statements if s.ast_type == clingo.ast.ASTType.Rule]
    assert rules and all(not r.body for r in rules)
    assert len(rules) == len(program.splitlines()) - 1  # one fact per line after the comment
    out = tmp_path / "kb.lp"
    out.write_text(program, encoding="utf-8")
    atoms = ground(out)
    assert "evil/0" not in atoms and "m/4" not in atoms
    assert atoms["measured/5"] == [(row.instance, crafted, row.dimension, row.repetition, round(row.value * 1_000_000))]


@pytest.mark.parametrize("value", [2148.0, -2148.0, float("inf"), float("nan")])
def test_a_measurement_beyond_clingo_integers_is_a_clear_error(generated_run, value):
    kb, rows = _stored_kb_and_rows(generated_run)
    row = replace(rows[0], value=value)
    with pytest.raises(RocsError, match=f"measurement of '{row.instance}', '{row.property}'.*32-bit"):
        facts(kb, ExportOptions(), [row])


def test_the_largest_measurement_clingo_holds_is_exported_exactly(generated_run, tmp_path):
    kb, rows = _stored_kb_and_rows(generated_run)
    rows = [replace(rows[0], value=2147.483647), replace(rows[1], value=-2147.483648)]
    out = tmp_path / "kb.lp"
    out.write_text(facts(kb, ExportOptions(), rows), encoding="utf-8")
    assert sorted(m[-1] for m in ground(out)["measured/5"]) == [-(2**31), 2**31 - 1]
