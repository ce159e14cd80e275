"""From one observation to its property values: features, then the property functions.

:func:`extract` is the one entry point that acquisition (``rocs acquire``) and
re-extraction (``rocs extract``) call for every observation, whichever backend produced
it. The visual experiment runs first for an instance and repetition; its
:attr:`ExtractionResult.context` (the object's height) goes to the rigidity experiment
of the same repetition, because ``ri = def / h`` needs the height ``h``.

Besides the paper's properties, the visual experiment stores the absolute-scale RoCS
extensions (:data:`rocs.properties.ABSOLUTE`, :mod:`rocs.properties.absolute`): ``extent``
(length, width, height in metres, the box before normalisation), ``top_area`` (m²),
``cavity_depth`` (m) and ``capacity`` (ml), from the same features; knowledge generation
builds qualities for them beside the ten, and a store without them (the published
dataset) gives the paper's knowledge unchanged.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from rocs.core.observation import Observation, RigidityData, RoughnessData, VisualData, WeightData
from rocs.config import ExtractionConfig
from rocs.core.errors import RocsError
from rocs.features import (
    MeasurementError,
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


def _visual(data: VisualData, params: ExtractionConfig) -> tuple[list[PropertyValue], Values, dict, dict]:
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
                return top_level_plane(obj, top_table, normal_radius=params.normal_radius, normal_angle=params.normal_angle, **geometry)

            plane = _attempt("top", failures, top_plane)
            top_object = features.get("top_object")
            if cavity_marker is None:
                failures["cavity"] = f"cavity marker {data.cavity_marker.marker_id} not seen by the top camera"
            else:
                cavity = cavity_features(data.top, top_ref, cavity_marker, top_table.plane.normal)
    features.update(top_plane=plane, cavity=cavity, side_marker=side_ref, top_marker=top_ref)

    values = [
        size.extract(box, params) if box is not None else PropertyValue.failed("size", failures["side"]),
        flatness.extract(plane, params) if plane is not None else PropertyValue.failed("flatness", failures["top"]),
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
    return values, extensions, context, features


def _rigidity(data: RigidityData, params: ExtractionConfig, context: dict) -> tuple[PropertyValue, dict]:
    try:
        press = press_event(data.trace, data.effort_limit, k=params.contact_sigma, window=params.contact_window)
    except MeasurementError as exc:
        return PropertyValue.failed("rigidity", str(exc)), {}
    height = context.get("height")
    if height is None:
        return PropertyValue.failed("rigidity", "needs the object height from the visual experiment of the same repetition, which gave none"), {"press": press}
    return rigidity.extract(rigidity.RigidityFeatures(press, float(height)), params), {"press": press}


def _single(prop: str, step: Callable, module) -> tuple[PropertyValue, dict]:
    try:
        features = step()
    except MeasurementError as exc:
        return PropertyValue.failed(prop, str(exc)), {}
    return module.extract(features[0], features[1]), {prop: features[0]}


_DATA_TYPES = {"visual": VisualData, "rigidity": RigidityData, "roughness": RoughnessData, "weight": WeightData}


def extract(observation: Observation, params: ExtractionConfig, context: dict | None = None) -> ExtractionResult:
    """Extract every property value an observation yields.

    Args:
        observation: one experiment on one instance and repetition.
        params: extraction parameters (``config.extraction``).
        context: the visual result's :attr:`ExtractionResult.context` of the same instance
            and repetition, for rigidity; ignored by the other experiments.

    Returns:
        The values (each ok, sanitized or failed with its reason) and the context.

    Raises:
        RocsError: when the observation is malformed (unknown experiment, data of another
            experiment's type, arrays of the wrong shape).
    """
    experiment = observation.experiment
    if experiment not in _DATA_TYPES:
        raise RocsError(f"observation {observation.instance} repetition {observation.repetition}: unknown experiment {experiment!r}; expected one of {sorted(_DATA_TYPES)}")
    props = [p.name for p in physical_of_experiment(experiment)]
    if observation.status == Status.FAILED or observation.data is None:
        reason = observation.reason or "the experiment returned no data"
        values: Values = {}
        for name in props:
            values.update(PropertyValue.failed(name, reason).records())
        values.update(_failed_extensions(experiment, reason))
        return ExtractionResult(values, {}, Status.FAILED, reason)
    if not isinstance(observation.data, _DATA_TYPES[experiment]):
        raise RocsError(
            f"observation {observation.instance} repetition {observation.repetition}: {experiment} experiment carries "
            f"{type(observation.data).__name__}, expected {_DATA_TYPES[experiment].__name__}"
        )
    data = observation.data
    out_context: dict = {}
    extra: Values = {}
    if experiment == "visual":
        results, extra, out_context, features = _visual(data, params)
    elif experiment == "rigidity":
        result, features = _rigidity(data, params, context or {})
        results = [result]
    elif experiment == "roughness":
        result, features = _single("roughness", lambda: (sliding_onset(data), params), roughness)
        results = [result]
    else:
        result, features = _single("heaviness", lambda: (scale_reading(data), params), heaviness)
        results = [result]
    values = {}
    for value in results:
        values.update(value.records())
    values.update(extra)
    failed = [v for v in results if v.status == Status.FAILED]
    if len(failed) == len(results):
        return ExtractionResult(values, out_context, Status.FAILED, "; ".join(f"{v.property}: {v.reason}" for v in failed), features)
    return ExtractionResult(values, out_context, Status.OK, "", features)


__all__ = ["EXTENT", "EXTENT_DIMS", "ExtractionResult", "extract"]
