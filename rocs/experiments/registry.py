"""The experiment registry: :class:`ExperimentSpec`, :data:`EXPERIMENTS` and the steps
that look an experiment up in it (see :mod:`rocs.experiments`)."""

from __future__ import annotations

import zlib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from acquisition.backend import Controller, Robot, Trial
from acquisition.raw import RawCodec, load_observation, save_observation
from rocs.config import ExperimentConfig, ExtractionConfig
from rocs.core.definitions import absolute_of_experiment, physical_of_experiment
from rocs.core.errors import RocsError
from rocs.core.observation import Observation
from rocs.extraction import ExtractionResult, Extractor
from rocs.extraction import extract as _extract

if TYPE_CHECKING:  # named for readers; the ROS codecs are imported by the specs that have one
    from acquisition.ros.codecs import BagCodec


@dataclass(frozen=True)
class ExperimentSpec:
    """One experiment, end to end.

    Attributes:
        name: a lower-case identifier; observations, raw files and bags carry it.
        data_type: the class of its observations' data.
        controller: ``controller(robot, trial, params, inputs) -> Observation``, the
            control loop; ``inputs`` merges the extraction contexts of ``needs``.
        extractor: how its data become property values.
        raw_codec: how its data go into a raw file (``--keep-raw``) and come back.
        bag_codec: how its data go into a bag and come back; None when they cannot be
            (the experiment then cannot be recorded or replayed from bags).
        needs: the experiments whose extraction context it receives, for its controller
            and its extractor (registered before it).
        previews: ``previews(data) -> {name: BGR image}``, what ``--preview`` writes of
            an observation (None: nothing).
    """

    name: str
    data_type: type
    controller: Controller
    extractor: Extractor
    raw_codec: RawCodec
    bag_codec: BagCodec | None = None
    needs: tuple[str, ...] = field(default_factory=tuple)
    previews: Callable[[object], dict[str, np.ndarray]] | None = None

    @property
    def properties(self) -> list[str]:
        """The physical properties it measures."""
        return [p.name for p in physical_of_experiment(self.name)]


class ExperimentRegistry:
    """The experiment specs by name, in acquisition order."""

    def __init__(self) -> None:
        self._specs: dict[str, ExperimentSpec] = {}

    def register(self, spec: ExperimentSpec) -> ExperimentSpec:
        """Add ``spec`` after the registered ones.

        Raises:
            RocsError: when the name is taken or not an identifier, a codec or the
                extractor reads another data class, a needed experiment is not registered
                yet, or the experiment measures nothing.
        """
        where = f"experiment {spec.name!r}"
        if not spec.name.isidentifier() or spec.name != spec.name.lower():
            raise RocsError(f"{where}: a name is a lower-case identifier")
        if spec.name in self._specs:
            raise RocsError(f"{where} is already registered")
        for part, codec in (("extractor", spec.extractor), ("raw codec", spec.raw_codec), ("bag codec", spec.bag_codec)):
            if codec is not None and codec.data_type is not spec.data_type:
                raise RocsError(f"{where}: its {part} reads {codec.data_type.__name__}, its data are {spec.data_type.__name__}")
        unknown = [n for n in spec.needs if n not in self._specs]
        if unknown:
            raise RocsError(f"{where} needs {', '.join(unknown)}, which must be registered before it")
        if not spec.properties and not absolute_of_experiment(spec.name):
            raise RocsError(f"{where} measures nothing: register its properties (rocs.core.definitions.register_physical) first")
        self._specs[spec.name] = spec
        return spec

    def unregister(self, name: str) -> None:
        """Remove an experiment that no other registered one needs."""
        users = [s.name for s in self._specs.values() if name in s.needs]
        if users:
            raise RocsError(f"experiment {name!r} is needed by {', '.join(users)}")
        self._specs.pop(name, None)

    def get(self, name: str) -> ExperimentSpec:
        try:
            return self._specs[name]
        except KeyError:
            raise RocsError(f"unknown experiment {name!r}; expected one of {', '.join(self._specs)}") from None

    def names(self) -> tuple[str, ...]:
        return tuple(self._specs)

    def index(self, name: str) -> int:
        """The experiment's place in acquisition order (part of its seeds)."""
        return self.names().index(self.get(name).name)

    def raw_codecs(self) -> dict[str, RawCodec]:
        return {n: s.raw_codec for n, s in self._specs.items()}

    def bag_codecs(self) -> dict[str, BagCodec]:
        """The bag codecs of the experiments that have one."""
        return {n: s.bag_codec for n, s in self._specs.items() if s.bag_codec is not None}

    def __iter__(self) -> Iterator[ExperimentSpec]:
        return iter(list(self._specs.values()))

    def __len__(self) -> int:
        return len(self._specs)

    def __contains__(self, name: object) -> bool:
        return name in self._specs


EXPERIMENTS = ExperimentRegistry()


def seed_for(base_seed: int, instance: str, repetition: int, experiment: str) -> int:
    """The seed of one (instance, repetition, experiment): stable across runs, processes
    and machines (CRC-32 of the name, not Python's salted ``hash``)."""
    seq = np.random.SeedSequence([base_seed, zlib.crc32(instance.encode()), repetition, EXPERIMENTS.index(experiment)])
    return int(seq.generate_state(1, dtype=np.uint64)[0] >> 1)


def inputs_for(spec: ExperimentSpec, contexts: Mapping[str, Mapping]) -> dict:
    """What ``spec`` gets from the experiments it needs: their extraction contexts of the
    same repetition, merged in the order of ``spec.needs`` (an experiment that measured
    nothing contributes nothing, so no stale value from another repetition gets in)."""
    merged: dict = {}
    for name in spec.needs:
        merged.update(contexts.get(name, {}))
    return merged


def run(robot: Robot, experiment: str, trial: Trial, params: ExperimentConfig, inputs: Mapping | None = None) -> Observation:
    """Run one experiment's controller on ``robot``."""
    return EXPERIMENTS.get(experiment).controller(robot, trial, params, inputs if inputs is not None else {})


def extract(observation: Observation, params: ExtractionConfig, inputs: Mapping | None = None) -> ExtractionResult:
    """Extract every property value an observation yields, with its experiment's extractor.

    Args:
        observation: one experiment on one instance and repetition.
        params: extraction parameters (``config.extraction``).
        inputs: what the experiment needs from the others of the same repetition
            (:func:`inputs_for`; the visual result's context for rigidity).

    Raises:
        RocsError: when the observation is malformed (unknown experiment, data of another
            experiment's type, arrays of the wrong shape).
    """
    if observation.experiment not in EXPERIMENTS:
        raise RocsError(
            f"observation {observation.instance} repetition {observation.repetition}: unknown experiment "
            f"{observation.experiment!r}; expected one of {', '.join(EXPERIMENTS.names())}"
        )
    return _extract(observation, params, EXPERIMENTS.get(observation.experiment).extractor, inputs)


def save_raw(path: Path, observation: Observation) -> None:
    """Write an observation's raw file (:func:`acquisition.raw.save_observation`) with its experiment's codec."""
    save_observation(path, observation, EXPERIMENTS.get(observation.experiment).raw_codec)


def load_raw(path: Path) -> Observation:
    """Read a raw file of any registered experiment (:func:`acquisition.raw.load_observation`)."""
    return load_observation(path, EXPERIMENTS.raw_codecs())

