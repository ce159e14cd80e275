"""One validated model of every RoCS YAML file.

Configuration is data: YAML under ``config/`` is read once, here, into pydantic models;
library code takes these typed values, never dicts. A bad file raises
:class:`~rocs.core.errors.RocsError` naming the file, the key and what was expected.
"""

from __future__ import annotations

import builtins
import hashlib
import json
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from rocs.core.errors import RocsError
from rocs.core.limits import YAML_MAX_BYTES, LimitsConfig
from rocs.core.names import shorten
from rocs.core.definitions import FUNCTIONAL, KNOWLEDGE
from rocs.safe_files import read_regular_file
from rocs.strict_yaml import load_text

# A seed is handed to numpy and scikit-learn, which take 0 .. 2^32 - 1.
MAX_SEED = 2**32 - 1

DEFAULT_CONFIG = Path("config/rocs.yaml")
ROBOTS_DIR = Path("config/robots")
DEFAULT_ROBOT = "xtion_iiwa"


class _Strict(BaseModel):
    # Unknown keys are typos until proven otherwise; no parameter is infinite or NaN.
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


ABSOLUTE_K_DEFAULT = 6


class KnowledgeConfig(_Strict):
    """Parameters of knowledge generation (paper section 3)."""

    seed: int = Field(0, ge=0, le=MAX_SEED, description="seed of k-means initialisation")
    k_default: int = Field(4, ge=1, description="number of qualities per property")
    k: dict[str, int] = Field(default_factory=dict, description="per-property k, overrides k_default")
    aggregation: Literal["mean", "median"] = Field("mean", description="how repetitions of an instance are aggregated")
    scaling: Literal["none", "standard", "minmax"] = Field("none", description="per-dimension scaling before clustering")
    n_init: int = Field(100, ge=1, description="k-means restarts; enough to find the lowest-inertia partition reliably")
    k_absolute: int = Field(
        ABSOLUTE_K_DEFAULT, ge=1,
        description="number of qualities of each absolute-scale extension (RoCS, not the paper), unless k names it: most objects have "
        "no cavity, and with 4 a plate's 2 cm cavity falls in the quality of none",
    )
    method: Literal["auto", "kmeans"] = Field(
        "auto", description="auto: the exact optimum (dynamic programming) for one-dimensional properties, k-means for the others; kmeans: k-means restarts for all"
    )
    restart_sample: int | None = Field(
        20_000, ge=1, description="above this many instances, k-means restarts run on a seeded sample of this many and the best is refined on all; null: never"
    )

    @field_validator("k")
    @classmethod
    def _known_properties(cls, value: dict[str, int]) -> dict[str, int]:
        for name, k in value.items():
            if name not in KNOWLEDGE:
                raise ValueError(f"unknown property {name!r}; expected one of {sorted(KNOWLEDGE)}")
            if k < 1:
                raise ValueError(f"k for {name!r} must be >= 1, got {k}")
        return value

    def recorded(self) -> dict:
        """The parameters as a build records them: the extension's setting left out while at
        its default, so that the paper's builds record (and export) what they did before."""
        dumped = self.model_dump(mode="json")
        if dumped["k_absolute"] == ABSOLUTE_K_DEFAULT:
            del dumped["k_absolute"]
        return dumped

    def k_for(self, prop: str) -> int:
        default = self.k_absolute if KNOWLEDGE[prop].is_absolute else self.k_default
        return self.k.get(prop, default)


