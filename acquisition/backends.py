"""The built-in backend types, registered in :data:`acquisition.backend.BACKENDS`.

``twin`` (the PyBullet twin; section ``acquisition.twin`` and the catalog), ``rosbag``
(recordings; section ``acquisition.ros``) and ``ros`` (a live robot; section
``acquisition.ros``). Each opens lazily: choosing the twin imports no ROS library and
choosing a recording no physics engine.
"""

from __future__ import annotations

from collections.abc import Sequence

from acquisition.backend import BACKENDS, BackendType, Experiment
from rocs.config import RocsConfig


def _open_twin(cfg: RocsConfig, experiments: Sequence[Experiment]):
    from acquisition.ros.backends import with_recording
    from acquisition.twin.backend import TwinBackend
    from acquisition.twin.catalog import load_catalog
    from acquisition.twin.rig import RigParams
    from acquisition.twin.variation import variation_for
    from rocs.config import load_robot

    # The configuration carries the profile's cameras and experiment parameters already
    # (rocs.config.Robot.apply); the rig's hardware comes from the profile itself.
    rig = RigParams.from_robot(load_robot(cfg.acquisition.robot))
    catalog = load_catalog(cfg.acquisition.catalog)
    # The repetition-to-repetition variation lies beside the catalog (<stem>_variation.yaml).
    variation = variation_for(cfg.acquisition.catalog, set(catalog.classes))
    return with_recording(TwinBackend(catalog, cfg.acquisition.twin, rig, variation, arm_at_press_only=True), cfg, experiments)


def _open_recordings(cfg: RocsConfig, experiments: Sequence[Experiment]):
    from acquisition.ros.backends import open_recordings

    return open_recordings(cfg, experiments)


def _select_recordings(cfg: RocsConfig, classes, instances, repetitions, experiments):
    from acquisition.ros.backends import recorded_selection

    return recorded_selection(cfg, classes, instances, repetitions, experiments)


def _open_live(cfg: RocsConfig, experiments: Sequence[Experiment]):
    from acquisition.ros.backends import open_live

    return open_live(cfg, experiments)


TWIN = BACKENDS.register(BackendType("twin", _open_twin, ships_catalog=True, section="acquisition.twin", description="the PyBullet twin"))
ROSBAG = BACKENDS.register(BackendType("rosbag", _open_recordings, select=_select_recordings, section="acquisition.ros", description="recordings, see --bags"))
ROS = BACKENDS.register(BackendType("ros", _open_live, section="acquisition.ros", description="a live robot at ROS_MASTER_URI"))
