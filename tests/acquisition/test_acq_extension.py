"""An experiment and a backend added from outside the packages, run end to end.

The ``colour`` experiment is defined here and nowhere else: its property, data class,
controller over the twin, extractor, raw codec and bag codec. Registered, it is acquired
with the paper's four (it needs the visual experiment's height), stored, kept raw and
re-extracted, recorded as bags and replayed through the rosbag backend; the paper's four
store the same values with it as without it. The ``raw-replay`` backend, also defined
here, serves the raw files of a run as an observation source.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import pytest

from acquisition.backend import BACKENDS, BackendType, Robot, Trial
from acquisition.raw import RawCodec, raw_path
from acquisition.ros.codecs import BagCodec, BagReading, camera_topics
from rocs.config import ExperimentConfig, ExtractionConfig, load_config
from rocs.core.definitions import PropertyDef, register_physical, unregister_physical
from rocs.core.errors import RocsError
from rocs.core.observation import CameraModel, Observation, RGBDFrame
from rocs.experiments import EXPERIMENTS, ExperimentSpec, load_raw
from rocs.extraction import Extracted, Extractor
from rocs.pipeline import acquire, reextract
from rocs.properties.value import PropertyValue
from rocs.store import Store

ROOT = Path(__file__).resolve().parents[2]
CLASSES = ["ball", "book"]  # red and blue in the catalog, unlike the table


@dataclass(frozen=True)
class ColourData:
    """The top camera's view of the object on the table."""

    top: RGBDFrame


def colour_controller(robot: Robot, trial: Trial, params: ExperimentConfig, inputs: Mapping) -> Observation:
    robot.place(trial.instance, trial.repetition, trial.seed, "table")
    robot.wait(params.settle_time)
    data = ColourData(robot.capture("top"))
    return Observation(trial.instance, trial.class_name, trial.repetition, "colour", robot.name, trial.seed, data, meta={"sim_time": robot.time()})


def colour_extractor(data: ColourData, params: ExtractionConfig, inputs: Mapping) -> Extracted:
    """Mean colour of the object's upper half: the pixels more than half the object's
    height (from the visual experiment) nearer than the table, which the top camera sees
    1 m below it."""
    height = inputs.get("height")
    if height is None:
        return Extracted([PropertyValue.failed("colour", "needs the object height from the visual experiment")])
    depth = data.top.depth
    table = float(data.top.camera.world_from_camera[2, 3])
    mask = (depth > 0) & (depth < table - height / 2)
    if mask.sum() < 20:
        return Extracted([PropertyValue.failed("colour", f"only {int(mask.sum())} object pixels")])
    rgb = data.top.rgb[mask].mean(axis=0) / 255.0
    return Extracted([PropertyValue.ok("colour", *rgb)], features={"pixels": int(mask.sum())})


def _camera_json(cam: CameraModel) -> dict:
    return {"name": cam.name, "width": cam.width, "height": cam.height, "fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy}


COLOUR_RAW = RawCodec(
    ColourData,
    encode=lambda d: ({"camera": _camera_json(d.top.camera), "stamp": d.top.stamp}, {"rgb": d.top.rgb, "depth": d.top.depth, "pose": d.top.camera.world_from_camera}),
    decode=lambda h, a: ColourData(RGBDFrame(CameraModel(world_from_camera=a["pose"], **h["camera"]), a["rgb"], a["depth"], h["stamp"])),
)


def _read_colour(r: BagReading) -> ColourData:
    return ColourData(r.frame("top", r.need("top.depth", r.topics.cameras["top"].depth)[-1]))


COLOUR_BAG = BagCodec(
    ColourData,
    topics=lambda t: camera_topics(t, "top"),
    session=lambda d: {},
    write=lambda d, w: w.frame("top", d.top),
    read=_read_colour,
)

COLOUR = ExperimentSpec("colour", ColourData, colour_controller, Extractor(ColourData, colour_extractor), COLOUR_RAW, COLOUR_BAG, needs=("visual",))


@pytest.fixture(scope="module")
def cfg():
    config = load_config(ROOT / "config" / "rocs.yaml")
    return config.model_copy(update={"acquisition": config.acquisition.model_copy(update={"catalog": ROOT / "config" / "catalog" / "household.yaml"})})


def _with_bags(cfg, bags: Path | None, read: Path | None = None):
    ros = cfg.acquisition.ros.model_copy(update={"record_bags": bags, "bags": read, "topics": ROOT / "config" / "ros.yaml"})
    return cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"ros": ros})})


def _values(run: Path) -> dict:
    with Store(run) as store:
        return {(m.instance, m.experiment, m.property, m.dimension): (m.value, m.status) for m in store.measurements(include_failed=True)}


