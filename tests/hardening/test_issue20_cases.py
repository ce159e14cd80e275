"""The numbered cases of issue 20, each as a test: every one is refused with exit status
2 and a message naming the file or value, never a traceback, and changes no file.

Where a case hung or ate memory before (a 10^20 repetition number, a YAML bomb, a FIFO),
it runs in a child process with a timeout, so that the test fails instead of hanging.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import sqlite3
from contextlib import contextmanager
from pathlib import Path

import pytest

from rocs.dataset import write_rocs_dir
from rocs.evaluation.table import Table, TextTable
from rocs.store import STORE_FILE, Store

from conftest import assert_batch_refused, assert_process_refused, assert_refused, cli, rocs_batch, rocs_process

WEIGHT = "instance_name,weight\ncup_1_1,0.3\ncup_1_2,0.3\n"
SIZE = "instance_name,length,width,height\ncup_1_1,0.8,1.0,0.9\ncup_1_2,0.81,1.0,0.9\n"


def _dataset(tmp_path: Path, name: str = "src", **files: str) -> Path:
    src = tmp_path / name
    src.mkdir()
    for stem, text in {"size": SIZE, "weight": WEIGHT, **files}.items():
        (src / f"{stem}.csv").write_text(text)
    return src


def _counts(run: Path) -> dict:
    with Store(run) as store:
        return store.counts()


@contextmanager
def _within(seconds: int):
    """Fail instead of hanging: a blocking ``open`` is interrupted by the alarm."""

    def _timeout(*_):
        raise TimeoutError(f"did not finish within {seconds} s")

    previous = signal.signal(signal.SIGALRM, _timeout)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


# -- 1. unbounded queries -----------------------------------------------------------------


def _limits_config(tmp_path: Path, **limits) -> Path:
    path = tmp_path / "limits.yaml"
    path.write_text("limits:\n" + "".join(f"  {k}: {v}\n" for k, v in limits.items()))
    return path


def test_case_1_a_query_that_grounds_without_end_is_stopped_at_the_memory_limit(small_run, tmp_path):
    program = tmp_path / "h.lp"
    program.write_text("p(1..100000000).\n")
    cfg = _limits_config(tmp_path, query_memory_mb=256, query_seconds=60)
    proc = rocs_process("query", small_run, program, "--config", cfg, timeout=90)
    assert_process_refused(proc, "h.lp", "more than 256 MiB", "limits.query_memory_mb")


def test_case_1_infinite_recursion_is_stopped_at_the_time_limit(small_run, tmp_path):
    from reasoning.query import run_query
    from rocs.core.errors import RocsError
    from rocs.core.limits import LimitsConfig
    from rocs.knowledge import load_kb

    with Store(small_run) as store:
        kb = load_kb(store)
    # 4 GiB: the time limit, not the memory one, must end it
    limits = LimitsConfig(query_seconds=3.0, query_memory_mb=4096)
    with pytest.raises(RocsError, match=r"longer than 3 s .*limits\.query_seconds"):
        run_query(kb, "p(0).\np(X+1) :- p(X).\n#show p/1.\n", limits=limits)


# -- 2. one row can exhaust memory ---------------------------------------------------------


@pytest.fixture(scope="module")
def hang_prone(tmp_path_factory):
    """Cases 2 and 4 in one child process with a timeout: before the fix the first built
    set(range(1, 10^20)) and the second's message grew by 100 MB/s."""
    tmp = tmp_path_factory.mktemp("hang_prone")
    src = _dataset(tmp, weight=WEIGHT + "cup_1_99999999999999999999,0.3\n")
    bomb = tmp / "bomb.yaml"
    bomb.write_text(_bomb())
    results = rocs_batch([["import-rocs", src, tmp / "run"], ["build-kb", tmp / "kb_run", "--config", bomb]], timeout=40)
    return tmp, results


