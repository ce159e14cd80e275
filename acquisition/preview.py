"""PNG previews of what each camera saw (``rocs acquire --preview``).

For a visual observation: the side and top RGB images and a false-colour rendering of each
depth image; for a roughness observation: the ramp camera's first and last frames.
"""

from __future__ import annotations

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


def write_previews(out_dir: Path, obs: Observation) -> list[Path]:
    """Write the PNGs of one observation into ``out_dir``; returns the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = f"{obs.instance}_r{obs.repetition}"
    written: list[Path] = []

    def put(name: str, bgr: np.ndarray) -> None:
        path = out_dir / f"{stem}_{name}.png"
        cv2.imwrite(str(path), bgr)
        written.append(path)

    d = obs.data
    if isinstance(d, VisualData):
        for key, frame in (("side", d.side), ("top", d.top)):
            put(f"{key}_rgb", cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))
            put(f"{key}_depth", _depth_png(frame.depth))
    elif isinstance(d, RoughnessData) and d.frames:
        put("ramp_first", cv2.cvtColor(d.frames[0].rgb, cv2.COLOR_RGB2BGR))
        put("ramp_last", cv2.cvtColor(d.frames[-1].rgb, cv2.COLOR_RGB2BGR))
    return written