class ExtractionConfig(_Strict):
    """Parameters of property extraction (paper section 2; DESIGN.md)."""

    voxel_leaf: float = Field(0.0025, gt=0, description="voxel-grid leaf size before segmentation, metres")
    ransac_iterations: int = Field(10_000, ge=1, description="maximum RANSAC iterations")
    ransac_threshold: float = Field(0.02, gt=0, description="RANSAC inlier distance, metres")
    normal_agreement: float = Field(0.95, gt=0, le=1, description="share of plane points whose normals must agree for flatness")
    hollowness_min_depth: float = Field(0.01, ge=0, description="h - b below this (metres) sanitizes hollowness to 0")
    seed: int = Field(0, ge=0, le=MAX_SEED, description="seed of RANSAC sampling")
    # Implementation parameters of rocs.features (not in the paper).
    roi_radius: float = Field(0.65, gt=0, description="object ROI: radius around the reference marker, metres")
    roi_height: float = Field(0.6, gt=0, description="object ROI: top above the table, metres")
    cluster_distance: float = Field(0.01, gt=0, description="object points closer than this are one piece, metres")
    edge_correction: bool = Field(True, description="add half a pixel at each silhouette edge of the bounding box")
    normal_radius: float = Field(0.03, gt=0, description="neighbourhood radius of surface normals for flatness, metres (3 cm: at 2 cm the normals of a level tray floor beside its 6 mm rim step tilt past the tolerance)")
    normal_angle: float = Field(0.26, gt=0, lt=1.5708, description="a normal agrees with the plane within this angle, radians (15 deg: 10 deg rejects flat box tops at the Xtion's depth noise)")
    contact_sigma: float = Field(6.0, gt=0, description="contact: effort deviation in noise levels that counts as contact")
    contact_window: int = Field(20, ge=3, description="contact: free-motion samples at the trace start that the effort baseline is learned from")


class ExportConfig(_Strict):
    """Parameters of the exporters."""

    base_iri: str = Field("https://rocs.example.org/kb#", description="base IRI of exported RDF")

    @field_validator("base_iri")
    @classmethod
    def _iri_ends_with_separator(cls, value: str) -> str:
        if not value.endswith(("#", "/")):
            raise ValueError("must end with '#' or '/' so that local names can be appended")
        return value


class TaskConfig(_Strict):
    """A task and the functional properties it needs."""

    needs: list[str]

    @field_validator("needs")
    @classmethod
    def _functional(cls, value: list[str]) -> list[str]:
        return _functional_only(value)


def _functional_only(value: list[str]) -> list[str]:
    for name in value:
        if name not in FUNCTIONAL:
            raise ValueError(f"{name!r} is not a functional property; expected one of {sorted(FUNCTIONAL)}")
    return value


class RequirementConfig(_Strict):
    """A hard requirement of a task: a bound on one dimension of a property, in its units.

    A quality meets it when its centroid lies within the bounds; a class meets it when at
    least ``share`` of its instances hold such a quality; an observed instance when the
    quality it holds does.
    """

    property: str = Field(description="a property of the KB: one of the ten or an absolute extension")
    dimension: str | None = Field(None, description="which dimension; may be left out for a one-dimensional property")
    at_least: float | None = Field(None, description="lower bound, in the property's units (capacity in ml, areas in m2, lengths in m)")
    at_most: float | None = Field(None, description="upper bound, in the property's units")
    share: float = Field(0.5, gt=0.0, le=1.0, description="fraction of a class's instances that must meet it")

    @model_validator(mode="after")
    def _known(self) -> "RequirementConfig":
        definition = KNOWLEDGE.get(self.property)
        if definition is None:
            raise ValueError(f"unknown property {self.property!r}; expected one of {sorted(KNOWLEDGE)}")
        if self.dimension is None:
            if len(definition.dimensions) != 1:
                raise ValueError(f"{self.property} has dimensions {', '.join(definition.dimensions)}: name one with dimension")
        elif self.dimension not in definition.dimensions:
            raise ValueError(f"{self.property} has no dimension {self.dimension!r}; expected one of {', '.join(definition.dimensions)}")
        if self.at_least is None and self.at_most is None:
            raise ValueError("a requirement needs at_least, at_most or both")
        if self.at_least is not None and self.at_most is not None and self.at_least > self.at_most:
            raise ValueError(f"at_least {self.at_least} is above at_most {self.at_most}: nothing can meet it")
        return self

    # the field called "property" hides the builtin in this class's body
    @builtins.property
    def dim(self) -> str:
        return self.dimension or KNOWLEDGE[self.property].dimensions[0]

    def describe(self) -> str:
        """``capacity >= 200 ml`` and the like."""
        unit = KNOWLEDGE[self.property].unit
        name = self.property if len(KNOWLEDGE[self.property].dimensions) == 1 else f"{self.property}.{self.dim}"
        parts = []
        if self.at_least is not None:
            parts.append(f"{name} >= {self.at_least:g}{' ' + unit if unit else ''}")
        if self.at_most is not None:
            parts.append(f"{name} <= {self.at_most:g}{' ' + unit if unit else ''}")
        return " and ".join(parts)