def test_case_2_a_huge_repetition_number_is_refused_at_once(hang_prone):
    tmp, (imported, _) = hang_prone
    assert_batch_refused(imported, "weight.csv:4", "repetition '99999999999999999999' is above the limit 1000")
    assert not (tmp / "run").exists()


def test_case_2_a_huge_instance_number_is_refused(tmp_path):
    src = _dataset(tmp_path, weight=WEIGHT.replace("cup_1_2", "cup_123456789012_2"))
    assert_refused(cli("import-rocs", src, tmp_path / "run"), "weight.csv:3", "instance number '123456789012' is above the limit")


# -- 3. absurd values, and removing a bad import ---------------------------------------------


@pytest.mark.parametrize(
    ("value", "shown"),
    [("1e308", "1e+308 is outside the physical range (0, 100] kg"), ("1e200", "outside the physical range"),
     ("-0.2", "-0.2 is outside"), ("0", "0.0 is outside")],
)
def test_case_3_a_mass_outside_its_physical_range_is_refused_with_file_line_and_value(run_copy, tmp_path, value, shown):
    before = _counts(run_copy)
    src = _dataset(tmp_path, weight=f"instance_name,weight\ncup_1_1,0.3\ncup_1_2,{value}\n")
    assert_refused(cli("import-rocs", src, run_copy), "weight.csv:3", f"cup_1_2 is {value}", shown)
    assert _counts(run_copy) == before


def test_case_3_a_normalised_property_outside_its_range_is_refused(tmp_path):
    src = _dataset(tmp_path, size=SIZE.replace("0.81,1.0,0.9", "0.81,7.5,0.9"))
    assert_refused(cli("import-rocs", src, tmp_path / "run"), "size.csv:3", "column width of cup_1_2 is 7.5", "size.width")


