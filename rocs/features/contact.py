"""Contact onset and stop in a press trace, by an adaptive threshold on the joint efforts.

Paper (section 2, rigidity): the planar end effector moves down until any joint effort
exceeds the limit (t1); the first contact t0 is found by adaptive threshold checking of
the efforts. Here the threshold adapts to the free-motion efforts just before each sample:
a trailing window gives every joint a robust baseline (median) and noise level (scaled
median absolute deviation), and contact is the first sample from which some joint stays
more than ``k`` noise levels off its baseline. Free-motion efforts drift slowly as the arm's
configuration changes, which the trailing window follows; contact raises them fast, which
it does not. The onset is then moved back to the first sample of the rise (the first outside a
narrow noise band), because the threshold is crossed a little after the force starts to
build.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acquisition.backend import JointTrace
from rocs.errors import RocsError
from rocs.features.errors import MeasurementError

# Samples that must stay above the threshold: one noisy sample is not a contact.
_PERSIST = 3
# The noise level never drops below this share of the effort limit, so an exactly constant
# simulated effort does not make the threshold zero.
_NOISE_FLOOR = 1e-3
# Back-tracking stops at the last sample within this many noise levels of the baseline.
_BAND = 2.0


@dataclass(frozen=True)
class PressEvent:
    """Where the press met the object and where it stopped.

    Attributes:
        i0, i1: sample indices of first contact and of the stop.
        t0, t1: their times, seconds.
        z0, z1: the tool's contact-face height at those times, metres.
        threshold: the noise levels ``k`` used at the onset, per joint, newton-metres.
    """

    i0: int
    i1: int
    t0: float
    t1: float
    z0: float
    z1: float
    threshold: np.ndarray

    @property
    def deformation(self) -> float:
        """``z(t0) - z(t1)``, metres."""
        return self.z0 - self.z1


def _check(trace: JointTrace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.asarray(trace.t, dtype=np.float64)
    effort = np.asarray(trace.effort, dtype=np.float64)
    z = np.asarray(trace.tool_z, dtype=np.float64)
    if t.ndim != 1 or z.shape != t.shape:
        raise RocsError(f"press trace: t and tool_z must have the same shape (n,), got {t.shape} and {z.shape}")
    if effort.ndim != 2 or effort.shape[0] != len(t):
        raise RocsError(f"press trace: effort must have shape (n, joints) with n = {len(t)}, got {effort.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(effort)) and np.all(np.isfinite(z))):
        raise RocsError("press trace: t, effort and tool_z must be finite")
    if np.any(np.diff(t) <= 0):
        raise RocsError("press trace: time stamps must increase strictly")
    return t, effort, z


def press_event(trace: JointTrace, effort_limit: float, *, k: float, window: int) -> PressEvent:
    """First contact and stop of a press.

    Args:
        trace: the press, starting in free motion above the object.
        effort_limit: the press stops when any |effort| exceeds this, newton-metres.
        k: threshold in noise levels above the baseline.
        window: trailing samples of the adaptive baseline; the trace must start with at
            least this many free-motion samples.

    Returns:
        The press event.
    """
    t, effort, z = _check(trace)
    n = len(t)
    over = np.nonzero(np.any(np.abs(effort) > effort_limit, axis=1))[0]
    if len(over) == 0:
        raise MeasurementError(f"press: no joint effort exceeded {effort_limit} N m (the press never stopped on the object)")
    i1 = int(over[0])
    if i1 < window:
        raise MeasurementError(f"press: the effort limit was exceeded at sample {i1}, before {window} free-motion samples to learn the baseline from")
    floor = _NOISE_FLOOR * effort_limit
    # past[m] holds samples m .. m + window - 1, the trailing window of sample m + window.
    past = np.lib.stride_tricks.sliding_window_view(effort[: i1], window, axis=0).transpose(0, 2, 1)
    bases = np.median(past, axis=1)
    scales = np.maximum(1.4826 * np.median(np.abs(past - bases[:, None, :]), axis=1), floor)
    current = effort[window : i1 + 1]
    deviation = np.max(np.abs(current - bases) / scales, axis=1)
    above = deviation > k
    onset = len(above) - 1
    for m in range(len(above)):
        if above[m : m + _PERSIST].all():
            onset = m
            break
    base, scale = bases[onset], scales[onset]
    # Measured against the baseline frozen at the onset, walk back to the first sample of
    # the rise: the first one outside the noise band.
    i0 = onset + window
    while i0 > 0 and np.max(np.abs(effort[i0 - 1] - base) / scale) > _BAND:
        i0 -= 1
    return PressEvent(i0, i1, float(t[i0]), float(t[i1]), float(z[i0]), float(z[i1]), k * scale)
