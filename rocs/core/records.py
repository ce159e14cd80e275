"""What extraction hands to the store: one record per observation with its measured values."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple


class MeasuredValue(NamedTuple):
    """One dimension of a property from one observation.

    Attributes:
        value: the value in the property's unit, or None when the measurement failed.
        status: a :class:`~rocs.core.status.Status` value.
        reason: why it was sanitized or failed; empty when ok.
    """

    value: float | None
    status: str
    reason: str = ""


@dataclass(frozen=True)
class ObservationRecord:
    """One experiment on one instance and repetition, as it goes into the store.

    ``values`` maps ``(property, dimension)`` to its :class:`MeasuredValue`; a failed
    measurement has value ``None``. ``robot`` and ``robot_hash`` say which robot measured
    it (a profile's name and hash, :func:`rocs.config.load_robot`; the real dataset's is
    ``"youBot + Xtion"`` with no hash; empty when unknown).
    """

    instance: str
    class_name: str
    repetition: int
    experiment: str
    backend: str
    seed: int | None
    status: str
    reason: str = ""
    values: dict[tuple[str, str], MeasuredValue] = field(default_factory=dict)
    robot: str = ""
    robot_hash: str = ""