class TaskSpec(_Strict):
    """A task of the vocabulary: what a substitute must have, and what counts more in its score."""

    description: str = ""
    needs: list[str] = Field(default_factory=list, description="functional properties weighted by task_weight, as in substitution.tasks")
    requires: list[RequirementConfig] = Field(default_factory=list, description="hard requirements: a candidate missing one is not chosen")
    prefers: dict[str, int] = Field(default_factory=dict, description="per-property weights that replace the default weights (absolute extensions weigh 0 unless preferred)")

    @field_validator("needs")
    @classmethod
    def _functional(cls, value: list[str]) -> list[str]:
        return _functional_only(value)

    @field_validator("prefers")
    @classmethod
    def _weights(cls, value: dict[str, int]) -> dict[str, int]:
        for name, weight in value.items():
            if name not in KNOWLEDGE:
                raise ValueError(f"unknown property {name!r}; expected one of {sorted(KNOWLEDGE)}")
            if weight < 0:
                raise ValueError(f"weight of {name!r} must be >= 0, got {weight}")
        return value


class SubstitutionConfig(_Strict):
    """Weights and tasks of ERSATZ-style substitution."""

    physical_weight: int = Field(1, ge=0)
    functional_weight: int = Field(2, ge=0)
    task_weight: int = Field(4, ge=0, description="weight of the functional properties a task needs")
    adequacy: float = Field(0.5, ge=0.0, le=1.0, description="fraction of the missing tool's self-similarity a substitute must reach")
    tasks: dict[str, TaskConfig] = Field(default_factory=dict)


class ProfileConfig(_Strict):
    """How much of the catalog an acquisition profile covers."""

    classes: list[str] | None = Field(None, description="classes to acquire; null for every class of the catalog")
    instances: int | None = Field(None, ge=1, description="instances per class; null for all")
    repetitions: int = Field(10, ge=1)


class DepthNoiseConfig(_Strict):
    """Axial depth noise and quantisation of a structured-light RGB-D sensor.

    sigma(z) = a + b * (z - z0)^2 metres (Nguyen, Izadi and Lovell 2012, "Modeling Kinect
    sensor noise for improved 3D reconstruction and tracking", 3DIMPVT, eq. 2: a = 0.0012,
    b = 0.0019, z0 = 0.4 for the Kinect; the Xtion Pro uses the same PrimeSense design).
    Depth is then quantised in disparity: 1/``subpixel`` pixel steps of f * baseline / z.
    """

    # Left out of every dump: the paper's runs keep their digest (one noise model existed).
    model: Literal["structured_light"] = Field("structured_light", exclude=True, description="which noise model")
    a: float = Field(0.0012, ge=0, description="noise floor, metres")
    b: float = Field(0.0019, ge=0, description="quadratic growth, metres per square metre")
    z0: float = Field(0.4, ge=0, description="distance of the noise minimum, metres")
    baseline: float = Field(0.075, gt=0, description="projector-camera baseline, metres")
    subpixel: int = Field(8, ge=1, description="disparity steps per pixel")
    min_range: float = Field(0.5, ge=0, description="nearer returns are dropped, metres")
    max_range: float = Field(3.5, gt=0, description="farther returns are dropped, metres")
    rgb_sigma: float = Field(1.5, ge=0, description="colour noise, grey levels")


class StereoDepthNoiseConfig(_Strict):
    """Depth noise and quantisation of an active stereo camera (Intel RealSense D400 family).

    RMS depth error sigma(z) = z^2 * subpixel / (f * baseline) metres, with f the depth
    image's focal length in pixels ("Intel RealSense D400 Series Product Family Datasheet",
    rev. 009 (2020), section 4.4 "Depth Field of View / RMS error"; subpixel 0.08 and
    baseline 50 mm for the D435). The Z16 depth stream then reports whole ``depth_unit`` s
    (1 mm by default).
    """

    model: Literal["active_stereo"] = Field(description="which noise model")
    subpixel: float = Field(0.08, gt=0, description="RMS disparity error, pixels")
    baseline: float = Field(0.050, gt=0, description="stereo baseline, metres")
    depth_unit: float = Field(0.001, gt=0, description="depth quantisation step, metres")
    min_range: float = Field(0.3, ge=0, description="nearer returns are dropped, metres")
    max_range: float = Field(3.0, gt=0, description="farther returns are dropped, metres")
    rgb_sigma: float = Field(1.5, ge=0, description="colour noise, grey levels")


