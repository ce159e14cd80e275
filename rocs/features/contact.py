"""Contact onset and stop in a press trace, by an adaptive threshold on the joint efforts.

Paper (section 2, rigidity): the planar end effector moves down until any joint effort
exceeds the limit (t1); the first contact t0 is found by adaptive threshold checking of
the efforts. The threshold adapts to the trace itself: the first samples, in free motion
above the object, give every joint a robust baseline (median) and noise level (scaled
median absolute deviation of successive differences, which a slow drift does not inflate),
and contact is the first sample from which some joint stays more than ``k`` noise levels
off its baseline. A fixed threshold would be too low for a noisy arm and too high for a
quiet one; a trailing window would follow a soft object's slow rise and never fire.
The threshold is crossed a little after the force starts to build, so the onset is then
located by a hinge fit of the rise (see :func:`_kink`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.core.observation import JointTrace
from rocs.core.errors import RocsError
from rocs.core.errors import MeasurementError

# Samples that must stay above the threshold: one noisy sample is not a contact.
_PERSIST = 3
# The noise level never drops below this share of the effort limit, so an exactly constant
# simulated effort does not make the threshold zero.
_NOISE_FLOOR = 1e-3


@dataclass(frozen=True)
class PressEvent:
    """Where the press met the object and where it stopped.

    Attributes:
        i0, i1: sample indices of first contact and of the stop.
        t0, t1: their times, seconds.
        z0, z1: the tool's contact-face height at those times, metres.
        threshold: ``k`` noise levels per joint, newton-metres.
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
        window: free-motion samples at the trace's start that the baseline and noise
            level are learned from.

    Returns:
        The press event.
    """
    t, effort, z = _check(trace)
    over = np.nonzero(np.any(np.abs(effort) > effort_limit, axis=1))[0]
    if len(over) == 0:
        raise MeasurementError(f"press: no joint effort exceeded {effort_limit} N m (the press never stopped on the object)")
    i1 = int(over[0])
    if i1 < window:
        raise MeasurementError(f"press: the effort limit was exceeded at sample {i1}, before {window} free-motion samples to learn the baseline from")
    floor = _NOISE_FLOOR * effort_limit
    free = effort[:window]
    base = np.median(free, axis=0)
    steps = np.diff(free, axis=0)
    scale = np.maximum(1.4826 * np.median(np.abs(steps - np.median(steps, axis=0)), axis=0) / np.sqrt(2.0), floor)
    deviation = np.max(np.abs(effort[: i1 + 1] - base) / scale, axis=1)
    above = deviation > k
    onset = i1
    for i in range(window, i1 + 1):
        if above[i : min(i + _PERSIST, i1 + 1)].all():
            onset = i
            break
    i0, t0 = _kink(t, effort, base, scale, deviation, onset, i1, window, k)
    return PressEvent(i0, i1, t0, float(t[i1]), float(np.interp(t0, t, z)), float(z[i1]), k * scale)


def _kink(t, effort, base, scale, deviation, onset, i1, window, k) -> tuple[int, float]:
    """Locate the start of the rise by a hinge fit on the joint that fired.

    Around the detection, the joint's effort is modelled as a line (free motion, which may
    drift) that bends at the contact time ``tau`` into a steeper line (the object pushing
    back): ``e = a + b t + c max(0, t - tau)``. Least squares over every sample time as
    ``tau`` gives the bend to within a sample, where walking back to a noise band stops
    early on a slow rise. The fit ends where the rise reaches ``3 k`` noise levels, before a
    stiffening object bends the rise further.
    """
    j = int(np.argmax(np.abs(effort[onset] - base) / scale))
    lo = max(0, onset - 2 * window)
    past = np.nonzero(deviation[onset:i1 + 1] > 3 * k)[0]
    hi = onset + int(past[0]) if len(past) else i1
    hi = max(hi, min(onset + _PERSIST, i1))
    ts, es = t[lo : hi + 1], effort[lo : hi + 1, j]
    best_tau, best_residual = float(t[onset]), np.inf
    for m in range(lo + 1, min(onset, hi - 1) + 1):
        tau = t[m]
        design = np.column_stack([np.ones_like(ts), ts - tau, np.clip(ts - tau, 0.0, None)])
        coef, *_ = np.linalg.lstsq(design, es, rcond=None)
        residual = float(np.sum((design @ coef - es) ** 2))
        if residual < best_residual:
            best_tau, best_residual = float(tau), residual
    i0 = int(np.searchsorted(t, best_tau))
    return i0, best_tau
