"""From one observation to its property values: features, then the property functions.

:func:`extract` runs one experiment's :class:`Extractor` on an observation, the step that
acquisition (``rocs acquire``) and re-extraction (``rocs extract``) take for every
observation, whichever backend produced it; the experiment specs
(:mod:`rocs.experiments`) say which extractor is an experiment's. This module defines the
four built-in ones. An extractor's :attr:`Extracted.context` goes to the experiments of
the same repetition that need it: the visual experiment's (the object's height) to
rigidity, because ``ri = def / h`` needs the height ``h``.

Besides the paper's properties, the visual experiment stores the absolute-scale RoCS
extensions (:data:`rocs.properties.ABSOLUTE`, :mod:`rocs.properties.absolute`): ``extent``
(length, width, height in metres, the box before normalisation), ``top_area`` (m²),
``cavity_depth`` (m) and ``capacity`` (ml), from the same features; knowledge generation
builds qualities for them beside the ten, and a store without them (the published
dataset) gives the paper's knowledge unchanged.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from rocs.core.observation import ExperimentData, Observation, RigidityData, RoughnessData, VisualData, WeightData
from rocs.config import ExtractionConfig
from rocs.core.errors import RocsError
from rocs.features import (
    Cloud,
    MeasurementError,
    TopPlane,
    bounding_box,
    cavity_features,
    depth_to_cloud,
    find_marker,
    find_markers,
    find_table,
    object_points,
    press_event,
    scale_reading,
    sliding_onset,
    top_level_plane,
)
from rocs.core.definitions import SIZE_DIMS, absolute_of_experiment, physical_of_experiment
from rocs.properties import absolute, flatness, heaviness, hollowness, rigidity, roughness, size
from rocs.properties.value import PropertyValue
from rocs.core.status import Status
from rocs.core.records import MeasuredValue, ObservationRecord

EXTENT = "extent"
# The cavity marker is small (3 cm) and far (a metre): looked for again in the top view
# enlarged 3x when not found at its own size (see rocs.features.markers.find_markers).
CAVITY_MARKER_MAGNIFY = 3
# The extent is the box that size normalises, so it has size's dimensions.
EXTENT_DIMS = SIZE_DIMS

Values = dict[tuple[str, str], MeasuredValue]


@dataclass(frozen=True)
class ExtractionResult:
    """The values one observation yields.

    Attributes:
        values: ``{(property, dimension): (value, status, reason)}``, the shape of
            :attr:`rocs.store.ObservationRecord.values`; a failed value is ``None``.
        context: what later experiments of the same instance and repetition need:
            ``height`` (metres) when the visual experiment measured it.
        status: ``"ok"`` when at least one value was measured, else ``"failed"``.
        reason: the failures' reasons, when every value failed.
        features: the feature data behind the values, by name, for diagnostics and the
            accuracy report (not stored). The visual experiment's include, as far as
            it got, each camera's cloud, table and object points (``side_cloud``,
            ``side_table``, ``side_object``, and the same for ``top``), which
            ``rocs inspect`` writes out.
    """

    values: Values
    context: dict = field(default_factory=dict)
    status: str = Status.OK
    reason: str = ""
    features: dict = field(default_factory=dict)

    def record(self, observation: Observation) -> ObservationRecord:
        """The store record of this result for the observation it came from."""
        return ObservationRecord(
            instance=observation.instance,
            class_name=observation.class_name,
            repetition=observation.repetition,
            experiment=observation.experiment,
            backend=observation.backend,
            seed=observation.seed,
            status=self.status,
            reason=self.reason,
            values=dict(self.values),
        )


@dataclass(frozen=True)
class Extracted:
    """What an extractor found in one observation's data.

    Attributes:
        values: one value per property the experiment measures (each may be failed).
        extensions: the absolute-scale extensions' values (:data:`rocs.properties.ABSOLUTE`),
            the shape of :attr:`ExtractionResult.values`.
        context: what later experiments of the same repetition need (``height``, metres).
        features: the feature data behind the values, by name (not stored).
    """

    values: list[PropertyValue]
    extensions: Values = field(default_factory=dict)
    context: dict = field(default_factory=dict)
    features: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Extractor:
    """How one experiment's data become property values.

    Attributes:
        data_type: the experiment data class it reads.
        run: ``run(data, params, inputs)``: ``inputs`` merges the contexts of the
            experiments this one needs (empty when there are none).

    The properties an extractor gives values for are those whose ``experiment`` is its
    experiment's (:mod:`rocs.core.definitions`); an observation that failed stores each
    of them as failed.
    """

    data_type: type
    run: Callable[[ExperimentData, ExtractionConfig, Mapping], Extracted]


def _attempt(name: str, failures: dict[str, str], step: Callable):
    """Run one feature step; a measurement failure is recorded under ``name``, not raised."""
    try:
        return step()
    except MeasurementError as exc:
        failures[name] = str(exc)
        return None


def _failed_extensions(experiment: str, reason: str) -> Values:
    values: Values = {}
    for prop in absolute_of_experiment(experiment):
        values.update(PropertyValue.failed(prop.name, reason).records())
    return values


def _flatness(plane: TopPlane | None, side_object: Cloud | None, failures: dict[str, str], params: ExtractionConfig) -> PropertyValue:
    # Flatness counts the object's points from both cameras (see rocs.properties.flatness):
    # from the top camera alone it would be another quantity, so it fails without the side.
    if plane is None:
        return PropertyValue.failed("flatness", failures["top"])
    if side_object is None:
        return PropertyValue.failed("flatness", f"needs the side camera's view of the object too: {failures['side']}")
    return flatness.extract(plane, params)


def _visual(data: VisualData, params: ExtractionConfig, inputs: Mapping) -> Extracted:
    failures: dict[str, str] = {}
    features: dict = {}
    geometry = dict(leaf=params.voxel_leaf, threshold=params.ransac_threshold, iterations=params.ransac_iterations, seed=params.seed)
    roi = dict(radius=params.roi_radius, max_height=params.roi_height, cluster_distance=params.cluster_distance)

    # Side camera: table, object, bounding box -> size and the height h.
    box = None
    side_ref = find_marker(data.side, data.reference_marker)
    if side_ref is None:
        failures["side"] = f"reference marker {data.reference_marker.marker_id} not seen by the side camera"
    else:
        def side_box():
            cloud = features["side_cloud"] = depth_to_cloud(data.side)
            table = features["side_table"] = find_table(cloud, side_ref.world_position, **geometry)
            obj = features["side_object"] = object_points(cloud, table, side_ref.world_position, **roi)
            return bounding_box(obj, table, edge_correction=params.edge_correction)

        box = _attempt("side", failures, side_box)
    features["box"] = box

    # Top camera: table, object, top-level plane -> flatness; markers -> cavity floor.
    # Both markers come from one detection pass over the top image.
    top_ref, cavity_marker = find_markers(data.top, [data.reference_marker, data.cavity_marker], magnify=[1, CAVITY_MARKER_MAGNIFY])
    top_table = top_object = top_cloud = plane = cavity = None
    if top_ref is None:
        failures["top"] = f"reference marker {data.reference_marker.marker_id} not seen by the top camera"
    else:
        top_cloud = features["top_cloud"] = depth_to_cloud(data.top)
        top_table = features["top_table"] = _attempt("top", failures, lambda: find_table(top_cloud, top_ref.world_position, **geometry))
        if top_table is not None:
            def top_plane():
                obj = features["top_object"] = object_points(top_cloud, top_table, top_ref.world_position, **roi)
                return top_level_plane(obj, top_table, beside=features.get("side_object"), normal_radius=params.normal_radius, normal_angle=params.normal_angle, **geometry)

            plane = _attempt("top", failures, top_plane)
            top_object = features.get("top_object")
            if cavity_marker is None:
                failures["cavity"] = f"cavity marker {data.cavity_marker.marker_id} not seen by the top camera"
            else:
                cavity = cavity_features(data.top, top_ref, cavity_marker, top_table.plane.normal)
    features.update(top_plane=plane, cavity=cavity, side_marker=side_ref, top_marker=top_ref)

    values = [
        size.extract(box, params) if box is not None else PropertyValue.failed("size", failures["side"]),
        _flatness(plane, features.get("side_object"), failures, params),
    ]
    if box is None:
        values.append(PropertyValue.failed("hollowness", f"needs the object height: {failures['side']}"))
    elif cavity is None:
        values.append(PropertyValue.failed("hollowness", failures.get("cavity") or failures["top"]))
    else:
        values.append(hollowness.extract(hollowness.HollownessFeatures(box.height, cavity.base), params))
    context = {"height": box.height} if box is not None else {}
    extensions: Values = {}
    absolute_features = absolute.AbsoluteFeatures(box, cavity, top_object, top_cloud, top_table, failures)
    for value in absolute.extract(absolute_features, params):
        extensions.update(value.records())
    return Extracted(values, extensions, context, features)


def _rigidity(data: RigidityData, params: ExtractionConfig, inputs: Mapping) -> Extracted:
    try:
        press = press_event(data.trace, data.effort_limit, k=params.contact_sigma, window=params.contact_window)
    except MeasurementError as exc:
        return Extracted([PropertyValue.failed("rigidity", str(exc))])
    height = inputs.get("height")
    if height is None:
        return Extracted([PropertyValue.failed("rigidity", "needs the object height from the visual experiment of the same repetition, which gave none")], features={"press": press})
    return Extracted([rigidity.extract(rigidity.RigidityFeatures(press, float(height)), params)], features={"press": press})


def _single(prop: str, measure: Callable, module, params: ExtractionConfig) -> Extracted:
    try:
        feature = measure()
    except MeasurementError as exc:
        return Extracted([PropertyValue.failed(prop, str(exc))])
    return Extracted([module.extract(feature, params)], features={prop: feature})


def _roughness(data: RoughnessData, params: ExtractionConfig, inputs: Mapping) -> Extracted:
    return _single("roughness", lambda: sliding_onset(data), roughness, params)


def _weight(data: WeightData, params: ExtractionConfig, inputs: Mapping) -> Extracted:
    return _single("heaviness", lambda: scale_reading(data), heaviness, params)


VISUAL = Extractor(VisualData, _visual)
RIGIDITY = Extractor(RigidityData, _rigidity)
ROUGHNESS = Extractor(RoughnessData, _roughness)
WEIGHT = Extractor(WeightData, _weight)


def extract(observation: Observation, params: ExtractionConfig, extractor: Extractor, inputs: Mapping | None = None) -> ExtractionResult:
    """Extract every property value an observation yields with its experiment's extractor.

    Args:
        observation: one experiment on one instance and repetition.
        params: extraction parameters (``config.extraction``).
        extractor: the experiment's extractor (its spec's, :mod:`rocs.experiments`).
        inputs: the merged :attr:`ExtractionResult.context` of the experiments it needs,
            of the same instance and repetition (the visual one's height for rigidity).

    Returns:
        The values (each ok, sanitized or failed with its reason) and the context.

    Raises:
        RocsError: when the observation is malformed (data of another experiment's type,
            arrays of the wrong shape).
    """
    experiment = observation.experiment
    props = [p.name for p in physical_of_experiment(experiment)]
    if observation.status == Status.FAILED or observation.data is None:
        reason = observation.reason or "the experiment returned no data"
        values: Values = {}
        for name in props:
            values.update(PropertyValue.failed(name, reason).records())
        values.update(_failed_extensions(experiment, reason))
        return ExtractionResult(values, {}, Status.FAILED, reason)
    if not isinstance(observation.data, extractor.data_type):
        raise RocsError(
            f"observation {observation.instance} repetition {observation.repetition}: {experiment} experiment carries "
            f"{type(observation.data).__name__}, expected {extractor.data_type.__name__}"
        )
    found = extractor.run(observation.data, params, inputs if inputs is not None else {})
    # A value outside its physical range (rocs.core.ranges) is stored as failed, not as data.
    checked = [value.within_range() for value in found.values]
    values = {}
    for value in checked:
        values.update(value.records())
    values.update(found.extensions)
    failed = [v for v in checked if v.status == Status.FAILED]
    if len(failed) == len(checked):
        return ExtractionResult(values, found.context, Status.FAILED, "; ".join(f"{v.property}: {v.reason}" for v in failed), found.features)
    return ExtractionResult(values, found.context, Status.OK, "", found.features)


__all__ = ["EXTENT", "EXTENT_DIMS", "Extracted", "ExtractionResult", "Extractor", "RIGIDITY", "ROUGHNESS", "VISUAL", "WEIGHT", "extract"]
