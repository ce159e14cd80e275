"""What the extractors saw in a visual observation, as point clouds to look at.

:func:`segment_visual` runs the extractor on a raw visual observation (the same
:func:`rocs.extraction.extract` that acquisition runs) and keeps the segmentation behind
its values; :func:`inspect_instance` writes it, for every repetition of an instance kept
with ``rocs acquire --keep-raw``, as PLY files (world frame, metres, RGB from the camera):

``<camera>_scene.ply``
    the camera's cloud on the voxel grid the table is searched on (voxel centroids, the
    mean colour of their pixels);
``<camera>_table.ply``
    the table plane's points: no farther from the refined plane than the margin where
    object points begin;
``<camera>_object.ply``
    the object's points (the side ones are what the bounding box measures);
``top_plane.ply``, ``side_plane.ply``
    the object's top-level plane points from the top camera, and the side camera's points
    in the plane's band (flatness counts the first and the share ``beside_agreement`` of
    the second against ``top_object`` and ``side_object`` together, see
    :mod:`rocs.properties.flatness`).

``inspect.json`` beside them gives each file's point count and bounds and the extractor's
own numbers (table plane, bounding box, top plane, the values and their status).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from acquisition import raw
from acquisition.raw import RAW_DIR, load_observation, raw_path
from rocs.config import ExtractionConfig
from rocs.core.errors import RocsError
from rocs.core.observation import Observation, RGBDFrame, VisualData
from rocs.extraction import VISUAL, extract
from rocs.features.clouds import Cloud, voxel_grid
from rocs.features.segmentation import Table
from rocs.inspection.ply import write_ply

CAMERAS = ("side", "top")
SUMMARY = "inspect.json"


@dataclass(frozen=True)
class SegmentedCloud:
    """One cloud of a view, ready to write.

    Attributes:
        name: file stem, ``<camera>_<part>``.
        description: what the points are.
        points: shape (n, 3), world frame, metres.
        colors: shape (n, 3), uint8 RGB.
    """

    name: str
    description: str
    points: np.ndarray
    colors: np.ndarray


@dataclass(frozen=True)
class VisualSegmentation:
    """A visual observation's clouds and the extractor's numbers about them.

    Attributes:
        clouds: as far as segmentation got, per camera scene, table, object, and the top plane.
        numbers: JSON-ready: each camera's table plane, the bounding box, the top plane,
            the values with status and reason.
    """

    clouds: list[SegmentedCloud]
    numbers: dict


def _colors(frame: RGBDFrame, cloud: Cloud) -> np.ndarray:
    return np.asarray(frame.rgb)[cloud.pixels[:, 0], cloud.pixels[:, 1], :3].astype(np.uint8)


def _scene(name: str, frame: RGBDFrame, cloud: Cloud, leaf: float) -> SegmentedCloud:
    grid = voxel_grid(cloud.points, leaf)
    rgb = _colors(frame, cloud).astype(np.float64)
    mean = np.column_stack([np.bincount(grid.voxel_of_point, weights=rgb[:, c], minlength=len(grid.counts)) for c in range(3)]) / grid.counts[:, None]
    return SegmentedCloud(f"{name}_scene", f"{name} camera cloud on the {leaf * 1000:g} mm voxel grid the table is searched on",
                          grid.points, np.rint(mean).astype(np.uint8))


def _table_json(table: Table) -> dict:
    return {"normal": table.plane.normal.tolist(), "offset": table.plane.offset, "noise": table.noise, "margin": table.margin}


def segment_visual(observation: Observation, params: ExtractionConfig) -> VisualSegmentation:
    """Extract a visual observation and keep the clouds the values came from.

    Args:
        observation: a visual observation (as :func:`acquisition.raw.load_observation` gives).
        params: the extraction parameters.

    Raises:
        RocsError: when the observation is not a visual one with data.
    """
    if observation.experiment != "visual" or not isinstance(observation.data, VisualData):
        raise RocsError(f"observation {observation.instance} repetition {observation.repetition}: "
                        f"only visual observations hold clouds to segment, this is {observation.experiment!r}")
    result = extract(observation, params, VISUAL)
    features = result.features
    clouds: list[SegmentedCloud] = []
    numbers: dict = {"values": [{"property": p, "dimension": d, "value": v, "status": str(s), "reason": r}
                                for (p, d), (v, s, r) in sorted(result.values.items())]}
    for camera in CAMERAS:
        frame: RGBDFrame = getattr(observation.data, camera)
        cloud, table, obj = (features.get(f"{camera}_{part}") for part in ("cloud", "table", "object"))
        if cloud is not None:
            clouds.append(_scene(camera, frame, cloud, params.voxel_leaf))
        if cloud is not None and table is not None:
            on_table = np.abs(table.height(cloud.points)) <= table.margin
            clouds.append(SegmentedCloud(f"{camera}_table", f"{camera} camera points within {table.margin * 1000:.2f} mm of the table plane",
                                         cloud.points[on_table], _colors(frame, cloud.subset(on_table))))
            numbers[f"{camera}_table"] = _table_json(table)
        if obj is not None:
            clouds.append(SegmentedCloud(f"{camera}_object", f"{camera} camera object points", obj.points, _colors(frame, obj)))
        marker = features.get(f"{camera}_marker")
        numbers[f"{camera}_marker"] = None if marker is None else np.asarray(marker.world_position, dtype=float).tolist()
    box = features.get("box")
    if box is not None:
        numbers["box"] = {"length": box.length, "width": box.width, "height": box.height, "points": box.points, "axes": box.axes.tolist()}
    plane = features.get("top_plane")
    top_object = features.get("top_object")
    if plane is not None and top_object is not None:
        numbers["top_plane"] = {"plane_points": plane.plane_points, "object_points": plane.object_points, "agreement": plane.agreement,
                                "tilt": plane.tilt, "top": plane.top,
                                "beside_band_points": plane.beside_band_points, "beside_points": plane.beside_points,
                                "beside_agreement": plane.beside_agreement}
        on_plane = top_object.subset(plane.on_plane)
        clouds.append(SegmentedCloud("top_plane", "top camera object points on the top-level plane", on_plane.points, _colors(observation.data.top, on_plane)))
        side_object = features.get("side_object")
        if side_object is not None and plane.beside_in_band is not None:
            side_plane = side_object.subset(plane.beside_in_band)
            clouds.append(SegmentedCloud("side_plane", "side camera object points in the top-level plane's band (flatness counts the share beside_agreement of them)", side_plane.points, _colors(observation.data.side, side_plane)))
    return VisualSegmentation(clouds, numbers)


def _repetitions(run_dir: Path, instance: str) -> list[int]:
    root = Path(run_dir) / RAW_DIR
    if not root.is_dir():
        raise RocsError(f"{run_dir}: no raw observations (acquire with `rocs acquire --keep-raw` to keep them)")
    instances = sorted(p.name for p in root.iterdir() if p.is_dir())
    if instance not in instances:
        shown = ", ".join(instances[:10]) + (f" and {len(instances) - 10} more" if len(instances) > 10 else "")
        raise RocsError(f"{root}: no raw observations of instance {instance!r}; there are: {shown or 'none'}")
    reps = sorted(int(m.group(1)) for p in (root / instance).iterdir() if (m := re.fullmatch(r"r(\d+)_visual\.npz", p.name)))
    if not reps:
        raise RocsError(f"{root / instance}: no raw visual observation")
    return reps


def inspect_instance(run_dir: Path | str, instance: str, out_dir: Path | str, params: ExtractionConfig, *, repetition: int | None = None) -> dict:
    """Write the segmented clouds of an instance's visual observations as PLY files.

    Args:
        run_dir: a run directory acquired with ``--keep-raw``.
        instance: the instance name.
        out_dir: where ``r<repetition>/<cloud>.ply`` and ``inspect.json`` go (created).
        params: the extraction parameters.
        repetition: only this repetition (default: every one kept).

    Returns:
        The summary written as ``inspect.json``: per repetition, each file's path, point
        count and bounds (world frame, metres) and the extractor's numbers.

    Raises:
        RocsError: when the run has no raw observations of the instance or repetition.
    """
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    reps = _repetitions(run_dir, instance)
    if repetition is not None:
        if repetition not in reps:
            raise RocsError(f"{run_dir / RAW_DIR / instance}: no raw visual observation of repetition {repetition}; kept: {', '.join(map(str, reps))}")
        reps = [repetition]
    summary: dict = {"run": str(run_dir), "instance": instance, "frame": "world", "units": "metres",
                     "extraction": params.model_dump(mode="json"), "repetitions": {}}
    for rep in reps:
        observation = load_observation(raw_path(run_dir, instance, rep, "visual"), {"visual": raw.VISUAL})
        segmentation = segment_visual(observation, params)
        files = []
        for cloud in segmentation.clouds:
            comments = [f"RoCS inspect: {cloud.description}", f"instance {instance} repetition {rep}", "frame world, units metres"]
            path = write_ply(out_dir / f"r{rep}" / f"{cloud.name}.ply", cloud.points, cloud.colors, comments)
            bounds = [cloud.points.min(axis=0).tolist(), cloud.points.max(axis=0).tolist()] if len(cloud.points) else None
            files.append({"name": cloud.name, "file": str(path), "description": cloud.description, "points": len(cloud.points), "bounds": bounds})
        summary["repetitions"][str(rep)] = {"files": files, **segmentation.numbers}
    out_dir.mkdir(parents=True, exist_ok=True)
    summary_path = out_dir / SUMMARY
    summary["summary"] = str(summary_path)
    summary_path.write_text(json.dumps(summary, indent=2), encoding="utf-8")
    return summary


__all__ = ["CAMERAS", "SegmentedCloud", "VisualSegmentation", "inspect_instance", "segment_visual"]
