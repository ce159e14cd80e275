"""Point clouds as binary PLY files that Open3D, CloudCompare and MeshLab open.

RoCS writes PLY itself rather than through Open3D: the format is a text header and one
packed record per point, NumPy writes it faster than Open3D does (``benchmarks/bench_ply.py``),
and Open3D's writer cannot put comments in the header, where RoCS says what a cloud is
(instance, repetition, camera, frame, units). Coordinates are doubles, so a file holds
exactly the points the extractor used.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from rocs.core.errors import RocsError


def _comment(text: str) -> str:
    # A header line ends at a newline and the header is ASCII: nothing a user names an
    # object can end the header early or add an element.
    return " ".join(text.encode("ascii", "backslashreplace").decode("ascii").split())


def write_ply(path: Path | str, points: np.ndarray, colors: np.ndarray | None = None, comments: Sequence[str] = ()) -> Path:
    """Write points (and their colours) as a binary little-endian PLY file, atomically.

    Args:
        path: the file (its directory is created).
        points: shape (n, 3), metres, written as doubles ``x, y, z``.
        colors: shape (n, 3), uint8 RGB, written as ``red, green, blue``; None for none.
        comments: header comments, one line each (non-ASCII escaped, newlines folded).

    Returns:
        The path.

    Raises:
        RocsError: when the arrays have the wrong shapes.
    """
    points = np.asarray(points, dtype="<f8")
    if points.ndim != 2 or points.shape[1] != 3:
        raise RocsError(f"{path}: points must have shape (n, 3), got {points.shape}")
    fields = [("x", "<f8"), ("y", "<f8"), ("z", "<f8")]
    if colors is not None:
        colors = np.asarray(colors)
        if colors.shape != points.shape:
            raise RocsError(f"{path}: colors must have the points' shape {points.shape}, got {colors.shape}")
        fields += [("red", "u1"), ("green", "u1"), ("blue", "u1")]
    records = np.empty(len(points), dtype=fields)
    for axis, name in enumerate("xyz"):
        records[name] = points[:, axis]
    if colors is not None:
        for channel, name in enumerate(("red", "green", "blue")):
            records[name] = colors[:, channel]
    kinds = {"<f8": "double", "u1": "uchar"}
    header = ["ply", "format binary_little_endian 1.0", *(f"comment {_comment(c)}" for c in comments),
              f"element vertex {len(points)}", *(f"property {kinds[kind]} {name}" for name, kind in fields), "end_header"]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as out:
        out.write(("\n".join(header) + "\n").encode("ascii"))
        out.write(records.tobytes())
    tmp.replace(path)
    return path


__all__ = ["write_ply"]
