"""Raw observations on disk (``rocs acquire --keep-raw``), one compressed ``.npz`` each.

A file holds the observation's arrays and a JSON header with everything else (names,
seed, status, camera models, marker specs), so :func:`load_observation` gives back an
:class:`~rocs.core.observation.Observation` equal to the one saved, and ``rocs extract`` can
run the extractors again without the backend. Each experiment's data go in and out
through its :class:`RawCodec` (the four built-in ones are defined here; an experiment's
spec in :mod:`rocs.experiments` names its codec). Layout: ``<run_dir>/raw/<instance>/
r<repetition>_<experiment>.npz``.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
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


@dataclass(frozen=True)
class RawCodec:
    """How one experiment's data go into a raw file and come back.

    Attributes:
        data_type: the experiment data class.
        encode: ``encode(data) -> (header, arrays)``: JSON-able fields and named arrays.
        decode: ``decode(header, arrays) -> data``, the inverse.
    """

    data_type: type
    encode: Callable[[object], tuple[dict, dict[str, np.ndarray]]]
    decode: Callable[[dict, dict[str, np.ndarray]], object]


def _encode_visual(d: VisualData) -> tuple[dict, dict[str, np.ndarray]]:
    arrays = {}
    for key, frame in (("side", d.side), ("top", d.top)):
        arrays[f"{key}_rgb"], arrays[f"{key}_depth"] = frame.rgb, frame.depth
        arrays[f"{key}_pose"] = frame.camera.world_from_camera
    header = {
        "cameras": {"side": _camera_json(d.side.camera), "top": _camera_json(d.top.camera)},
        "stamps": {"side": d.side.stamp, "top": d.top.stamp},
        "reference_marker": asdict(d.reference_marker),
        "cavity_marker": asdict(d.cavity_marker),
    }
    return header, arrays


def _decode_visual(dh: dict, arrays: dict[str, np.ndarray]) -> VisualData:
    frames = {
        key: RGBDFrame(_camera(dh["cameras"][key], arrays[f"{key}_pose"]), arrays[f"{key}_rgb"], arrays[f"{key}_depth"], dh["stamps"][key])
        for key in ("side", "top")
    }
    return VisualData(frames["side"], frames["top"], MarkerSpec(**dh["reference_marker"]), MarkerSpec(**dh["cavity_marker"]))


def _encode_rigidity(d: RigidityData) -> tuple[dict, dict[str, np.ndarray]]:
    tr = d.trace
    return {"names": list(tr.names), "effort_limit": d.effort_limit}, dict(t=tr.t, position=tr.position, effort=tr.effort, tool_z=tr.tool_z)


def _decode_rigidity(dh: dict, arrays: dict[str, np.ndarray]) -> RigidityData:
    return RigidityData(JointTrace(tuple(dh["names"]), arrays["t"], arrays["position"], arrays["effort"], arrays["tool_z"]), dh["effort_limit"])


def _encode_roughness(d: RoughnessData) -> tuple[dict, dict[str, np.ndarray]]:
    arrays = {"ramp_angle": d.ramp_angle}
    if d.frames:
        arrays["rgb"] = np.stack([f.rgb for f in d.frames])
        arrays["depth"] = np.stack([f.depth for f in d.frames])
        arrays["poses"] = np.stack([f.camera.world_from_camera for f in d.frames])
        arrays["stamps"] = np.array([f.stamp for f in d.frames])
    header = {"camera": _camera_json(d.frames[0].camera) if d.frames else None, "marker": asdict(d.marker), "rate": d.rate}
    return header, arrays


def _decode_roughness(dh: dict, arrays: dict[str, np.ndarray]) -> RoughnessData:
    frames = []
    if "rgb" in arrays:
        frames = [
            RGBDFrame(_camera(dh["camera"], pose), rgb, depth, float(stamp))
            for rgb, depth, pose, stamp in zip(arrays["rgb"], arrays["depth"], arrays["poses"], arrays["stamps"])
        ]
    return RoughnessData(arrays["ramp_angle"], frames, MarkerSpec(**dh["marker"]), dh["rate"])


VISUAL = RawCodec(VisualData, _encode_visual, _decode_visual)
RIGIDITY = RawCodec(RigidityData, _encode_rigidity, _decode_rigidity)
ROUGHNESS = RawCodec(RoughnessData, _encode_roughness, _decode_roughness)
WEIGHT = RawCodec(
    WeightData,
    lambda d: ({"resolution": d.resolution}, {"readings": d.readings}),
    lambda dh, arrays: WeightData(arrays["readings"], dh["resolution"]),
)


def save_observation(path: Path, obs: Observation, codec: RawCodec) -> None:
    """Write ``obs`` to ``path`` (directories are created), atomically, its data with
    ``codec`` (its experiment's, :mod:`rocs.experiments`)."""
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
    if obs.data is not None:
        if not isinstance(obs.data, codec.data_type):
            raise RocsError(f"cannot save experiment data of type {type(obs.data).__name__} as {codec.data_type.__name__}")
        data_header, arrays = codec.encode(obs.data)
        header["data"] = {"type": obs.experiment, **data_header}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8), **arrays)
    tmp.replace(path)


def load_observation(path: Path, codecs: Mapping[str, RawCodec]) -> Observation:
    """Read an observation written by :func:`save_observation`.

    Args:
        path: the raw file.
        codecs: the raw codec of every experiment, by name.

    Raises:
        RocsError: when the file is missing, not an npz, not a RoCS raw observation, or of
            an experiment without a codec.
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
    if dh is not None:
        codec = codecs.get(dh["type"])
        if codec is None:
            raise RocsError(f"{path}: unknown experiment data type {dh['type']!r}")
        data = codec.decode(dh, arrays)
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