@pytest.fixture(scope="module")
def runs(cfg, tmp_path_factory):
    """The two classes without the colour experiment, then with it (raw data kept, bags
    recorded), re-extracted, and replayed from the bags; the registration is undone
    before the tests look at the results."""
    tmp = tmp_path_factory.mktemp("extension")
    acquire(cfg, tmp / "four", classes=CLASSES, instances=1, repetitions=1)
    register_physical(PropertyDef("colour", ("red", "green", "blue"), "physical", experiment="colour"))
    EXPERIMENTS.register(COLOUR)
    try:
        report = acquire(_with_bags(cfg, tmp / "bags"), tmp / "five", classes=CLASSES, instances=1, repetitions=1, keep_raw=True)
        reextract(cfg, tmp / "five", tmp / "again")
        acquire(_with_bags(cfg, None, tmp / "bags"), tmp / "replayed", backend="rosbag", repetitions=1)
        values = {name: _values(tmp / name) for name in ("four", "five", "again", "replayed")}
    finally:
        EXPERIMENTS.unregister("colour")
        unregister_physical("colour")
    return tmp, report, values


def test_an_added_experiment_is_acquired_stored_and_extracted(runs):
    tmp, report, values = runs
    assert report["stored"] == 2 and report["failed_observations"] == 0 and report["inserted"] == 10
    colour = {inst: [values["five"][(inst, "colour", "colour", d)] for d in ("red", "green", "blue")] for inst in ("ball_1", "book_1")}
    assert all(status == "ok" and 0.0 <= value <= 1.0 for c in colour.values() for value, status in c)
    (red, _), (_, _), (blue, _) = colour["ball_1"]
    assert red > blue + 0.2  # the ball is red (0.85, 0.25, 0.2)
    (red, _), (_, _), (blue, _) = colour["book_1"]
    assert blue > red + 0.2  # the book is blue (0.2, 0.35, 0.7)
    assert raw_path(tmp / "five", "ball_1", 1, "colour").is_file()


def test_the_paper_experiments_store_the_same_values_beside_it(runs):
    _, _, values = runs
    four = values["four"]
    assert four and {k: v for k, v in values["five"].items() if k[1] != "colour"} == four


def test_raw_files_and_bags_of_the_added_experiment_give_its_values_again(runs):
    tmp, _, values = runs
    assert values["again"] == values["five"]
    assert values["replayed"] == values["five"]
    assert (tmp / "bags" / "book_1" / "r1_colour.bag").is_file()


def test_registering_a_broken_spec_fails_with_what_is_wrong():
    with pytest.raises(RocsError, match="measures nothing"):
        EXPERIMENTS.register(COLOUR)  # its property is not defined outside the fixture
    wrong = ExperimentSpec("smell", ColourData, colour_controller, Extractor(ColourData, colour_extractor), COLOUR_RAW, needs=("taste",))
    with pytest.raises(RocsError, match="needs taste"):
        EXPERIMENTS.register(wrong)
    assert EXPERIMENTS.names() == ("visual", "rigidity", "roughness", "weight")


class RawReplay:
    """An observation source of this test: the raw files of a run directory."""

    name = "raw-replay"

    def __init__(self, run_dir: Path):
        self.run_dir = run_dir

    def observe(self, experiment: str, trial: Trial) -> Observation:
        return load_raw(raw_path(self.run_dir, trial.instance, trial.repetition, experiment))

    def close(self) -> None:
        pass


def test_a_backend_registered_from_outside_is_acquired_through(cfg, runs, tmp_path):
    tmp, _, values = runs
    # The colour run's raw files hold five experiments; with the four registered, four are replayed.
    BACKENDS.register(BackendType("raw-replay", lambda config, experiments: RawReplay(tmp / "five")))
    try:
        report = acquire(cfg, tmp_path / "run", backend="raw-replay", classes=CLASSES, instances=1, repetitions=1)
        assert report["stored"] == 2
        assert _values(tmp_path / "run") == values["four"]
        with Store(tmp_path / "run") as store:
            assert {o.backend for o in store.observations()} == {"twin"}  # the observations say where they were made
            assert store.ground_truth() == []  # a replay knows no ground truth
    finally:
        BACKENDS.unregister("raw-replay")
    with pytest.raises(RocsError, match="backend 'raw-replay' is not available"):
        acquire(cfg, tmp_path / "gone", backend="raw-replay", classes=CLASSES, instances=1, repetitions=1)


class Nothing:
    def close(self) -> None:
        pass


def test_a_backend_that_is_neither_robot_nor_source_is_refused(cfg, tmp_path):
    BACKENDS.register(BackendType("nothing", lambda config, experiments: Nothing()))
    try:
        with pytest.raises(RocsError, match="neither a Robot nor an ObservationSource"):
            acquire(cfg, tmp_path / "run", backend="nothing", classes=["ball"], instances=1, repetitions=1)
    finally:
        BACKENDS.unregister("nothing")
