"""Generator of the bad-input corpus in tests/data/bad/ (run this file to rewrite it).

Every case is a small file or dataset directory with one defect, and the message its
error must contain. ``tests/reliability/test_reliability_bad_corpus.py`` checks that the
committed corpus is exactly what this generator writes, and feeds each case to RoCS.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

CORPUS = Path(__file__).resolve().parent / "data" / "bad"

GOOD_FILES = {
    "size.csv": "instance_name,length,width,height\ncup_1_1,0.8,1.0,0.9\ncup_1_2,0.81,1.0,0.9\nplate_1_1,1.0,0.98,0.1\nplate_1_2,1.0,0.97,0.1\n",
    "flatness.csv": "instance_name,flatness\ncup_1_1,0.0\ncup_1_2,0.0\nplate_1_1,0.7\nplate_1_2,0.8\n",
    "weight.csv": "instance_name,weight\ncup_1_1,0.3\ncup_1_2,0.3\nplate_1_1,0.5\nplate_1_2,0.5\n",
}


@dataclass(frozen=True)
class CsvCase:
    """A dataset directory: the good files with ``file`` replaced by ``text``."""

    file: str
    text: str
    message: str


@dataclass(frozen=True)
class ConfigCase:
    """A ``rocs.yaml`` with one defect."""

    text: str
    message: str


CSV_CASES: dict[str, CsvCase] = {
    "broken_instance_name": CsvCase("flatness.csv", "instance_name,flatness\ncup_1_1,0.0\ncup_1_2,0.0\nplate_one_1,0.7\nplate_1_2,0.8\n", "flatness.csv:4: instance name 'plate_one_1'"),
    "non_numeric_value": CsvCase("weight.csv", "instance_name,weight\ncup_1_1,0.3\ncup_1_2,heavy\nplate_1_1,0.5\nplate_1_2,0.5\n", "weight.csv:3: column weight of cup_1_2 is 'heavy', not a number"),
    "nan_value": CsvCase("flatness.csv", "instance_name,flatness\ncup_1_1,NaN\ncup_1_2,0.0\nplate_1_1,0.7\nplate_1_2,0.8\n", "flatness.csv:2: column flatness of cup_1_1 is NaN, expected a finite number"),
    "infinite_value": CsvCase("size.csv", "instance_name,length,width,height\ncup_1_1,0.8,1.0,0.9\ncup_1_2,0.81,1.0,-inf\nplate_1_1,1.0,0.98,0.1\nplate_1_2,1.0,0.97,0.1\n", "size.csv:3: column height of cup_1_2 is -inf, expected a finite number"),
    "missing_repetition": CsvCase("weight.csv", "instance_name,weight\ncup_1_1,0.3\nplate_1_1,0.5\nplate_1_2,0.5\n", "cup_1 repetition 2 missing from weight.csv"),
    "gap_in_repetitions": CsvCase("flatness.csv", "instance_name,flatness\ncup_1_1,0.0\ncup_1_3,0.0\nplate_1_1,0.7\nplate_1_2,0.8\n", "flatness.csv: cup_1 lacks repetition(s) [2]"),
    "duplicated_repetition": CsvCase("weight.csv", "instance_name,weight\ncup_1_1,0.3\ncup_1_2,0.3\ncup_1_2,0.31\nplate_1_1,0.5\nplate_1_2,0.5\n", "weight.csv:4: repetition 2 of cup_1 already given on line 3"),
    "empty_file": CsvCase("flatness.csv", "", "flatness.csv: empty file"),
    "truncated_file": CsvCase("size.csv", "instance_name,length,width,height\ncup_1_1,0.8,1.0,0.9\ncup_1_2,0.81,1.0,0.9\nplate_1_1,1.0,0.98,0.1\nplate_1_2,1.0,0.", "size.csv:5: plate_1_2 has 2 values, expected 3"),
    "mixed_dimensions": CsvCase("size.csv", "instance_name,length,width,height\ncup_1_1,0.8,1.0,0.9\ncup_1_2,0.81,1.0\nplate_1_1,1.0,0.98,0.1\nplate_1_2,1.0,0.97,0.1\n", "size.csv:3: cup_1_2 has 2 values, expected 3"),
    "unknown_property_file": CsvCase("colour.csv", "instance_name,colour\ncup_1_1,0.2\n", "colour.csv: unknown property file"),
    "wrong_header": CsvCase("size.csv", "instance_name,l,w,h\ncup_1_1,0.8,1.0,0.9\ncup_1_2,0.81,1.0,0.9\nplate_1_1,1.0,0.98,0.1\nplate_1_2,1.0,0.97,0.1\n", "size.csv:1: header instance_name,l,w,h does not name the dimensions of size"),
    "unterminated_quote": CsvCase("flatness.csv", 'instance_name,flatness\n"cup_1_1,0.0\ncup_1_2,0.0\n', "flatness.csv:2: malformed CSV (unexpected end of data"),
}

CONFIG_CASES: dict[str, ConfigCase] = {
    "malformed_yaml": ConfigCase("knowledge:\n  k_default: 4\n  k: {size: 3\n", "malformed YAML at line"),
    "tab_indented_yaml": ConfigCase("knowledge:\n\tk_default: 4\n", "malformed YAML at line 2"),
    "wrong_type": ConfigCase("knowledge:\n  n_init: lots\n", "key knowledge.n_init: Input should be a valid integer"),
    "negative_k": ConfigCase("knowledge:\n  k_default: -1\n", "key knowledge.k_default: Input should be greater than or equal to 1"),
    "unknown_property_in_k": ConfigCase("knowledge:\n  k: {colour: 3}\n", "unknown property 'colour'"),
    "unknown_choice": ConfigCase("knowledge:\n  scaling: log\n", "key knowledge.scaling: Input should be 'none', 'standard' or 'minmax' (got 'log')"),
    "unknown_method": ConfigCase("knowledge:\n  method: fastest\n", "key knowledge.method: Input should be 'auto' or 'kmeans' (got 'fastest')"),
    "unknown_key": ConfigCase("knowledge:\n  clusters: 4\n", "key knowledge.clusters: Extra inputs are not permitted"),
    "task_needs_physical_property": ConfigCase("substitution:\n  tasks: {serve: {needs: [flatness]}}\n", "'flatness' is not a functional property"),
    "unknown_class_in_profile": ConfigCase("acquisition:\n  profiles: {odd: {classes: [unicorn], instances: 1, repetitions: 1}}\n", "class 'unicorn' is not in the catalog"),
    "not_a_mapping": ConfigCase("- knowledge\n- export\n", "expected a mapping at the top level"),
}

ASP_SYNTAX_ERROR = "% a query with a syntax error on line 2\nanswer(X) :- holds(X, Q) Q = flatness_3.\n#show answer/1.\n"


def write_corpus(root: Path = CORPUS) -> Path:
    """Write every case under ``root`` (replacing what is there)."""
    if root.exists():
        shutil.rmtree(root)
    for name, case in CSV_CASES.items():
        directory = root / "csv" / name
        directory.mkdir(parents=True)
        for file, text in GOOD_FILES.items():
            if file != case.file:
                (directory / file).write_text(text, encoding="utf-8")
        (directory / case.file).write_text(case.text, encoding="utf-8")
    (root / "config").mkdir(parents=True)
    for name, case in CONFIG_CASES.items():
        (root / "config" / f"{name}.yaml").write_text(case.text, encoding="utf-8")
    (root / "asp").mkdir(parents=True)
    (root / "asp" / "syntax_error.lp").write_text(ASP_SYNTAX_ERROR, encoding="utf-8")
    return root


if __name__ == "__main__":
    print(f"wrote {write_corpus()}")
