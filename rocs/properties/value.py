"""The value of one physical property from one observation, with its status."""

from __future__ import annotations

from dataclasses import dataclass

from rocs.core.errors import RocsError
from rocs.core.records import MeasuredValue
from rocs.core.definitions import MEASURED
from rocs.core.limits import DEFAULT_LIMITS, LimitsConfig
from rocs.core.ranges import check_value
from rocs.core.status import Status



@dataclass(frozen=True)
class PropertyValue:
    """One property's value vector, or why there is none.

    Attributes:
        property: the property's name (a key of :data:`rocs.properties.MEASURED`: a physical property or an absolute extension).
        value: components in the property's dimension order, or ``None`` when failed.
        status: ``"ok"``, ``"sanitized"`` (set by one of the paper's sanitizing rules) or
            ``"failed"``.
        reason: why it was sanitized or failed; empty when ok.
    """

    property: str
    value: tuple[float, ...] | None
    status: str
    reason: str = ""

    def __post_init__(self) -> None:
        prop = MEASURED.get(self.property)
        if prop is None:
            raise RocsError(f"unknown physical property {self.property!r}; expected a physical property or an absolute extension: {sorted(MEASURED)}")
        if self.status not in set(Status):
            raise RocsError(f"{self.property}: status must be one of {[s.value for s in Status]}, got {self.status!r}")
        if (self.value is None) != (self.status == Status.FAILED):
            raise RocsError(f"{self.property}: a failed value has no value and only a failed one lacks it (status {self.status!r}, value {self.value!r})")
        if self.value is not None and len(self.value) != len(prop.dimensions):
            raise RocsError(f"{self.property}: expected {len(prop.dimensions)} components {prop.dimensions}, got {len(self.value)}")

    @classmethod
    def ok(cls, prop: str, *value: float) -> "PropertyValue":
        return cls(prop, tuple(float(v) for v in value), Status.OK)

    @classmethod
    def sanitized(cls, prop: str, reason: str, *value: float) -> "PropertyValue":
        return cls(prop, tuple(float(v) for v in value), Status.SANITIZED, reason)

    @classmethod
    def failed(cls, prop: str, reason: str) -> "PropertyValue":
        return cls(prop, None, Status.FAILED, reason)

    def records(self) -> dict[tuple[str, str], MeasuredValue]:
        """``{(property, dimension): MeasuredValue}`` for an ObservationRecord."""
        dims = MEASURED[self.property].dimensions
        if self.value is None:
            return {(self.property, d): MeasuredValue(None, self.status, self.reason) for d in dims}
        return {(self.property, d): MeasuredValue(v, self.status, self.reason) for d, v in zip(dims, self.value)}

    def within_range(self, limits: LimitsConfig = DEFAULT_LIMITS) -> "PropertyValue":
        """This value, or a failed one when a component lies outside its physical range
        (:mod:`rocs.core.ranges`): an extractor's absurd result is a failed measurement
        with the reason, never a stored value that decides a property's qualities."""
        if self.value is None:
            return self
        for dim, component in zip(MEASURED[self.property].dimensions, self.value):
            problem = check_value(self.property, dim, component, limits)
            if problem:
                return PropertyValue.failed(self.property, f"extracted {problem}")
        return self