class TwinConfig(_Strict):
    """The PyBullet twin of the RoCS set-up (acquisition/twin)."""

    timestep: float = Field(1.0 / 240.0, gt=0, le=0.02, description="physics step, seconds")
    solver_iterations: int = Field(50, ge=1)
    width: int = Field(640, ge=16, description="side and top image width, pixels")
    height: int = Field(480, ge=12, description="side and top image height, pixels")
    fov_vertical: float = Field(45.0, gt=0, lt=180, description="Xtion Pro vertical field of view, degrees (58 x 45)")
    ramp_width: int = Field(160, ge=16, description="ramp camera image width, pixels")
    ramp_height: int = Field(120, ge=12, description="ramp camera image height, pixels")
    depth_noise: DepthNoiseConfig | StereoDepthNoiseConfig = DepthNoiseConfig()
    placement_sigma: float = Field(0.003, ge=0, description="error of putting an object back, metres (per axis)")
    placement_yaw_sigma: float = Field(0.03, ge=0, description="yaw error of putting an object back, radians")
    effort_noise: float = Field(0.08, ge=0, description="joint effort sensor noise, newton-metres")
    pad_stiffness: float = Field(1.0e6, gt=0, description="stiffness of the end-effector plate's facing (in series with the object), N/m; a stiff plate, so that the tool's travel after contact is the object's deformation")
    contact_damping_time: float = Field(0.004, gt=0, description="contact damping / stiffness of compliant contacts, seconds")


class ExperimentConfig(_Strict):
    """Control parameters of the four experiments (paper section 4.1)."""

    effort_limit: float = Field(8.0, gt=0, description="press stops when any joint effort exceeds this, newton-metres")
    control_period: float = Field(1.0 / 80.0, gt=0, description="arm control and joint-state period, seconds")
    approach_speed: float = Field(0.10, gt=0, description="descent speed down to the hint, m/s")
    press_speed: float = Field(0.02, gt=0, description="descent speed while pressing, m/s")
    free_motion: float = Field(0.6, gt=0, description="seconds of free motion above the object before contact, for the effort baseline")
    press_max: float = Field(0.08, gt=0, description="the press gives up after this travel below the hint, metres")
    ramp_rate: float = Field(0.05, gt=0, description="ramp tilt rate, rad/s")
    ramp_frame_period: float = Field(0.2, gt=0, description="ramp camera period, seconds (0.01 rad at 0.05 rad/s)")
    ramp_max_angle: float = Field(1.2, gt=0, le=1.5708, description="the ramp gives up at this angle, radians")
    ramp_frames_after: int = Field(3, ge=0, description="frames kept after the marker is first seen")
    ramp_check_every: int = Field(4, ge=1, description="the ramp controller looks for the marker in every n-th frame, then in the frames since its last look (1: every frame)")
    settle_time: float = Field(0.4, ge=0, description="time an object settles before a measurement, seconds")
    scale_readings: int = Field(6, ge=1)
    scale_period: float = Field(0.05, gt=0, description="seconds between scale readings")


class RosConfig(_Strict):
    """The ROS backends (acquisition/ros): the topic map, recordings to read, bags to write."""

    topics: Path = Field(Path("config/ros.yaml"), description="topic map YAML")
    bags: Path | None = Field(None, description="recordings the rosbag backend reads (rocs acquire --bags)")
    record_bags: Path | None = Field(None, description="write what the backend saw as bags here (rocs acquire --record-bags)")
    bag_format: Literal["ros1", "ros2"] = Field("ros1", description="format of the bags --record-bags writes")


class AcquisitionConfig(_Strict):
    """Parameters of acquisition on the twin."""

    catalog: Path = Path("config/catalog/household.yaml")
    seed: int = Field(0, ge=0, le=MAX_SEED)
    workers: int = Field(1, ge=1)
    twin: TwinConfig = TwinConfig()
    experiments: ExperimentConfig = ExperimentConfig()
    ros: RosConfig = RosConfig()
    robot: str = Field(DEFAULT_ROBOT, description="robot profile of the twin: a file stem under config/robots/ or a path (rocs acquire --robot)")
    profiles: dict[str, ProfileConfig] = Field(
        default_factory=lambda: {
            "full": ProfileConfig(instances=None, repetitions=10),
            "quick": ProfileConfig(instances=2, repetitions=2),
        }
    )


