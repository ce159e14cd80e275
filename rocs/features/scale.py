"""The scale reading of the weight experiment."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.core.observation import WeightData
from rocs.core.errors import RocsError
from rocs.core.errors import MeasurementError


@dataclass(frozen=True)
class ScaleReading:
    """A settled scale reading.

    Attributes:
        mass: kilograms, a multiple of the resolution.
        resolution: kilograms.
        readings: how many readings it settled from.
    """

    mass: float
    resolution: float
    readings: int


def scale_reading(data: WeightData) -> ScaleReading:
    """The settled reading: the median of the second half of the readings (the first
    half covers the object settling on the pan), at the scale's resolution.
    """
    readings = np.asarray(data.readings, dtype=np.float64).ravel()
    if not data.resolution > 0:
        raise RocsError(f"weight: scale resolution must be positive, got {data.resolution}")
    if len(readings) == 0:
        raise MeasurementError("weight: the scale gave no reading")
    if not np.all(np.isfinite(readings)):
        raise RocsError("weight: scale readings must be finite")
    settled = readings[len(readings) // 2 :]
    steps = np.round(np.median(settled) / data.resolution)
    mass = float(steps * data.resolution)
    if mass <= 0:
        raise MeasurementError(f"weight: the scale reads {mass:.3f} kg; nothing is on it")
    # Round again at the resolution's decimals so 0.057 is stored as 0.057, not 0.05700000001.
    decimals = max(0, int(np.ceil(-np.log10(data.resolution))))
    return ScaleReading(round(mass, decimals), float(data.resolution), len(settled))
