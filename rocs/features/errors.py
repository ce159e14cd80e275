"""The failure of a measurement, as opposed to bad input.

A marker that is never seen or a press that never touches the object is a fact about the
experiment, not a bug: feature functions raise :class:`MeasurementError` with the reason,
and :mod:`rocs.extraction` stores the affected values as failed with that reason. Input of
the wrong shape or type is a :class:`~rocs.errors.RocsError` that propagates.
"""

from __future__ import annotations

from rocs.errors import RocsError


class MeasurementError(RocsError):
    """A measurement that could not be made; the message is the reason stored with it."""
