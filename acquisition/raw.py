"""Raw observations on disk (``rocs acquire --keep-raw``), one compressed ``.npz`` each.

A file holds the observation's arrays and a JSON header with everything else (names,
seed, status, camera models, marker specs), so :func:`load_observation` gives back an
:class:`~rocs.core.observation.Observation` equal to the one saved, and ``rocs extract`` can
run the extractors again without the backend. Layout: ``<run_dir>/raw/<instance>/
r<repetition>_<experiment>.npz``.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from rocs.core.observation import (
    CameraModel,
    JointTrace,
    MarkerSpec,
    Observation,
    RGBDFrame,
    RigidityData,
    RoughnessData,
    VisualData,
    WeightData,
)
from rocs.core.errors import RocsError

RAW_DIR = "raw"
FORMAT = "rocs-raw-1"


def raw_path(run_dir: Path, instance: str, repetition: int, experiment: str) -> Path:
    """Where an observation's raw file lives."""
    return Path(run_dir) / RAW_DIR / instance / f"r{repetition}_{experiment}.npz"


def _camera_json(cam: CameraModel) -> dict:
    return {"name": cam.name, "width": cam.width, "height": cam.height, "fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy}


def _camera(header: dict, pose: np.ndarray) -> CameraModel:
    return CameraModel(world_from_camera=np.asarray(pose, dtype=float), **header)


def save_observation(path: Path, obs: Observation) -> None:
    """Write ``obs`` to ``path`` (directories are created), atomically."""
    arrays: dict[str, np.ndarray] = {}
    header = {
        "format": FORMAT,
        "instance": obs.instance,
        "class_name": obs.class_name,
        "repetition": obs.repetition,
        "experiment": obs.experiment,
        "backend": obs.backend,
        "seed": obs.seed,
        "status": obs.status,
        "reason": obs.reason,
        "meta": obs.meta,
        "data": None,
    }
    d = obs.data
    if isinstance(d, VisualData):
        for key, frame in (("side", d.side), ("top", d.top)):
            arrays[f"{key}_rgb"], arrays[f"{key}_depth"] = frame.rgb, frame.depth
            arrays[f"{key}_pose"] = frame.camera.world_from_camera
        header["data"] = {
            "type": "visual",
            "cameras": {"side": _camera_json(d.side.camera), "top": _camera_json(d.top.camera)},
            "stamps": {"side": d.side.stamp, "top": d.top.stamp},
            "reference_marker": asdict(d.reference_marker),
            "cavity_marker": asdict(d.cavity_marker),
        }
    elif isinstance(d, RigidityData):
        tr = d.trace
        arrays.update(t=tr.t, position=tr.position, effort=tr.effort, tool_z=tr.tool_z)
        header["data"] = {"type": "rigidity", "names": list(tr.names), "effort_limit": d.effort_limit}
    elif isinstance(d, RoughnessData):
        arrays["ramp_angle"] = d.ramp_angle
        if d.frames:
            arrays["rgb"] = np.stack([f.rgb for f in d.frames])
            arrays["depth"] = np.stack([f.depth for f in d.frames])
            arrays["poses"] = np.stack([f.camera.world_from_camera for f in d.frames])
            arrays["stamps"] = np.array([f.stamp for f in d.frames])
        header["data"] = {
            "type": "roughness",
            "camera": _camera_json(d.frames[0].camera) if d.frames else None,
            "marker": asdict(d.marker),
            "rate": d.rate,
        }
    elif isinstance(d, WeightData):
        arrays["readings"] = d.readings
        header["data"] = {"type": "weight", "resolution": d.resolution}
    elif d is not None:
        raise RocsError(f"cannot save experiment data of type {type(d).__name__}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8), **arrays)
    tmp.replace(path)


def load_observation(path: Path) -> Observation:
    """Read an observation written by :func:`save_observation`.

    Raises:
        RocsError: when the file is missing, not an npz, or not a RoCS raw observation.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise RocsError(f"{path}: raw observation not found") from None
    except (ValueError, OSError) as exc:
        raise RocsError(f"{path}: not a raw observation file ({exc})") from None
    try:
        header = json.loads(arrays.pop("header").tobytes().decode())
    except (KeyError, ValueError) as exc:
        raise RocsError(f"{path}: raw observation without a readable header ({exc})") from None
    if header.get("format") != FORMAT:
        raise RocsError(f"{path}: format {header.get('format')!r}, expected {FORMAT!r}")
    dh = header["data"]
    data = None
    if dh is None:
        pass
    elif dh["type"] == "visual":
        frames = {
            key: RGBDFrame(_camera(dh["cameras"][key], arrays[f"{key}_pose"]), arrays[f"{key}_rgb"], arrays[f"{key}_depth"], dh["stamps"][key])
            for key in ("side", "top")
        }
        data = VisualData(frames["side"], frames["top"], MarkerSpec(**dh["reference_marker"]), MarkerSpec(**dh["cavity_marker"]))
    elif dh["type"] == "rigidity":
        trace = JointTrace(tuple(dh["names"]), arrays["t"], arrays["position"], arrays["effort"], arrays["tool_z"])
        data = RigidityData(trace, dh["effort_limit"])
    elif dh["type"] == "roughness":
        frames = []
        if "rgb" in arrays:
            frames = [
                RGBDFrame(_camera(dh["camera"], pose), rgb, depth, float(stamp))
                for rgb, depth, pose, stamp in zip(arrays["rgb"], arrays["depth"], arrays["poses"], arrays["stamps"])
            ]
        data = RoughnessData(arrays["ramp_angle"], frames, MarkerSpec(**dh["marker"]), dh["rate"])
    elif dh["type"] == "weight":
        data = WeightData(arrays["readings"], dh["resolution"])
    else:
        raise RocsError(f"{path}: unknown experiment data type {dh['type']!r}")
    return Observation(
        instance=header["instance"],
        class_name=header["class_name"],
        repetition=header["repetition"],
        experiment=header["experiment"],
        backend=header["backend"],
        seed=header["seed"],
        data=data,
        status=header["status"],
        reason=header["reason"],
        meta=header["meta"],
    )
