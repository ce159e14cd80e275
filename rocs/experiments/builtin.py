"""The paper's four experiments as specs: visual, rigidity, roughness, weight, in that
order (rigidity needs the visual experiment's height: ``ri = def / h``, and the arm
approaches quickly down to just above the object)."""

from __future__ import annotations

from collections.abc import Mapping

from acquisition import experiments as controllers
from acquisition import raw
from acquisition.preview import roughness_images, visual_images
from acquisition.backend import Robot, Trial
from acquisition.ros import codecs as bag
from rocs import extraction
from rocs.config import ExperimentConfig
from rocs.core.observation import MarkerSpec, Observation, RGBDFrame, RigidityData, RoughnessData, VisualData, WeightData
from rocs.experiments.registry import EXPERIMENTS, ExperimentSpec
from rocs.features.markers import detect_corners


def marker_seen(frame: RGBDFrame, marker: MarkerSpec) -> bool:
    """Whether ``frame`` shows ``marker`` (the ramp controller's stop condition)."""
    return int(marker.marker_id) in detect_corners(frame.rgb, marker.dictionary, where=f"{frame.camera.name} camera frame")


def _visual(robot: Robot, trial: Trial, params: ExperimentConfig, inputs: Mapping) -> Observation:
    return controllers.visual(robot, *trial, params)


def _rigidity(robot: Robot, trial: Trial, params: ExperimentConfig, inputs: Mapping) -> Observation:
    return controllers.rigidity(robot, *trial, params, height_hint=inputs.get("height"))


def _roughness(robot: Robot, trial: Trial, params: ExperimentConfig, inputs: Mapping) -> Observation:
    return controllers.roughness(robot, *trial, params, marker_seen)


def _weight(robot: Robot, trial: Trial, params: ExperimentConfig, inputs: Mapping) -> Observation:
    return controllers.weight(robot, *trial, params)


def _register() -> tuple[ExperimentSpec, ...]:
    specs = (
        ExperimentSpec("visual", VisualData, _visual, extraction.VISUAL, raw.VISUAL, bag.VISUAL, previews=visual_images),
        ExperimentSpec("rigidity", RigidityData, _rigidity, extraction.RIGIDITY, raw.RIGIDITY, bag.RIGIDITY, needs=("visual",)),
        ExperimentSpec("roughness", RoughnessData, _roughness, extraction.ROUGHNESS, raw.ROUGHNESS, bag.ROUGHNESS, previews=roughness_images),
        ExperimentSpec("weight", WeightData, _weight, extraction.WEIGHT, raw.WEIGHT, bag.WEIGHT),
    )
    return tuple(EXPERIMENTS.register(spec) for spec in specs)


VISUAL, RIGIDITY, ROUGHNESS, WEIGHT = _register()