class EvaluationConfig(_Strict):
    """Parameters of the paper's evaluation (section 4) as ``rocs evaluate report`` runs it."""

    seed: int = Field(0, ge=0, le=MAX_SEED, description="seed of the semantics k-means and of the substitution scenarios")
    semantics_k: list[int] = Field(default_factory=lambda: list(range(2, 12)), description="k of each row of the semantics pyramid")
    substitution_choices: int = Field(5, ge=1, description="available classes drawn for each substitution scenario")

    @field_validator("semantics_k")
    @classmethod
    def _positive_k(cls, value: list[int]) -> list[int]:
        if not value or any(k < 1 for k in value):
            raise ValueError(f"must be a non-empty list of k >= 1, got {value}")
        return value


class StoreConfig(_Strict):
    """Where commands that write put the store when no run directory or ``--store`` is given."""

    url: str | None = Field(None, description="SQLAlchemy URL of a shared store, e.g. postgresql://user@host:5432/rocs")

    @field_validator("url")
    @classmethod
    def _is_url(cls, value: str | None) -> str | None:
        if value is not None and "://" not in value:
            raise ValueError("must be a database URL such as postgresql://user@host:5432/rocs or sqlite:///path/store.sqlite")
        return value


class RocsConfig(_Strict):
    """The whole of ``config/rocs.yaml``."""

    knowledge: KnowledgeConfig = KnowledgeConfig()
    extraction: ExtractionConfig = ExtractionConfig()
    export: ExportConfig = ExportConfig()
    substitution: SubstitutionConfig = SubstitutionConfig()
    acquisition: AcquisitionConfig = AcquisitionConfig()
    evaluation: EvaluationConfig = EvaluationConfig()
    # Where results go is not what shapes them: the store is left out of the digest and of
    # the config a run records (which would otherwise copy a password into every store).
    store: StoreConfig = Field(StoreConfig(), exclude=True)
    # The task vocabulary is a question asked of a KB, not what shapes one: left out of the
    # digest too, so that adding a task changes no run id and no export.
    tasks: dict[str, TaskSpec] = Field(default_factory=dict, exclude=True)

    @model_validator(mode="after")
    def _one_meaning_per_task(self) -> "RocsConfig":
        both = sorted(set(self.tasks) & set(self.substitution.tasks))
        if both:
            raise ValueError(f"task {both[0]!r} is defined both in tasks and in substitution.tasks; keep one")
        return self

    # Bounds on work, not parameters of results: out of the digest, like the store.
    limits: LimitsConfig = Field(LimitsConfig(), exclude=True)

    @model_validator(mode="after")
    def _within_limits(self):
        limits, knowledge = self.limits, self.knowledge
        bounded = {"knowledge.k_default": knowledge.k_default, "knowledge.k_absolute": knowledge.k_absolute}
        for name, k in {**bounded, **{f"knowledge.k.{p}": v for p, v in knowledge.k.items()}}.items():
            if k > limits.max_k:
                raise ValueError(f"{name} is {k}, above limits.max_k = {limits.max_k}; lower it or raise the limit")
        if knowledge.n_init > limits.max_restarts:
            raise ValueError(f"knowledge.n_init is {knowledge.n_init}, above limits.max_restarts = {limits.max_restarts}; lower it or raise the limit")
        return self

    def digest(self) -> str:
        """A stable hash of the configuration, recorded with every run."""
        return hashlib.sha256(self.canonical_json().encode()).hexdigest()[:16]

    def canonical_json(self) -> str:
        # A setting added by a RoCS extension leaves the digest as it was before the extension
        # while it keeps its default, so that the paper's runs keep their ids and exports.
        dumped = {**self.model_dump(mode="json"), "knowledge": self.knowledge.recorded()}
        if dumped["acquisition"]["robot"] == DEFAULT_ROBOT:
            del dumped["acquisition"]["robot"]
        return json.dumps(dumped, sort_keys=True)


def _format_location(loc: tuple) -> str:
    return ".".join(str(part) for part in loc) or "(top level)"


