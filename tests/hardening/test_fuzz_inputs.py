"""Property-based fuzzing of the doors a user's input comes through: the dataset CSV
reader, the YAML configuration reader and ``rocs query``.

Each input either is refused with a :class:`RocsError` that says something, or is
accepted and then leaves a store whose invariants hold: names follow the name rule,
values are finite and in their physical range, SQLite's integrity check passes, and the
rocs-csv export reads back to the same records. ``make test`` runs a bounded number of
examples; ``ROCS_FUZZ_SCALE=20`` multiplies them (``benchmarks/bench_hardening.py`` does,
and reports how many inputs were tried and how they ended, with ``ROCS_FUZZ_LOG``).
"""

from __future__ import annotations

import math
import os
import sqlite3
import tempfile
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rocs.config import load_config
from rocs.core.errors import RocsError
from rocs.core.limits import LimitsConfig
from rocs.core.names import check_instance_name
from rocs.core.ranges import check_value
from rocs.dataset import read_rocs_dir, store_import, write_rocs_dir
from rocs.store import STORE_FILE, Store

SCALE = int(os.environ.get("ROCS_FUZZ_SCALE", "1"))


def _examples(n: int) -> int:
    return n * SCALE


def _log(door: str, outcome: str) -> None:
    path = os.environ.get("ROCS_FUZZ_LOG")
    if path:
        with open(path, "a", encoding="utf-8") as handle:
            handle.write(f"{door}\t{outcome}\n")


def _refused(door: str, exc: RocsError) -> None:
    message = str(exc)
    assert message.strip(), "a refusal must say why"
    assert len(message) < 5000, "a refusal must not copy its input back"
    _log(door, "refused")


# -- CSV ---------------------------------------------------------------------------------------

text = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=20)
odd_names = st.one_of(st.sampled_from(["cup_01_1", "cup_1_0", "zz_\u0661_1", "cu\x00p_1_1", "_1_1", "cup_1", "1_1_1", "cup_1_1001", "c" * 70 + "_1_1"]), text)
odd_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["1_000", "\uff11", "1e308", "-0", "0x10", " 0.5", "", "nan", "1e-400", "\u0663", "0.5\t", "+.5", "5."]),
    text,
)
in_range = st.floats(min_value=0.001, max_value=1.0)


@st.composite
def datasets(draw):
    """A valid size.csv and weight.csv, then up to three mutations of their lines."""
    classes = draw(st.lists(st.from_regex(r"\A[a-z][a-z_]{0,5}[a-z]\Z"), min_size=1, max_size=2, unique=True))
    keys = [f"{c}_{n}_{r}" for c in classes for n in range(1, draw(st.integers(1, 2)) + 1) for r in range(1, draw(st.integers(1, 2)) + 1)]
    files = {
        "size.csv": ["instance_name,length,width,height"] + [f"{k},{draw(in_range)!r},1.0,{draw(in_range)!r}" for k in keys],
        "weight.csv": ["instance_name,weight"] + [f"{k},{draw(in_range)!r}" for k in keys],
    }
    for _ in range(draw(st.integers(0, 3))):
        lines = files[draw(st.sampled_from(sorted(files)))]
        i = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["name", "value", "drop", "duplicate", "garbage", "quote"]))
        cells = lines[i].split(",")
        if kind == "name":
            cells[0] = draw(odd_names)
        elif kind == "value" and len(cells) > 1:
            cells[draw(st.integers(1, len(cells) - 1))] = draw(odd_numbers)
        elif kind == "drop":
            del lines[i]
            continue
        elif kind == "duplicate":
            lines.insert(i, lines[i])
            continue
        elif kind == "garbage":
            lines.insert(i, draw(text))
            continue
        elif kind == "quote":
            cells[0] = '"' + cells[0]
        lines[i] = ",".join(cells)
    return {name: "\n".join(lines) + "\n" for name, lines in files.items()}


def _check_store(run: Path, limits: LimitsConfig) -> None:
    with sqlite3.connect(run / STORE_FILE) as conn:
        assert conn.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
    with Store(run) as store:
        for name in store.instances():
            check_instance_name(name, "stored instance")
        for m in store.measurements():
            assert math.isfinite(m.value)
            assert check_value(m.property, m.dimension, m.value, limits) == ""


