"""PNG previews of what each camera saw (``rocs acquire --preview``).

What an experiment previews is its spec's (:mod:`rocs.experiments`): for a visual
observation, the side and top RGB images and a false-colour rendering of each depth image
(:func:`visual_images`); for a roughness observation, the ramp camera's first and last
frames (:func:`roughness_images`); the others none.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

from rocs.core.observation import Observation, RoughnessData, VisualData


def _depth_png(depth: np.ndarray) -> np.ndarray:
    valid = depth > 0
    out = np.zeros((*depth.shape, 3), dtype=np.uint8)
    if valid.any():
        lo, hi = np.percentile(depth[valid], [1, 99])
        scaled = np.clip((depth - lo) / max(hi - lo, 1e-6), 0, 1)
        out = cv2.applyColorMap((255 - scaled * 255).astype(np.uint8), cv2.COLORMAP_TURBO)
        out[~valid] = 0
    return out


def rgb_png(frame) -> np.ndarray:
    """A frame's colour image as an OpenCV (BGR) image."""
    return cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR)


def visual_images(d: VisualData) -> dict[str, np.ndarray]:
    """The visual experiment's previews: each camera's colour and depth image."""
    out = {}
    for key, frame in (("side", d.side), ("top", d.top)):
        out[f"{key}_rgb"] = rgb_png(frame)
        out[f"{key}_depth"] = _depth_png(frame.depth)
    return out


def roughness_images(d: RoughnessData) -> dict[str, np.ndarray]:
    """The roughness experiment's previews: the ramp camera's first and last frames."""
    return {"ramp_first": rgb_png(d.frames[0]), "ramp_last": rgb_png(d.frames[-1])} if d.frames else {}


def write_previews(out_dir: Path, obs: Observation, images: Callable[[object], dict[str, np.ndarray]]) -> list[Path]:
    """Write the PNGs ``images(obs.data)`` gives (its experiment's previews, by name, BGR)
    into ``out_dir``; returns the paths written (none for a failed observation)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = f"{obs.instance}_r{obs.repetition}"
    written: list[Path] = []
    for name, bgr in (images(obs.data) if obs.data is not None else {}).items():
        path = out_dir / f"{stem}_{name}.png"
        cv2.imwrite(str(path), bgr)
        written.append(path)
    return written