def load_yaml(path: Path) -> object:
    """Read a YAML file strictly (:mod:`rocs.strict_yaml`), with errors that name the file
    and the line; a directory, a FIFO, a link or an unreadable file is an error too."""
    path = Path(path)
    data = read_regular_file(path, YAML_MAX_BYTES, what="configuration file", limit_key="the YAML size limit")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RocsError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    return load_text(text, str(path))


def _cut(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def _json_value(value):
    # YAML dates and the like: validated as their text, which no field accepts as a number.
    return str(value)


def validate(model: type[BaseModel], data: object, path: Path):
    """Validate ``data`` read from ``path`` into ``model`` with file-and-key errors.

    Validation is strict, as JSON: ``true`` is not the integer 1 and ``"3"`` is not 3,
    while a list is a tuple and a string a path, as YAML writes them.
    """
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise RocsError(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    try:
        return model.model_validate_json(json.dumps(data, default=_json_value), strict=True)
    except ValidationError as exc:
        lines = [f"{path}: invalid configuration"]
        for err in exc.errors():
            got = err.get("input")
            # The value, cut short: a message must not copy a huge input back.
            got_text = "" if isinstance(got, (dict, list)) else f" (got {shorten(got) if isinstance(got, str) else _cut(repr(got))})"
            lines.append(f"  key {_format_location(err['loc'])}: {_cut(err['msg'], 300)}{got_text}")
            if len(lines) > 20:
                lines.append(f"  ... and {len(exc.errors()) - 20} more")
                break
        raise RocsError("\n".join(lines)) from None


def load_config(path: Path | str = DEFAULT_CONFIG) -> RocsConfig:
    """Load and validate ``config/rocs.yaml`` (or another file of the same shape)."""
    path = Path(path)
    return validate(RocsConfig, load_yaml(path), path)


# -- robot profiles -----------------------------------------------------------------------


class RobotCamera(_Strict):
    """The RGB-D camera of the side and top views (and, at its own image size, the ramp's).

    Pixels are square: the focal length comes from ``fov_vertical``; ``fov_horizontal`` is
    the datasheet's figure, checked against it."""

    model: str = Field(description="what the camera is, for people")
    width: int = Field(ge=16, description="image width, pixels")
    height: int = Field(ge=12, description="image height, pixels")
    fov_horizontal: float = Field(gt=0, lt=180, description="horizontal field of view, degrees")
    fov_vertical: float = Field(gt=0, lt=180, description="vertical field of view, degrees")
    ramp_width: int = Field(160, ge=16, description="ramp camera image width, pixels")
    ramp_height: int = Field(120, ge=12, description="ramp camera image height, pixels")
    depth_noise: DepthNoiseConfig | StereoDepthNoiseConfig = Field(description="depth noise model (model: structured_light or active_stereo)")

    @model_validator(mode="after")
    def _square_pixels(self) -> "RobotCamera":
        import math

        f = (self.height / 2) / math.tan(math.radians(self.fov_vertical) / 2)
        horizontal = math.degrees(2 * math.atan((self.width / 2) / f))
        if abs(horizontal - self.fov_horizontal) > 1.5:
            raise ValueError(
                f"{self.width}x{self.height} px at {self.fov_vertical} deg vertical gives {horizontal:.1f} deg horizontal with square pixels, "
                f"not {self.fov_horizontal} deg"
            )
        return self


class RobotArm(_Strict):
    """The pressing arm: a 7-joint URDF whose flange carries the press plate."""

    model: str = Field(description="what the arm is, for people")
    urdf: str = Field(description="URDF path, relative to pybullet_data or absolute")
    flange_link: str = Field(description="the link the press plate is mounted on")
    plate_offset: float = Field(0.0, ge=0, description="from the flange link's frame to the plate's mounting face, metres")
    effort_limit: float = Field(gt=0, description="the press stops when any joint's external effort exceeds this, N m")
    press_speed: float = Field(gt=0, description="descent speed while pressing, m/s")
    motor_force: float = Field(300.0, gt=0, description="the simulated motors' maximum torque, N m")
    ik_rest: list[float] = Field(description="rest pose of the null-space IK (picks the arm's branch), radians, one per joint")
    ik_lower: list[float] = Field(description="lower joint limits for the IK, radians")
    ik_upper: list[float] = Field(description="upper joint limits for the IK, radians")

    @model_validator(mode="after")
    def _seven_joints(self) -> "RobotArm":
        for name in ("ik_rest", "ik_lower", "ik_upper"):
            if len(getattr(self, name)) != 7:
                raise ValueError(f"{name} needs 7 values (one per joint), got {len(getattr(self, name))}")
        return self


class RobotRamp(_Strict):
    tilt_rate: float = Field(gt=0, description="ramp tilt rate, rad/s")


class RobotScale(_Strict):
    model: str = Field("", description="what the scale is, for people")
    resolution: float = Field(gt=0, description="display step, kilograms")
    range: float = Field(gt=0, description="largest load it shows, kilograms (heavier reads as this)")


class RobotProfile(_Strict):
    """One robot of ``config/robots/``: its camera, arm, ramp and scale."""

    description: str = ""
    camera: RobotCamera
    arm: RobotArm
    ramp: RobotRamp
    scale: RobotScale


class Robot(BaseModel):
    """A loaded profile with its identity: ``name`` (the file stem) and ``hash`` (of its
    validated content, so that an edited profile is a different robot)."""

    model_config = ConfigDict(frozen=True)
    name: str
    path: Path
    profile: RobotProfile

    @builtins.property
    def hash(self) -> str:
        return hashlib.sha256(self.profile.model_dump_json().encode()).hexdigest()[:16]

    def urdf_path(self) -> Path:
        """The arm's URDF; a relative path is under pybullet_data.

        Raises:
            RocsError: when the file does not exist."""
        path = Path(self.profile.arm.urdf)
        if not path.is_absolute():
            import pybullet_data

            path = Path(pybullet_data.getDataPath()) / path
        if not path.is_file():
            raise RocsError(f"{self.path}: key arm.urdf: no URDF at {path}")
        return path

    def apply(self, cfg: "RocsConfig") -> "RocsConfig":
        """``cfg`` with the twin's cameras and the experiments' effort limit, press speed and
        tilt rate taken from this profile, and ``acquisition.robot`` naming it."""
        p, acq = self.profile, cfg.acquisition
        twin = acq.twin.model_copy(update={
            "width": p.camera.width, "height": p.camera.height, "fov_vertical": p.camera.fov_vertical,
            "ramp_width": p.camera.ramp_width, "ramp_height": p.camera.ramp_height, "depth_noise": p.camera.depth_noise,
        })
        experiments = acq.experiments.model_copy(update={
            "effort_limit": p.arm.effort_limit, "press_speed": p.arm.press_speed, "ramp_rate": p.ramp.tilt_rate,
        })
        robot = self.name if robot_path(self.name).resolve() == self.path.resolve() else str(self.path)
        return cfg.model_copy(update={"acquisition": acq.model_copy(update={"twin": twin, "experiments": experiments, "robot": robot})})


# The profiles that ship with RoCS, for commands run outside the repository's root.
SHIPPED_ROBOTS = Path(__file__).resolve().parents[1] / "config" / "robots"


def robot_path(name_or_path: str | Path) -> Path:
    """``config/robots/NAME.yaml`` for a bare name (under the working directory, else the
    shipped one), else the path itself."""
    text = str(name_or_path)
    if "/" in text or text.endswith((".yaml", ".yml")):
        return Path(text)
    local = ROBOTS_DIR / f"{text}.yaml"
    shipped = SHIPPED_ROBOTS / f"{text}.yaml"
    return shipped if not local.is_file() and shipped.is_file() else local


def load_robot(name_or_path: str | Path = DEFAULT_ROBOT) -> Robot:
    """Load and validate a robot profile by name (a file stem under ``config/robots/``) or path.

    Raises:
        RocsError: naming the file (and the key) when it is missing, malformed, has an
            unknown key or names a URDF that does not exist.
    """
    path = robot_path(name_or_path)
    if not path.is_file():
        known = sorted(q.stem for q in ROBOTS_DIR.glob("*.yaml")) if ROBOTS_DIR.is_dir() else []
        raise RocsError(f"{path}: no robot profile here (profiles under {ROBOTS_DIR}: {', '.join(known) or 'none'})")
    robot = Robot(name=path.stem, path=path, profile=validate(RobotProfile, load_yaml(path), path))
    robot.urdf_path()
    return robot