@settings(max_examples=_examples(80), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(files=datasets())
def test_any_dataset_is_refused_with_a_message_or_stored_intact(files):
    limits = LimitsConfig()
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "src"
        src.mkdir()
        for name, content in files.items():
            (src / name).write_text(content, encoding="utf-8")
        try:
            result = read_rocs_dir(src, limits)
        except RocsError as exc:
            _refused("csv", exc)
            return
        run = Path(tmp) / "run"
        with Store(run, create=True) as store:
            store_import(result, src, store, config_json={}, config_hash="fuzz")
        _check_store(run, limits)
        with Store(run) as store:
            write_rocs_dir(store, Path(tmp) / "out")
        again = read_rocs_dir(Path(tmp) / "out", limits)
        assert sorted((r.instance, r.repetition, r.experiment, sorted(r.values.items())) for r in again.records) == sorted(
            (r.instance, r.repetition, r.experiment, sorted(r.values.items())) for r in result.records
        )
        _log("csv", "accepted")


# -- YAML --------------------------------------------------------------------------------------

scalars = st.one_of(st.none(), st.booleans(), st.integers(-(2**70), 2**70), st.floats(), text)
keys = st.sampled_from(["knowledge", "k_default", "k", "n_init", "seed", "size", "limits", "max_k", "query_seconds", "scaling", "extraction", "voxel_leaf", "x"])
documents = st.one_of(
    st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(keys, inner, max_size=4)), max_leaves=12),
    # the real shape with odd values, so that validation, not the shape, is what is tried
    st.fixed_dictionaries({}, optional={
        "knowledge": st.fixed_dictionaries({}, optional={"k_default": st.one_of(st.integers(-3, 100), scalars), "seed": st.one_of(st.integers(-1, 2**33), scalars),
                                                         "n_init": st.integers(-1, 5000), "k": st.dictionaries(st.sampled_from(["size", "flatness", "colour"]), st.integers(-1, 80), max_size=2)}),
        "limits": st.fixed_dictionaries({}, optional={"max_k": st.one_of(st.integers(-1, 200), scalars), "query_seconds": st.one_of(st.floats(), scalars)}),
    }),
)
mutations = st.sampled_from(["", "\nknowledge: {k_default: 3}\nknowledge: {}\n", "&a [*a]\n", "a: &x [1,2]\nb: *x\n", "\t", "{", "!!python/object:os.system x\n", "- [" * 50])


@settings(max_examples=_examples(200), deadline=None)
@given(document=documents, mutation=mutations, where=st.integers(0, 400))
def test_any_yaml_is_refused_with_a_message_or_validated(document, mutation, where):
    text = yaml.safe_dump(document, allow_unicode=True) if not isinstance(document, str) else document
    text = text[:where] + mutation + text[where:]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "rocs.yaml"
        path.write_text(text, encoding="utf-8")
        try:
            cfg = load_config(path)
        except RocsError as exc:
            _refused("yaml", exc)
            return
    assert cfg.knowledge.k_default <= cfg.limits.max_k and 0 <= cfg.knowledge.seed < 2**32
    _log("yaml", "accepted")


# -- rocs query --------------------------------------------------------------------------------

atoms = st.sampled_from(["class(X)", "holds(X, Q)", "quality(Q)", "p(X)", "not p(X)", "X = 1..5", "p(X+1)", "#count{ X : class(X) } = N",
                         "available(X)", "q(\"\\u0000\")", "p(1..10000000)", "X < Y", "#sum{ X : p(X) } > 3"])
heads = st.sampled_from(["p(X)", "q(X)", "", "{ p(X) }", "p(1..3)", "#show p/1", "#const n = 3", "#script (python) x #end", "#include \"/etc/passwd\""])


@st.composite
def programs(draw):
    rules = ["c(X) :- class(X).", "#show c/1."] if draw(st.booleans()) else []
    for _ in range(draw(st.integers(0, 3))):
        head, body = draw(heads), draw(st.lists(atoms, max_size=3))
        rules.append(f"{head} :- {', '.join(body)}." if body else f"{head}.")
    if draw(st.booleans()):
        rules.append(draw(st.text(max_size=20)))
    return "\n".join(rules) + "\n"


@settings(max_examples=_examples(12), deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(program=programs())
def test_any_query_is_refused_with_a_message_or_answered(small_run, program):
    from reasoning.query import run_query
    from rocs.knowledge import load_kb

    before = (small_run / STORE_FILE).read_bytes()
    with Store(small_run) as store:
        kb = load_kb(store)
    try:
        result = run_query(kb, program, limits=LimitsConfig(query_seconds=5.0, query_memory_mb=512))
    except RocsError as exc:
        _refused("query", exc)
    else:
        assert result.answer_sets is not None
        _log("query", "accepted")
    assert (small_run / STORE_FILE).read_bytes() == before
