"""The physical range of every property dimension: what a measurement can be.

The paper's definitions (section 2) bound each physical property: size is normalised by
its largest extent (Eq. 1), flatness, hollowness, rigidity and roughness are ratios in
[0, 1] (Eqs. 2, 3, 5, 6), heaviness is a mass in kilograms (Eq. 4), above 0 and below a
stated maximum. Measured data strays a little past the ratio bounds through sensor noise
(the published dataset has hollowness -0.152 and rigidity 1.132), so the ratios admit a
configurable tolerance. Functional dimensions take the range of the physical dimension
they are composed from, negated for blockage. The absolute extensions are bounded by the
largest object extent (``limits.max_extent_m``): extent and cavity depth in metres, top
area in square metres, capacity in millilitres. A value outside its range is refused at
import and stored as a failed measurement at extraction: one absurd value (1e200 kg)
would otherwise decide every quality of its property.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rocs.core.definitions import ABSOLUTE, ALL, PHYSICAL
from rocs.core.limits import DEFAULT_LIMITS, LimitsConfig


@dataclass(frozen=True)
class Range:
    """``low <= value <= high``; ``low_open`` makes it ``low < value``."""

    low: float
    high: float
    low_open: bool = False
    unit: str = ""

    def contains(self, value: float) -> bool:
        if not math.isfinite(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        return above and value <= self.high

    def negated(self) -> "Range":
        # Only heaviness is open at its bound, and blockage negates it: (0, m] -> [-m, 0).
        return Range(-self.high, 0.0 - self.low + 0.0, False, self.unit)

    def text(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        left = "(" if self.low_open else "["
        return f"{left}{self.low:g}, {self.high:g}]{unit}"


def physical_range(prop: str, dimension: str, limits: LimitsConfig = DEFAULT_LIMITS) -> Range:
    """The range of one measured dimension (physical or absolute) under ``limits``."""
    if prop in ABSOLUTE:
        largest = limits.max_extent_m
        bound = {"m": largest, "m2": largest**2, "ml": largest**3 * 1e6}.get(ABSOLUTE[prop].unit, largest)
        return Range(0.0, bound, unit=ABSOLUTE[prop].unit)
    if prop == "heaviness":
        return Range(0.0, limits.max_mass_kg, low_open=True, unit="kg")
    tol = limits.range_tolerance
    return Range(-tol, 1.0 + tol)


def dimension_range(prop: str, dimension: str, limits: LimitsConfig = DEFAULT_LIMITS) -> tuple[Range, bool]:
    """``(range, upper_open)`` of any property's dimension; functional dimensions follow the
    physical one they are composed from. The flag marks blockage's negated open bound."""
    definition = ALL.get(prop) or ABSOLUTE[prop]
    if definition.is_physical or prop in ABSOLUTE:
        return physical_range(prop, dimension, limits), False
    index = definition.dimensions.index(dimension)
    source_prop, source_dim, sign = definition.composition[index]
    base = physical_range(source_prop, source_dim, limits)
    if sign < 0:
        return base.negated(), base.low_open
    return base, False


def check_value(prop: str, dimension: str, value: float, limits: LimitsConfig = DEFAULT_LIMITS) -> str:
    """``""`` when ``value`` is in range, else why not (for the error or the failed reason)."""
    rng, upper_open = dimension_range(prop, dimension, limits)
    inside = rng.contains(value) and not (upper_open and value >= rng.high)
    if inside:
        return ""
    text = f"[{rng.low:g}, {rng.high:g})" if upper_open else rng.text()
    return f"{value!r} is outside the physical range {text} of {prop}.{dimension}"


__all__ = ["Range", "check_value", "dimension_range", "physical_range", "PHYSICAL"]
