"""Opening a user's input file: a regular file, not a link, of bounded size.

``open`` on a FIFO blocks until a writer comes (an import that hangs), on a directory or
an unreadable file raises an ``OSError`` that would surface as a traceback, and follows a
symbolic link anywhere (a dataset file linked to ``/etc/shadow`` would have its first line
printed in the error). Files are opened with ``O_NOFOLLOW | O_NONBLOCK`` and checked with
``fstat`` on the open descriptor, so what is checked is what is read.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from rocs.core.errors import RocsError


def read_regular_file(path: Path, max_bytes: int, *, what: str = "file", limit_key: str = "limits.file_max_mb") -> bytes:
    """The bytes of ``path``, or a :class:`RocsError` saying why it cannot be read.

    Args:
        path: the file.
        max_bytes: refuse larger files.
        what: what the file is, for messages (``"dataset file"``).
        limit_key: the configuration key of ``max_bytes``, for the message.
    """
    path = Path(path)
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise RocsError(f"{path}: {what} not found") from None
    except PermissionError:
        raise RocsError(f"{path}: {what} is not readable (permission denied); check its owner and mode") from None
    except IsADirectoryError:
        raise RocsError(f"{path}: is a directory, expected a {what}") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise RocsError(f"{path}: {what} is a symbolic link; links are not followed, give the file itself") from None
        raise RocsError(f"{path}: cannot open the {what} ({exc.strerror})") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise RocsError(f"{path}: is a directory, expected a {what}")
        if not stat.S_ISREG(info.st_mode):
            raise RocsError(f"{path}: not a regular file (a FIFO, socket or device); give a {what}")
        if info.st_size > max_bytes:
            raise RocsError(
                f"{path}: {info.st_size} bytes, more than the limit of {max_bytes} ({limit_key}); raise the limit if the {what} is meant to be this large"
            )
        chunks = []
        remaining = max_bytes + 1  # the file may grow after fstat
        while remaining > 0:
            try:
                chunk = os.read(fd, min(remaining, 1 << 20))
            except OSError as exc:
                raise RocsError(f"{path}: cannot read the {what} ({exc.strerror})") from None
            if not chunk:
                break
            chunks.append(chunk)
            remaining -= len(chunk)
        data = b"".join(chunks)
        if len(data) > max_bytes:
            raise RocsError(f"{path}: more than the limit of {max_bytes} bytes ({limit_key})")
        return data
    finally:
        os.close(fd)


def check_writable_dir(path: Path, what: str) -> None:
    """Refuse an output directory that is a file (``--out report.md``) before work starts."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise RocsError(f"{path}: {what} is a file, expected a directory (give a directory to write into)")
