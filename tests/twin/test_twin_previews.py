"""PNG previews of a cup, a tray and a ball from both cameras (written to /tmp/rocs-previews)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from acquisition import experiments as ex
from acquisition.preview import visual_images, write_previews
from rocs.config import AcquisitionConfig

OUT = Path("/tmp/rocs-previews")


def test_previews_show_each_object_to_both_cameras(twin):
    params = AcquisitionConfig().experiments
    for instance in ("cup_1", "tray_1", "ball_3"):
        obs = ex.visual(twin, instance, instance.rsplit("_", 1)[0], 1, 1, params)
        paths = write_previews(OUT, obs, visual_images)
        assert {p.name for p in paths} == {f"{instance}_r1_{cam}_{kind}.png" for cam in ("side", "top") for kind in ("rgb", "depth")}
        for cam in ("side", "top"):
            image = cv2.imread(str(OUT / f"{instance}_r1_{cam}_rgb.png"))
            assert image.shape == (twin.cfg.height, twin.cfg.width, 3)
            # The object's colour is in the picture: it is neither all table nor all sky.
            colour = np.array(twin.catalog.classes[instance.rsplit("_", 1)[0]].color[::-1]) * 255
            close = np.linalg.norm(image.astype(float) - colour, axis=-1) < 60
            assert close.sum() > 50, f"{instance} not visible to the {cam} camera"