def test_case_3_rocs_runs_remove_takes_one_import_out_and_the_store_builds_again(run_copy, small_source, tmp_path):
    extra = _dataset(tmp_path, size=SIZE.replace("cup", "mug"), weight=WEIGHT.replace("cup", "mug"))
    assert cli("import-rocs", extra, run_copy).exit_code == 0
    listed = json.loads(cli("runs", "list", run_copy, "--json").output)["runs"]
    assert [r["kind"] for r in listed] == ["import-rocs", "build-kb", "import-rocs"]
    bad_run = listed[2]["id"]
    assert listed[2]["observations"] == 4 and listed[2]["source"] == str(extra)
    result = cli("runs", "remove", bad_run, run_copy, "--json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report == {"run_id": bad_run, "observations": 4, "measurements": 8, "instances": 1, "knowledge_cleared": True}
    with Store(run_copy) as store:
        assert not any(name.startswith("mug") for name in store.instances())
        assert store.counts()["qualities"] == 0
    assert cli("build-kb", run_copy, "--k", "2").exit_code == 0
    # what is left is exactly the first import: its export equals a fresh import's
    fresh = tmp_path / "fresh"
    assert cli("import-rocs", small_source, fresh).exit_code == 0
    with Store(run_copy) as a, Store(fresh) as b:
        write_rocs_dir(a, tmp_path / "left")
        write_rocs_dir(b, tmp_path / "fresh_out")
    for f in sorted((tmp_path / "fresh_out").iterdir()):
        assert (tmp_path / "left" / f.name).read_bytes() == f.read_bytes()
    # a new run after a removal gets a fresh id, not one already taken
    assert cli("import-rocs", extra, run_copy).exit_code == 0
    ids = [r["id"] for r in json.loads(cli("runs", "list", run_copy, "--json").output)["runs"]]
    assert len(ids) == len(set(ids)) == 4


def test_case_3_removing_an_unknown_run_changes_nothing(run_copy):
    before = _counts(run_copy)
    assert_refused(cli("runs", "remove", "0099-import-rocs-x", run_copy), "run '0099-import-rocs-x' is not in", "rocs runs list")
    assert _counts(run_copy) == before


# -- 4. YAML bomb ------------------------------------------------------------------------------


def _bomb(levels: int = 9) -> str:
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + f"\nknowledge:\n  k: *a{levels - 1}\n"


def test_case_4_a_yaml_bomb_is_refused_fast_with_a_short_message(hang_prone):
    _, (_, built) = hang_prone
    assert_batch_refused(built, "bomb.yaml", "YAML expands to more than")
    assert len(built["output"]) < 1000


# -- 5. a NUL byte in a name -----------------------------------------------------------------


def test_case_5_a_nul_byte_in_a_name_is_refused_and_the_store_keeps_working(run_copy, tmp_path):
    before = _counts(run_copy)
    src = _dataset(tmp_path, weight=WEIGHT.replace("cup_1_2", "cu\x00p_1_2"), size=SIZE.replace("cup_1_2", "cu\x00p_1_2"))
    assert_refused(cli("import-rocs", src, run_copy), "size.csv:3", "U+0000 NULL")
    assert _counts(run_copy) == before
    program = tmp_path / "q.lp"
    program.write_text("c(X) :- class(X).\n#show c/1.\n")
    assert cli("query", run_copy, program).exit_code == 0
    assert cli("export", "asp", run_copy, "--out", tmp_path / "kb.lp").exit_code == 0


# -- 6. tracebacks instead of messages ---------------------------------------------------------


@pytest.mark.parametrize("seed", [-1, 2**32])
def test_case_6_a_seed_outside_the_generator_range_is_a_configuration_error(tmp_path, seed):
    config = tmp_path / "seed.yaml"
    config.write_text(f"knowledge:\n  seed: {seed}\n")
    assert_refused(cli("build-kb", tmp_path, "--config", config), "seed.yaml", "key knowledge.seed")


def test_case_6_a_directory_as_config_is_an_error(tmp_path):
    assert_refused(cli("build-kb", tmp_path, "--config", tmp_path), str(tmp_path), "is a directory")


def test_case_6_a_directory_as_a_dataset_file_is_an_error(tmp_path):
    src = _dataset(tmp_path)
    (src / "flatness.csv").mkdir()
    assert_refused(cli("import-rocs", src, tmp_path / "run"), "flatness.csv: is a directory")
    assert not (tmp_path / "run").exists()


@pytest.fixture(scope="module")
def held_to_permissions(world_dir, small_run):
    """Cases 6 (an unreadable file) and 8 (a read-only store) in one child process held to
    file permissions (root without the capabilities that bypass them)."""
    src = world_dir / "unreadable_src"
    shutil.rmtree(src, ignore_errors=True)
    src.mkdir(mode=0o755)
    (src / "size.csv").write_text(SIZE)
    (src / "weight.csv").write_text(WEIGHT)
    (src / "weight.csv").chmod(0o000)  # unreadable, even for its owner without the capabilities
    out = world_dir / "unreadable_out"
    out.mkdir(mode=0o777, exist_ok=True)
    out.chmod(0o777)
    run = world_dir / "readonly_run"
    shutil.rmtree(run, ignore_errors=True)
    shutil.copytree(small_run, run)
    for f in run.iterdir():
        f.chmod(0o444)
    run.chmod(0o555)
    before = {f.name: f.read_bytes() for f in run.iterdir()}
    results = rocs_batch([["import-rocs", src, out / "run"], ["info", run, "--json"], ["build-kb", run]], unprivileged=True)
    return {"out": out, "run": run, "before": before, "results": results}


def test_case_6_an_unreadable_dataset_file_is_an_error_without_roots_privileges(held_to_permissions):
    assert_batch_refused(held_to_permissions["results"][0], "weight.csv: dataset file is not readable (permission denied)")
    assert not (held_to_permissions["out"] / "run").exists()


@pytest.mark.parametrize("command", ["import-rocs", "acquire"])
def test_case_6_a_run_directory_that_is_a_file_is_an_error(tmp_path, small_source, command):
    run = tmp_path / "run"
    run.write_text("not a directory")
    args = ("import-rocs", small_source, run) if command == "import-rocs" else ("acquire", "--out", run, "--classes", "cup", "--instances", "1", "--repetitions", "1")
    assert_refused(cli(*args), f"{run}: is a file, expected a run directory")
    assert run.read_text() == "not a directory"


def test_case_6_a_non_integer_schema_version_is_an_error(run_copy):
    with sqlite3.connect(run_copy / STORE_FILE) as conn:
        conn.execute("UPDATE meta SET value = 'one' WHERE key = 'schema_version'")
    assert_refused(cli("info", run_copy), "damaged store: meta.schema_version is 'one'", "to recover")


def test_case_6_a_missing_table_is_an_error(run_copy):
    with sqlite3.connect(run_copy / STORE_FILE) as conn:
        conn.execute("DROP TABLE memberships")
    assert_refused(cli("info", run_copy), "damaged store: table(s) memberships missing")


def _corrupt(store_file: Path) -> None:
    """Overwrite every page after the schema's with garbage, as a failing disk would."""
    with sqlite3.connect(store_file) as conn:
        conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        page = conn.execute("PRAGMA page_size").fetchone()[0]
    data = bytearray(store_file.read_bytes())
    for start in range(2 * page, len(data), page):
        data[start + 100 : start + 400] = b"\xa5" * 300
    store_file.write_bytes(bytes(data))


def test_case_6_corrupted_pages_are_an_error_on_read(run_copy, tmp_path):
    _corrupt(run_copy / STORE_FILE)
    result = cli("export", "asp", run_copy, "--out", tmp_path / "kb.lp")
    assert_refused(result)
    assert "malformed" in result.output or "damaged" in result.output or "not a database" in result.output


def test_case_6_an_export_target_that_cannot_be_written_is_an_error(small_run, tmp_path):
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    assert_refused(cli("export", "asp", small_run, "--out", blocker / "kb.lp"), str(blocker))


def test_case_6_a_full_disk_is_an_error(small_run):
    # /dev/full answers every write with ENOSPC, as a full disk does
    assert_refused(cli("export", "asp", small_run, "--out", "/dev/full"), "No space left on device", "free some space")


def test_case_6_evaluate_report_out_pointing_at_a_file_is_an_error(small_run, tmp_path):
    target = tmp_path / "report.md"
    target.write_text("mine")
    assert_refused(cli("evaluate", "report", small_run, "--out", target), f"{target}: --out is a file, expected a directory")
    assert target.read_text() == "mine"


# -- 7. a corrupted store is not written to ----------------------------------------------------


def test_case_7_an_import_into_a_corrupted_store_is_refused_and_writes_nothing(run_copy, tmp_path):
    store_file = run_copy / STORE_FILE
    _corrupt(store_file)
    before = store_file.read_bytes()
    src = _dataset(tmp_path, size=SIZE.replace("cup", "mug"), weight=WEIGHT.replace("cup", "mug"))
    output = assert_refused(cli("import-rocs", src, run_copy))
    assert "damaged store" in output or "malformed" in output
    assert "to recover" in output or "restore" in output
    assert store_file.read_bytes() == before


# -- 8. read-only stores ---------------------------------------------------------------------------


def test_case_8_a_read_only_store_opens_for_reading_and_refuses_writes(held_to_permissions):
    info, build = held_to_permissions["results"][1:]
    assert info["exit_code"] == 0, info
    assert json.loads(info["output"])["counts"]["instances"] == 6
    assert_batch_refused(build, "the store is read-only for this user")
    run = held_to_permissions["run"]
    assert {f.name: f.read_bytes() for f in run.iterdir()} == held_to_permissions["before"]


# -- 9. failed and no-op commands change no files ---------------------------------------------------


def test_case_9_a_missing_source_creates_no_store(tmp_path):
    assert_refused(cli("import-rocs", tmp_path / "nowhere", tmp_path / "run"), "nowhere: no such directory")
    assert not (tmp_path / "run").exists()


def test_case_9_acquire_with_an_unknown_backend_leaves_no_run_row_and_no_new_store(run_copy, tmp_path):
    before = _counts(run_copy)
    args = ("--classes", "cup", "--instances", "1", "--repetitions", "1", "--backend", "nope")
    assert_refused(cli("acquire", "--out", run_copy, *args), "backend 'nope' is not available")
    assert _counts(run_copy) == before
    assert_refused(cli("acquire", "--out", tmp_path / "new" / "run", *args), "backend 'nope'")
    assert not (tmp_path / "new").exists()


def test_case_9_a_header_only_import_is_an_error_without_a_run_row(run_copy, tmp_path):
    before = _counts(run_copy)
    src = _dataset(tmp_path, size="instance_name,length,width,height\n", weight="instance_name,weight\n")
    assert_refused(cli("import-rocs", src, run_copy), "hold a header but no observations", "no run is recorded")
    assert _counts(run_copy) == before
    assert_refused(cli("import-rocs", src, tmp_path / "new"))
    assert not (tmp_path / "new").exists()


def test_case_9_rocs_info_does_not_write_into_an_empty_file(tmp_path):
    (tmp_path / STORE_FILE).write_bytes(b"")
    assert_refused(cli("info", tmp_path), "empty database, not a RoCS store")
    assert (tmp_path / STORE_FILE).stat().st_size == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [STORE_FILE]


# -- 10. rocs-csv round-trips what it exports --------------------------------------------------------


def test_case_10_rocs_csv_round_trips_real_data_plus_a_dataset_with_some_property_files(real_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(real_run, run)
    partial = _dataset(tmp_path, "partial", size=SIZE.replace("cup", "mug"), weight=WEIGHT.replace("cup", "mug"))
    assert cli("import-rocs", partial, run).exit_code == 0
    assert cli("export", "rocs-csv", run, "--out", tmp_path / "out1").exit_code == 0
    result = cli("import-rocs", tmp_path / "out1", tmp_path / "again")
    assert result.exit_code == 0, result.output
    assert cli("export", "rocs-csv", tmp_path / "again", "--out", tmp_path / "out2").exit_code == 0
    # the data files byte for byte; provenance.json lists each store's own runs
    first, second = sorted((tmp_path / "out1").glob("*.csv")), sorted((tmp_path / "out2").glob("*.csv"))
    assert [f.name for f in first] == [f.name for f in second] and len(first) == 10
    for a, b in zip(first, second):
        assert a.read_bytes() == b.read_bytes(), a.name
    with Store(run) as a, Store(tmp_path / "again") as b:
        def values(store):
            return sorted((m.instance, m.repetition, m.property, m.dimension, m.value) for m in store.measurements()
                          if m.experiment != "functional")
        assert values(a) == values(b)


# -- 11. silent leniency -----------------------------------------------------------------------------


@pytest.mark.parametrize("cell", ["1_000", "\uff10.3", "\u0663", " 0.3\u00a0"])
def test_case_11_numbers_are_plain_ascii_decimals(tmp_path, cell):
    src = _dataset(tmp_path, weight=f"instance_name,weight\ncup_1_1,0.3\ncup_1_2,{cell}\n")
    assert_refused(cli("import-rocs", src, tmp_path / "run"), "weight.csv:3", "not a number")


def test_case_11_look_alike_digits_in_names_are_refused_not_folded(tmp_path):
    src = _dataset(tmp_path, weight=WEIGHT + "zz_\u0661_1,0.3\n")
    assert_refused(cli("import-rocs", src, tmp_path / "run"), "weight.csv:4", "U+0661 ARABIC-INDIC DIGIT ONE")


def test_case_11_k_default_true_is_not_k_1(tmp_path):
    config = tmp_path / "k.yaml"
    config.write_text("knowledge:\n  k_default: true\n")
    assert_refused(cli("build-kb", tmp_path, "--config", config), "key knowledge.k_default", "valid integer")


def test_case_11_duplicate_yaml_keys_are_refused(tmp_path):
    config = tmp_path / "dup.yaml"
    config.write_text("knowledge:\n  k_default: 3\n  k_default: 5\n")
    assert_refused(cli("build-kb", tmp_path, "--config", config), "dup.yaml: duplicate key 'k_default' at line 3", "first at line 2")


def test_case_11_k_and_restarts_beyond_their_limits_are_refused(small_run, tmp_path):
    assert_refused(cli("build-kb", small_run, "--k", "1000"), "--k 1000 is above limits.max_k = 64")
    config = tmp_path / "n.yaml"
    config.write_text("knowledge:\n  n_init: 1000000000\n")
    assert_refused(cli("build-kb", small_run, "--config", config), "knowledge.n_init is 1000000000, above limits.max_restarts")


def test_case_11_fewer_qualities_than_k_are_reported(run_copy):
    result = cli("build-kb", run_copy, "--k", "7")
    assert result.exit_code == 0
    assert "note: size has 6 distinct instance value(s), so 6 qualities instead of k = 7" in result.output


def test_case_11_instances_beyond_the_catalog_are_refused(tmp_path):
    assert_refused(cli("acquire", "--out", tmp_path / "run", "--classes", "cup", "--instances", "50", "--repetitions", "1"),
                   "class 'cup' has 10 instance(s) in the catalog; 50 were asked for")
    assert not (tmp_path / "run").exists()


def test_case_11_a_class_given_twice_is_refused(tmp_path):
    assert_refused(cli("acquire", "--out", tmp_path / "run", "--classes", "cup,cup", "--instances", "1", "--repetitions", "1"),
                   "--classes names cup more than once")
    assert not (tmp_path / "run").exists()


def test_case_11_a_fifo_named_like_a_csv_is_refused_without_hanging(tmp_path):
    src = _dataset(tmp_path)
    os.mkfifo(src / "flatness.csv")
    with _within(20):
        assert_refused(cli("import-rocs", src, tmp_path / "run"), "flatness.csv: not a regular file")


def test_case_11_a_symlinked_dataset_file_is_refused_without_printing_the_target(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("root:SECRET-FIRST-LINE\n")
    src = _dataset(tmp_path)
    (src / "flatness.csv").symlink_to(secret)
    output = assert_refused(cli("import-rocs", src, tmp_path / "run"), "flatness.csv: dataset file is a symbolic link")
    assert "SECRET" not in output


def test_case_11_report_markdown_cells_are_escaped():
    import numpy as np

    hostile = "a|b\n## heading <script>"
    table = Table("t", "title", "class", (hostile,), ("x",), np.array([[1.0]]))
    text = TextTable("u", "title", ("name",), ((hostile,),))
    for markdown in (table.to_markdown(), text.to_markdown()):
        row = [line for line in markdown.splitlines() if "heading" in line]
        assert len(row) == 1 and "\\|" in row[0] and "\\<script\\>" in row[0]


def test_case_11_control_characters_never_reach_the_terminal(small_run, tmp_path):
    program = tmp_path / "q.lp"
    program.write_text("#show.\n")
    result = cli("query", small_run, program, "--available", "cup\x1b[2J")
    assert_refused(result, "--available")
    assert "\x1b" not in result.output


def test_case_3_an_extracted_value_outside_its_range_is_stored_as_failed():
    from rocs.properties.value import PropertyValue

    absurd = PropertyValue.ok("heaviness", 1e200).within_range()
    assert absurd.status == "failed" and absurd.value is None
    assert "1e+200 is outside the physical range (0, 100] kg of heaviness.weight" in absurd.reason
    assert PropertyValue.ok("heaviness", 0.3).within_range().status == "ok"
    assert PropertyValue.ok("size", 0.5, 1.0, 0.2).within_range().value == (0.5, 1.0, 0.2)
