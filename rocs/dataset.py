"""The published RoCS dataset layout: read it into store records, write it from a store.

The layout (Thosar et al. 2021, gitlab.com/rocs_data/rocs-dataset): one CSV per property,
first column ``instance_name`` as ``<class>_<number>_<repetition>`` (class names contain
underscores: ``metal_box_3_7``), then one column per dimension; heaviness is
``weight.csv`` in kilograms. The functional properties may have files of their own.

Everything is validated before anything is written, so a bad file leaves the store as it
was; errors name the file, the line and what was expected.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from rocs.core.errors import RocsError
from rocs.core.limits import DEFAULT_LIMITS, LimitsConfig
from rocs.core.names import check_number, shorten, split_instance
from rocs.core.ranges import check_value
from rocs.properties import ALL, FUNCTIONAL, PHYSICAL, PropertyDef, compose
from rocs.core.status import Status
from rocs.core.records import ObservationRecord
from rocs.safe_files import read_regular_file
from rocs.store import REAL_ROBOT, Store

INSTANCE_COLUMN = "instance_name"
IMPORT_BACKEND = "import"
# Values of functional files are kept as the source gave them, in observations of their own.
FUNCTIONAL_EXPERIMENT = "functional"

# Published file stems that differ from the property name.
_FILE_STEM = {"heaviness": "weight"}
_PROPERTY_OF_STEM = {_FILE_STEM.get(name, name): name for name in ALL}

# <class>_<number>_<repetition>: the class is everything before the last two numbers.
# ASCII digits only: \d also matches look-alike digits, which int() folds to ASCII ones.
_OBSERVATION_NAME = re.compile(r"^(?P<cls>.+?)_(?P<number>[0-9]+)_(?P<repetition>[0-9]+)$", re.DOTALL)
# A decimal number as the published files write it, and nothing else: float() also takes
# "1_000", full-width digits and surrounding whitespace of every kind.
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
_NON_FINITE = {sign + word for sign in ("", "+", "-") for word in ("nan", "inf", "infinity")}
_INSTANCE_NAME = re.compile(r"^(?P<cls>.+?)_(?P<number>\d+)$", re.DOTALL)

# The real containment.csv names three columns for four values per row.
_CONTAINMENT_SHORT_HEADER = ("length", "width", "hollowness")


def file_name(prop: str) -> str:
    """The CSV file name of a property in the published layout."""
    return f"{_FILE_STEM.get(prop, prop)}.csv"


def parse_observation_name(name: str) -> tuple[str, int, int]:
    """Split ``<class>_<number>_<repetition>`` into ``(class, number, repetition)``.

    Raises:
        ValueError: when the name does not have that shape.
    """
    match = _OBSERVATION_NAME.match(name)
    if not match:
        raise ValueError(f"instance name {name!r} is not <class>_<number>_<repetition>")
    return match["cls"], int(match["number"]), int(match["repetition"])


def _checked_observation_name(name: str, where: str, limits: LimitsConfig) -> tuple[str, int, int]:
    """``parse_observation_name`` with the name rule and the number limits applied."""
    parts = name.rsplit("_", 2)
    # Any digits make the shape (look-alike ones are then refused by name, not as a shape).
    if len(parts) < 3 or not parts[0] or not all(p.isdigit() for p in parts[1:]):
        raise RocsError(f"{where}: instance name {shorten(name)} is not <class>_<number>_<repetition>")
    instance, repetition = f"{parts[0]}_{parts[1]}", parts[2]
    cls, number = split_instance(instance, where, limits.max_instance_number)
    return cls, number, check_number(repetition, "repetition", where, limits.max_repetition)


def instance_sort_key(instance: str) -> tuple[str, int]:
    match = _INSTANCE_NAME.match(instance)
    return (match["cls"], int(match["number"])) if match else (instance, 0)


@dataclass
class PropertyFile:
    """One parsed CSV: ``rows[(instance, repetition)] = values`` in the property's dimension order."""

    path: Path
    prop: PropertyDef
    rows: dict[tuple[str, int], list[float]]
    classes: dict[str, str]
    lines: dict[tuple[str, int], int]


@dataclass
class ImportResult:
    """What an import found: records to store, warnings, and counts for the report."""

    records: list[ObservationRecord]
    warnings: list[str] = field(default_factory=list)
    files: dict[str, int] = field(default_factory=dict)

    def report(self) -> dict:
        instances = {r.instance for r in self.records}
        classes = {r.class_name for r in self.records}
        pairs = {(r.instance, r.repetition) for r in self.records}
        return {
            "files": self.files,
            "classes": len(classes),
            "instances": len(instances),
            "observations": len(pairs),
            "experiment_observations": len(self.records),
            "warnings": self.warnings,
        }


