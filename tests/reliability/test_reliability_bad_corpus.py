"""Every case of the bad-input corpus (tests/data/bad/) gets a clear error and leaves the
store as it was; the committed corpus is exactly what its generator writes."""

from __future__ import annotations

import filecmp
import shutil

import pytest
from typer.testing import CliRunner

import bad_corpus
from rocs.cli import app
from rocs.config import load_config
from rocs.dataset import import_rocs
from rocs.core.errors import RocsError
from rocs.store import Store
from rocs_testing import DEFAULT_CONFIG

runner = CliRunner()


def _tree(root):
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file())


def test_committed_corpus_is_what_the_generator_writes(tmp_path):
    fresh = bad_corpus.write_corpus(tmp_path / "bad")
    assert _tree(fresh) == _tree(bad_corpus.CORPUS)
    for rel in _tree(fresh):
        assert filecmp.cmp(fresh / rel, bad_corpus.CORPUS / rel, shallow=False), rel


@pytest.fixture
def stored_run(tmp_path):
    """A store that already holds good data: a bad import must not change it."""
    good = tmp_path / "good"
    good.mkdir()
    for name, text in bad_corpus.GOOD_FILES.items():
        (good / name).write_text(text)
    with Store(tmp_path / "run", create=True) as store:
        import_rocs(good, store, config_json={}, config_hash="good")
        snapshot = (store.counts(), store.measurements(), store.runs())
    return tmp_path / "run", snapshot


@pytest.mark.parametrize("name", sorted(bad_corpus.CSV_CASES))
def test_bad_csv_is_refused_and_the_store_unchanged(stored_run, name):
    run, snapshot = stored_run
    case = bad_corpus.CSV_CASES[name]
    result = runner.invoke(app, ["import-rocs", str(bad_corpus.CORPUS / "csv" / name), str(run), "--config", str(DEFAULT_CONFIG)])
    assert result.exit_code == 2, result.output
    assert case.message in result.output
    assert result.output.startswith("error: ")  # a message, not a traceback
    with Store(run) as store:
        assert (store.counts(), store.measurements(), store.runs()) == snapshot


@pytest.mark.parametrize("name", sorted(n for n in bad_corpus.CONFIG_CASES if n != "unknown_class_in_profile"))
def test_bad_config_names_file_and_key(name):
    path = bad_corpus.CORPUS / "config" / f"{name}.yaml"
    with pytest.raises(RocsError) as err:
        load_config(path)
    assert str(path) in str(err.value)
    assert bad_corpus.CONFIG_CASES[name].message in str(err.value)


def test_unknown_class_in_a_profile_stops_before_any_store_is_made(tmp_path):
    path = tmp_path / "rocs.yaml"
    # the profile needs the real catalog path, which is relative to the project root
    shutil.copy(bad_corpus.CORPUS / "config" / "unknown_class_in_profile.yaml", path)
    text = path.read_text().replace("acquisition:\n", f"acquisition:\n  catalog: {DEFAULT_CONFIG.parent / 'catalog' / 'household.yaml'}\n")
    path.write_text(text)
    result = runner.invoke(app, ["run", "--profile", "odd", "--out", str(tmp_path / "run"), "--config", str(path)])
    assert result.exit_code == 2, result.output
    assert bad_corpus.CONFIG_CASES["unknown_class_in_profile"].message in result.output
    assert not (tmp_path / "run" / "store.sqlite").exists()


def test_query_with_a_syntax_error_names_the_line(real_run):
    result = runner.invoke(app, ["query", str(real_run), str(bad_corpus.CORPUS / "asp" / "syntax_error.lp")])
    assert result.exit_code == 2, result.output
    assert "syntax_error.lp:2" in result.output


def test_unknown_class_in_a_substitution_is_named(real_run):
    result = runner.invoke(app, ["substitute", str(real_run), "--missing", "unicorn", "--available", "plate,book"])
    assert result.exit_code == 2
    assert "unicorn" in result.output
