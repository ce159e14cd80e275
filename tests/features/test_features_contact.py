"""Contact onset in press traces with a known contact time."""

import numpy as np
import pytest

from rocs.core.observation import JointTrace
from rocs.core.errors import RocsError
from rocs.features import MeasurementError, press_event

DT = 1 / 80
SPEED = 0.02  # m/s


def press_trace(stiffness: float, *, z_contact: float = 0.10, t_contact: float = 1.0, noise: float = 0.08, seed: int = 0, limit: float = 8.0, drift: float = 0.0):
    """A tool descending at SPEED; from t_contact the object pushes back with ``stiffness``
    (N/m) on lever arms of 0.4 and 0.25 m; efforts stop one sample after exceeding ``limit``."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 60.0, DT)
    z = z_contact + SPEED * (t_contact - t)
    force = stiffness * np.clip(z_contact - z, 0.0, None)
    gravity = np.array([3.0, -1.5, 0.5])
    effort = gravity + drift * t[:, None] + np.column_stack([0.4 * force, -0.25 * force, 0.0 * force]) + rng.normal(0, noise, (len(t), 3))
    stop = int(np.nonzero(np.abs(effort).max(axis=1) > limit)[0][0])
    n = stop + 2
    trace = JointTrace(("j1", "j2", "j3"), t[:n], np.zeros((n, 3)), effort[:n], z[:n])
    return trace, stop


@pytest.mark.parametrize("stiffness", [300.0, 3000.0, 30000.0])
def test_onset_is_found_within_two_samples_of_contact(stiffness):
    trace, stop = press_trace(stiffness)
    event = press_event(trace, 8.0, k=6.0, window=20)
    assert event.i1 == stop
    assert abs(event.t0 - 1.0) <= 2 * DT + 1e-9
    true_deformation = 0.10 - trace.tool_z[stop]
    assert event.deformation == pytest.approx(true_deformation, abs=2 * SPEED * DT + 1e-9)


def test_softer_objects_deform_more():
    soft = press_event(press_trace(300.0)[0], 8.0, k=6.0, window=20)
    hard = press_event(press_trace(30000.0)[0], 8.0, k=6.0, window=20)
    assert soft.deformation > 10 * hard.deformation


def test_slow_drift_of_free_motion_efforts_is_not_contact():
    trace, _ = press_trace(3000.0, t_contact=3.0, z_contact=0.1, drift=0.05)
    event = press_event(trace, 8.0, k=6.0, window=20)
    assert abs(event.t0 - 3.0) <= 3 * DT


def test_noise_free_trace():
    trace, _ = press_trace(3000.0, noise=0.0)
    assert abs(press_event(trace, 8.0, k=6.0, window=20).t0 - 1.0) <= DT + 1e-9


def test_press_that_never_stops_or_starts_in_contact_fails():
    trace, _ = press_trace(3000.0)
    with pytest.raises(MeasurementError, match="no joint effort exceeded 50"):
        press_event(trace, 50.0, k=6.0, window=20)
    early, _ = press_trace(30000.0, t_contact=0.05)
    with pytest.raises(MeasurementError, match="free-motion samples"):
        press_event(early, 8.0, k=6.0, window=20)


def test_malformed_trace_is_a_rocs_error():
    trace, _ = press_trace(3000.0)
    bad = JointTrace(trace.names, trace.t, trace.position, trace.effort[:-1], trace.tool_z)
    with pytest.raises(RocsError, match="effort must have shape"):
        press_event(bad, 8.0, k=6.0, window=20)
    backwards = JointTrace(trace.names, trace.t[::-1].copy(), trace.position, trace.effort, trace.tool_z)
    with pytest.raises(RocsError, match="increase strictly"):
        press_event(backwards, 8.0, k=6.0, window=20)