def _is_number(text: str) -> bool:
    text = text.strip(" ")
    return bool(_DECIMAL.fullmatch(text)) or text.lower() in _NON_FINITE


def _parse_number(cell: str) -> float | None:
    """The cell's value; ``None`` when it is not a decimal number (NaN and infinities are
    numbers here, refused by the caller with their own message)."""
    text = cell.strip(" ")
    if _DECIMAL.fullmatch(text) or text.lower() in _NON_FINITE:
        return float(text)
    return None


def _check_lines(path: Path, text: str, limit: int) -> None:
    for number, line in enumerate(text.split("\n"), 1):
        if len(line) > limit:
            raise RocsError(f"{path}:{number}: line of {len(line)} characters, longer than the limit {limit} (limits.line_max_chars)")


def _read_property_file(path: Path, prop: PropertyDef, warnings: list[str], limits: LimitsConfig = DEFAULT_LIMITS) -> PropertyFile:
    data = read_regular_file(path, limits.file_max_mb * 2**20, what="dataset file")
    try:
        # Bytes, not read_text: universal newlines would turn a quoted CR into LF.
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise RocsError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    _check_lines(path, text, limits.line_max_chars)
    rows = []
    # strict: an unterminated quote is an error, not a field that swallows the file.
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    start = 1
    try:
        for row in reader:
            # A quoted name may span lines: report the line its record starts on.
            if any(cell.strip() for cell in row):
                rows.append((start, row))
            start = reader.line_num + 1
    except csv.Error as exc:
        raise RocsError(f"{path}:{start}: malformed CSV ({exc}; an unterminated quote?)") from None
    if not rows:
        raise RocsError(f"{path}: empty file, expected a header or rows of {INSTANCE_COLUMN},{','.join(prop.dimensions)}")

    order = list(range(len(prop.dimensions)))  # file column j+1 holds dimension order[j]
    width = len(prop.dimensions)
    first_line, first = rows[0]
    has_header = first[0].strip() == INSTANCE_COLUMN or not all(_is_number(c) for c in first[1:])
    if has_header:
        header = tuple(c.strip() for c in first[1:])
        rows = rows[1:]
        row_widths = {len(r) - 1 for _, r in rows}
        if prop.name == "containment" and header == _CONTAINMENT_SHORT_HEADER and row_widths == {4}:
            # The published file names three columns but every row holds length, width,
            # height and hollowness: read it as the composition size + hollowness.
            warnings.append(
                f"{path.name}: header names 3 value columns ({','.join(header)}) but every row has 4 values; "
                f"read as {','.join(prop.dimensions)} (size + hollowness, the composition the paper defines)"
            )
        else:
            unknown = [h for h in header if h not in prop.dimensions]
            if unknown or len(set(header)) != len(header) or len(header) != width:
                raise RocsError(
                    f"{path}:{first_line}: header {','.join(first)} does not name the dimensions of {prop.name}; "
                    f"expected {INSTANCE_COLUMN},{','.join(prop.dimensions)} in any order"
                )
            order = [prop.dimensions.index(h) for h in header]

    parsed: dict[tuple[str, int], list[float]] = {}
    lines: dict[tuple[str, int], int] = {}
    classes: dict[str, str] = {}
    for line, row in rows:
        name = row[0].strip()
        cls, number, repetition = _checked_observation_name(name, f"{path}:{line}", limits)
        if len(row) - 1 != width:
            raise RocsError(f"{path}:{line}: {name} has {len(row) - 1} values, expected {width} ({','.join(prop.dimensions)})")
        values = [math.nan] * width
        for j, cell in enumerate(row[1:]):
            column = prop.dimensions[order[j]]
            value = _parse_number(cell)
            if value is None:
                raise RocsError(f"{path}:{line}: column {column} of {name} is {shorten(cell)}, not a number") from None
            if not math.isfinite(value):
                raise RocsError(f"{path}:{line}: column {column} of {name} is {cell.strip()}, expected a finite number")
            problem = check_value(prop.name, column, value, limits)
            if problem:
                raise RocsError(f"{path}:{line}: column {column} of {name} is {cell.strip()}: {problem}; refusing the file (nothing is stored)")
            values[order[j]] = value
        instance = f"{cls}_{number}"
        key = (instance, repetition)
        if key in parsed:
            raise RocsError(f"{path}:{line}: repetition {repetition} of {instance} already given on line {lines[key]}")
        parsed[key] = values
        lines[key] = line
        classes[instance] = cls
    return PropertyFile(path, prop, parsed, classes, lines)


