"""Same seed, same bytes: two twin runs export identical files; another seed changes the
numbers but not the schema."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from rocs.config import load_config
from rocs.main_job import run_main_job
from rocs_testing import DEFAULT_CONFIG


def _config(tmp_path: Path, seed: int):
    text = DEFAULT_CONFIG.read_text()
    text = text.replace("    quick: {instances: 2, repetitions: 2}", "    quick: {instances: 2, repetitions: 2}\n    one: {classes: [cup], instances: 1, repetitions: 2}")
    text = re.sub(r"(acquisition:\n(?:.*\n)*?  seed: )0", rf"\g<1>{seed}", text, count=1)
    path = tmp_path / f"rocs-{seed}.yaml"
    path.write_text(text)
    cfg = load_config(path)
    assert cfg.acquisition.seed == seed
    return cfg


def _files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def exports(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("determinism")
    out = {}
    for name, seed in (("a", 0), ("b", 0), ("c", 1)):
        run_main_job(_config(tmp, seed), "one", tmp / name, report=False)
        out[name] = _files(tmp / name / "exports")
    return out


def test_same_seed_gives_byte_identical_exports(exports):
    assert exports["a"].keys() == exports["b"].keys()
    assert len(exports["a"]) >= 8
    for name in exports["a"]:
        assert exports["a"][name] == exports["b"][name], name


def test_another_seed_changes_values_not_schema(exports):
    a, c = exports["a"], exports["c"]
    assert a.keys() == c.keys()
    assert a["rocs-csv/size.csv"] != c["rocs-csv/size.csv"]  # the sensor noise differs
    for name in a:
        if name.endswith(".csv"):
            assert a[name].splitlines()[0] == c[name].splitlines()[0], name  # same header
    predicates = lambda text: sorted({m.group(1) for m in re.finditer(rb"^([a-z_]+)\(", text, re.M)})
    assert predicates(a["kb.lp"]) == predicates(c["kb.lp"])
