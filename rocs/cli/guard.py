"""Failed commands leave nothing behind: no new store file, no run row without data.

A command that creates a store (``import-rocs``, ``acquire``) and then fails removes the
store file (and the run directory) it made; one that recorded a run into an existing
store and then failed before storing anything removes that run. What a failed
acquisition did store stays: resuming it must not redo it.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def leave_nothing_on_failure(location: Path | str) -> Iterator[None]:
    """Undo the traces of the body's failure in the store at ``location``."""
    from rocs.store import store_url

    url = store_url(location)
    path = Path(url.removeprefix("sqlite:///")) if url.startswith("sqlite:///") else None
    existed = path.exists() if path is not None else True
    created_dirs = _missing_dirs(path.parent) if path is not None else []
    before = _run_ids(location) if existed else set()
    try:
        yield
    except BaseException:
        if path is not None and not existed and path.parent.is_dir():
            for suffix in ("", "-wal", "-shm", "-journal"):
                try:
                    Path(f"{path}{suffix}").unlink(missing_ok=True)
                except OSError:
                    pass  # cleaning up must not hide the command's own error
            for directory in created_dirs:  # innermost first
                try:
                    directory.rmdir()
                except OSError:
                    break  # not empty: the command left other files, which are not ours to judge
        elif before is not None:
            _remove_empty_runs(location, before)
        raise


def _missing_dirs(directory: Path) -> list[Path]:
    out = []
    while not directory.exists():
        out.append(directory)
        if directory.parent == directory:
            break
        directory = directory.parent
    return out


def _run_ids(location) -> set[str] | None:
    from rocs.store import Store

    try:
        with Store(location) as store:
            return {r.id for r in store.runs()}
    except Exception:  # an unreadable store: the command itself will say what is wrong
        return None


def _remove_empty_runs(location, before: set[str]) -> None:
    from rocs.store import Store
    from rocs.store_runs import list_runs, remove_run

    try:
        with Store(location) as store:
            for run in list_runs(store):
                if run["id"] not in before and run["observations"] == 0 and run["qualities"] == 0:
                    remove_run(store, run["id"])
    except Exception:
        pass  # cleaning up must not hide the command's own error