def _check_repetitions(files: list[PropertyFile], warnings: list[str]) -> None:
    """Every instance has repetitions 1..n in each file, and every file that holds an
    instance holds the same repetitions of it.

    A file may leave an instance out entirely: a dataset measured only in part (a store
    holding the published data and a dataset with a size file only, exported again) is
    data, not damage. That is a warning; a missing repetition is an error.
    """
    reps_of: list[dict[str, set[int]]] = []
    for pf in files:
        by_instance: dict[str, set[int]] = defaultdict(set)
        for instance, repetition in pf.rows:
            by_instance[instance].add(repetition)
        for instance, reps in sorted(by_instance.items()):
            # max(reps) is bounded by limits.max_repetition, checked as each row was read.
            if len(reps) != max(reps):
                missing = sorted(set(range(1, max(reps) + 1)) - reps)
                raise RocsError(f"{pf.path}: {instance} lacks repetition(s) {missing} (has {sorted(reps)})")
        reps_of.append(by_instance)
    first_holder: dict[str, int] = {}
    for index, by_instance in enumerate(reps_of):
        for instance in by_instance:
            first_holder.setdefault(instance, index)
    for index, pf in enumerate(files):
        examples = []
        for instance, reps in sorted(reps_of[index].items()):
            ref_index = first_holder[instance]
            if ref_index == index:
                continue
            reference, ref_reps = files[ref_index], reps_of[ref_index][instance]
            examples += [f"{instance} repetition {r} only in {pf.path.name}" for r in sorted(reps - ref_reps)]
            examples += [f"{instance} repetition {r} missing from {pf.path.name} (in {reference.path.name})" for r in sorted(ref_reps - reps)]
        if examples:
            raise RocsError(f"{pf.path.parent}: files disagree on the observations they hold: " + "; ".join(examples[:6]))
    for pf, by_instance in zip(files, reps_of):
        absent = sorted(set(first_holder) - by_instance.keys(), key=instance_sort_key)
        if absent:
            shown = ", ".join(absent[:5]) + (f" and {len(absent) - 5} more" if len(absent) > 5 else "")
            warnings.append(f"{pf.path.name}: no values for {len(absent)} instance(s) other files hold ({shown}); they are imported without {pf.prop.name}")


def read_rocs_dir(src: Path, limits: LimitsConfig = DEFAULT_LIMITS) -> ImportResult:
    """Read a directory in the RoCS layout into observation records.

    Functional files present are checked against the composition of the physical values;
    a mismatch is a warning (the real data has one) and the file's values are kept as
    given. Functional files absent are composed later, by knowledge generation. Every
    name, number and value is checked (:mod:`rocs.core.names`, :mod:`rocs.core.ranges`,
    ``limits``) before anything is returned.
    """
    src = Path(src)
    if not src.is_dir():
        raise RocsError(f"{src}: not a directory" if src.exists() else f"{src}: no such directory; give a directory of RoCS CSV files")
    try:
        csv_paths = sorted(p for p in src.iterdir() if p.suffix.lower() == ".csv")
    except PermissionError:
        raise RocsError(f"{src}: directory is not readable (permission denied)") from None
    if not csv_paths:
        raise RocsError(f"{src}: no CSV files; expected {', '.join(file_name(p) for p in ALL)}")
    warnings: list[str] = []
    files: list[PropertyFile] = []
    for path in csv_paths:
        prop_name = _PROPERTY_OF_STEM.get(path.stem)
        if prop_name is None:
            raise RocsError(f"{path}: unknown property file; expected one of {', '.join(sorted(file_name(p) for p in ALL))}")
        files.append(_read_property_file(path, ALL[prop_name], warnings, limits))
    physical = [f for f in files if f.prop.is_physical]
    functional = [f for f in files if not f.prop.is_physical]
    if not physical:
        raise RocsError(f"{src}: no physical property file; expected at least one of {', '.join(file_name(p) for p in PHYSICAL)}")
    if not any(pf.rows for pf in files):
        raise RocsError(f"{src}: the files hold a header but no observations; nothing to import (no run is recorded)")
    _check_repetitions(files, warnings)
    classes: dict[str, str] = {}
    for pf in files:
        for instance, cls in pf.classes.items():
            classes.setdefault(instance, cls)

    all_keys = set().union(*(pf.rows.keys() for pf in files))
    keys = sorted(all_keys, key=lambda k: (*instance_sort_key(k[0]), k[1]))
    values_by_key = {
        key: {pf.prop.name: dict(zip(pf.prop.dimensions, pf.rows[key])) for pf in physical if key in pf.rows}
        for key in keys
    }
    for pf in functional:
        mismatched = sorted(
            (k for k in keys if k in pf.rows and (composed := compose(pf.prop, values_by_key[k])) is not None and composed != pf.rows[k]),
            key=lambda k: (*instance_sort_key(k[0]), k[1]),
        )
        if mismatched:
            instances = sorted({i for i, _ in mismatched}, key=instance_sort_key)
            warnings.append(
                f"{pf.path.name}: {len(mismatched)} rows differ from the composition of the physical files "
                f"(instances {', '.join(instances)}); the file's values are kept as given"
            )

    records: list[ObservationRecord] = []
    for key in keys:
        instance, repetition = key
        by_experiment: dict[str, dict] = defaultdict(dict)
        for pf in files:
            if key not in pf.rows:
                continue
            experiment = pf.prop.experiment if pf.prop.is_physical else FUNCTIONAL_EXPERIMENT
            for dim, value in zip(pf.prop.dimensions, pf.rows[key]):
                by_experiment[experiment][(pf.prop.name, dim)] = (value, Status.OK, "")
        for experiment, values in sorted(by_experiment.items()):
            records.append(ObservationRecord(instance, classes[instance], repetition, experiment, IMPORT_BACKEND, None, Status.OK, "", values, robot=REAL_ROBOT))
    return ImportResult(records, warnings, {pf.path.name: len(pf.rows) for pf in files})


