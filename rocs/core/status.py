"""The status of a measured value or an observation."""

from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    """What a stored value is worth.

    A ``StrEnum``, so a status compares equal to (and is stored as) its plain string.
    """

    OK = "ok"
    SANITIZED = "sanitized"
    """A value set by one of the paper's sanitizing rules (e.g. hollowness 0 below 1 cm)."""
    FAILED = "failed"
    """No value; the reason says why (a marker never seen, an object that fell)."""