def import_rocs(src: Path, store: Store, *, config_json: dict, config_hash: str, limits: LimitsConfig = DEFAULT_LIMITS) -> dict:
    """Validate ``src`` completely, then store it in one transaction; return the report."""
    return store_import(read_rocs_dir(src, limits), src, store, config_json=config_json, config_hash=config_hash)


def store_import(result: ImportResult, src: Path, store: Store, *, config_json: dict, config_hash: str) -> dict:
    """Store what :func:`read_rocs_dir` read from ``src``, in one transaction; the report."""
    with store.transaction() as conn:
        run_id = store.begin_run(conn, "import-rocs", config=config_json, config_hash=config_hash, seeds={}, details={"source": str(src), "warnings": result.warnings})
        inserted, skipped = store.add_observations(result.records, run_id=run_id, conn=conn)
    report = result.report()
    report.update({"run_id": run_id, "inserted": inserted, "already_stored": skipped})
    return report


def write_csv(path: Path, header: list[str], rows) -> None:
    """Write a CSV with LF line ends in which any field holding a CR or LF is quoted.

    ``csv.writer`` quotes only fields containing characters of its line terminator, so
    with ``"\n"`` a name holding a bare CR would be written unquoted and read back as two
    lines; a ``"\r\n"`` terminator makes it quote both, and each record's terminator is
    then turned back into the LF the published files use.
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\r\n")
    with Path(path).open("w", newline="", encoding="utf-8") as handle:
        for row in [header, *rows]:
            buffer.seek(0)
            buffer.truncate()
            writer.writerow(row)
            handle.write(buffer.getvalue()[:-2] + "\n")


def _fmt(value: float) -> str:
    # repr is the shortest text that reads back as the same float.
    return repr(float(value))


def write_rocs_dir(store: Store, out: Path) -> dict[str, int]:
    """Write the store's measurements in the RoCS layout; return rows per file.

    Physical files hold the stored values; failed measurements have no place in the
    layout and are left out (counted in the return value under ``failed``). Functional
    files hold the stored functional values where the source gave them, the composition
    otherwise.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    values: dict[tuple[str, int], dict[str, dict[str, float]]] = defaultdict(lambda: defaultdict(dict))
    failed = 0
    for row in store.measurements(include_failed=True):
        if row.value is None:
            failed += 1
            continue
        values[(row.instance, row.repetition)][row.property][row.dimension] = row.value
    keys = sorted(values, key=lambda k: (*instance_sort_key(k[0]), k[1]))
    written: dict[str, int] = {}
    for prop in ALL.values():
        lines = []
        for key in keys:
            by_prop = values[key]
            stored = by_prop.get(prop.name, {})
            if len(stored) == len(prop.dimensions):
                vector = [stored[d] for d in prop.dimensions]
            elif prop.name in FUNCTIONAL:
                vector = compose(prop, by_prop)
            else:
                vector = None
            if vector is None:
                continue
            instance, repetition = key
            lines.append([f"{instance}_{repetition}", *map(_fmt, vector)])
        if not lines:
            continue
        path = out / file_name(prop.name)
        write_csv(path, [INSTANCE_COLUMN, *prop.dimensions], lines)
        written[path.name] = len(lines)
    if failed:
        written["failed"] = failed
    return written
