"""What makes one repetition differ from the next on the twin, beyond placement and pixel noise.

The real robot's repetitions of one object vary (the paper's Table 2) because the world
and the sensors differ a little every time: the object meets the ramp with another patch
of its bottom, the press meets another spot of its top, the depth camera's error is
spatially correlated and changes from capture to capture, a glossy top throws the
projector's pattern back as glare, the exposure settles differently. Each of these is a
named parameter here; the variation comes from the simulated world and sensors, never
from noise on an extracted value.

The parameters live in ``<catalog stem>_variation.yaml`` beside the catalog
(``config/catalog/household_variation.yaml``), written by ``python -m
acquisition.twin.calibrate`` from the real dataset's per-class variances; the catalog
itself (written by ``python -m rocs.calibrate``) stays the objects' means. Without that
file the twin varies only by placement and pixel noise, as before the file existed, and
every number is what it was.

Every source draws from its own generator, seeded by the experiment's seed, the source
and (per capture) the capture's index within the placement: switching one source off
leaves the others' draws, and the twin's older noise streams, exactly as they were.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import cv2
import numpy as np
from pydantic import Field, model_validator

from rocs.config import _Strict, load_yaml, validate
from rocs.core.errors import RocsError

# Stream ids of the sources' generators (never renumber: they fix the draws).
SOURCE_FRICTION, SOURCE_STIFFNESS, SOURCE_RIPPLE, SOURCE_SURFACE, SOURCE_GLARE, SOURCE_EXPOSURE, SOURCE_MULTIPATH = 1, 2, 3, 4, 5, 6, 7
SOURCE_SIDE_OFFSET = 8


class ClassVariation(_Strict):
    """How much one class's objects vary from one repetition to the next (fitted per class
    by ``python -m acquisition.twin.calibrate`` to the real Table 2 column named)."""

    friction_sigma: float = Field(
        0.0, ge=0, le=1.0,
        description="log-normal spread of the static friction (and a ball's rolling resistance) per placement: the patch of the "
        "bottom that meets the ramp (a sponge's pores, a box's printed and bare patches); fitted to the roughness column",
    )
    stiffness_sigma: float = Field(
        0.0, ge=0, le=1.5,
        description="log-normal spread of the top's contact stiffness per placement: where the press meets the top (a book's "
        "spine or its pages, a tray's floor near or far from its walls); fitted to the rigidity column",
    )
    side_ripple: float = Field(
        0.0, ge=0, le=0.005,
        description="metres: standard deviation of the depth camera's error over the object's surface in the side view, "
        "correlated over side_ripple_cell pixels and redrawn every capture (structured light on glossy print, foam, brushed "
        "metal, a curved rim); fitted to the size_length column",
    )
    side_offset: float = Field(
        0.0, ge=0, le=0.02,
        description="metres: standard deviation of a depth bias common to the whole object in the side view, redrawn every "
        "capture (a structured-light sensor reads dark, glossy or translucent surfaces a few millimetres off, by an amount "
        "that changes with the exposure and the angle the top is seen at); moves the top along the camera's rays, so the "
        "object's height above the table changes with it; fitted to the size_height column",
    )
    multipath_probability: float = Field(
        0.0, ge=0, le=1.0,
        description="chance per top capture that a patch of the top (a glossy or dark spot, a crease) interreflects the "
        "projector's pattern, so that depth there is wrong by a smooth error of multipath_sigma; the top's normals then "
        "disagree and the plane may be rejected; fitted to the flatness column",
    )
    glare_probability: float = Field(
        0.0, ge=0, le=1.0,
        description="chance per top capture that the top's gloss throws the projector's pattern back as glare around the "
        "cavity marker (the specular point lies under the top camera, where the object and its marker are): the pattern is "
        "matched at the wrong disparity there and depth reads glare_depth_error too far on average, so the marker's height is "
        "wrong; fitted to the hollowness column",
    )


class TwinVariation(_Strict):
    """The whole variation file: the sensor's own parameters and the classes'."""

    description: str = ""
    depth_ripple: float = Field(
        0.0005, ge=0, le=0.01,
        description="metres: standard deviation of the depth sensor's low-frequency error over the whole image, redrawn every "
        "capture (PrimeSense sensors' depth error is spatially correlated at the millimetre level at 1 m: Smisek, Jancosek "
        "and Pajdla 2011, Herrera, Kannala and Heikkila 2012); not fitted",
    )
    ripple_cell: int = Field(32, ge=2, le=512, description="pixels between the independent values of the low-frequency error (cubic interpolation between): 5.5 cm at 1 m")
    surface_cell: int = Field(8, ge=2, le=512, description="pixels between the independent values of a class's surface error (1.4 cm at 1 m, below the 2 cm normal neighbourhood)")
    side_ripple_cell: int | None = Field(
        None, ge=2, le=512,
        description="pixels between the independent values of the side view's side_ripple (none: surface_cell). The "
        "extent along the view is the difference of the nearest and the farthest point: a fine error lengthens every "
        "object by its extremes, one correlated over a few centimetres (24 px: 4.5 cm at 1.1 m) moves the ends instead",
    )
    glare_radius: float = Field(0.02, gt=0, le=0.2, description="metres: radius of a glare spot on the top, larger than the 3 cm cavity marker's inner half")
    glare_depth_error: float = Field(
        0.015, ge=0, le=0.1,
        description="metres: scale of the depth error under a glare spot (the magnitude of a normal draw: the wrong match lies "
        "behind the surface); chosen so that a closed top's marker reads below the 1 cm hollowness threshold about half the time",
    )
    multipath_radius: float = Field(0.03, gt=0, le=0.2, description="metres: the smallest radius of a multipath patch on the top")
    multipath_share: float = Field(
        0.4, ge=0, le=1.0,
        description="a multipath patch's radius as a share of the footprint's half diagonal, when that is larger (a reflecting "
        "panel grows with the object: a tray's lacquered floor, a book's glossy cover)",
    )
    multipath_sigma: float = Field(
        0.005, ge=0, le=0.05,
        description="metres: standard deviation of the smooth depth error in a multipath patch (surface_cell apart): its slopes "
        "exceed the 15 degree normal tolerance over part of the patch, its heights stay within the 2 cm top band",
    )
    exposure_sigma: float = Field(
        0.03, ge=0, le=0.5,
        description="log-normal spread of the colour image's brightness per capture (auto exposure settling differently each "
        "time; the markers' contrast changes with it); not fitted",
    )
    edge_fattening: int = Field(
        0, ge=0, le=8,
        description="pixels: foreground fattening of the depth image along its rows (the projector-camera baseline). A "
        "PrimeSense sensor matches its pattern in a correlation window (reported as about 9 x 9 pixels), so a pixel within half a window "
        "of a nearer surface reads that surface's depth (foreground fattening: Scharstein and Szeliski 2002; Khoshelham and "
        "Elberink 2012 on the Kinect). Objects seen by the side camera are wider by two such margins, not longer or "
        "higher: the real robot's round objects are widest across the view for that reason (width 1.00 against height "
        "0.90 for balls). 0: off",
    )
    fattening_cameras: list[Literal["side", "top"]] = Field(
        default_factory=lambda: ["side", "top"],
        description="the table cameras whose depth edge_fattening acts on. The shipped file leaves the top camera out: "
        "there a 3 px ring widens a tray's 6 mm rim step, and the twin's normals (3 cm neighbourhoods) then reject the "
        "trays' top plane (normal agreement 0.98 -> 0.93, below the 0.95 needed) where the real robot accepted it "
        "(real tray flatness 0.91)",
    )
    fattening_disparity: float = Field(
        1.0, gt=0, le=16,
        description="pixels of disparity between a surface and the nearer one beside it above which the nearer one wins "
        "the match (below, the window averages two similar depths)",
    )
    classes: dict[str, ClassVariation] = Field(default_factory=dict)

    def of(self, class_name: str) -> ClassVariation:
        """A class's parameters (none of its own: it varies by the sensor's parameters only)."""
        return self.classes.get(class_name, _NO_CLASS_VARIATION)

    @property
    def side_cell(self) -> int:
        """Pixels between the independent values of the side view's surface error."""
        return self.surface_cell if self.side_ripple_cell is None else self.side_ripple_cell

    @model_validator(mode="after")
    def _cells_fit(self):
        for name, cell in (("surface_cell", self.surface_cell), ("side_ripple_cell", self.side_cell)):
            if cell > self.ripple_cell:
                raise ValueError(f"{name} ({cell} px) must not exceed ripple_cell ({self.ripple_cell} px): the object's surface error is the finer one")
        return self


_NO_CLASS_VARIATION = ClassVariation()


def variation_path(catalog: Path | str) -> Path:
    """Where a catalog's variation file lies: ``<stem>_variation.yaml`` beside it."""
    catalog = Path(catalog)
    return catalog.with_name(f"{catalog.stem}_variation.yaml")


def load_variation(path: Path | str, classes: set[str] | None = None) -> TwinVariation:
    """Load and validate a variation file.

    Args:
        path: the YAML file.
        classes: the catalog's classes; a class the file names that the catalog lacks is
            an error (a typo would otherwise vary nothing, silently).

    Raises:
        RocsError: naming the file and the key.
    """
    path = Path(path)
    variation = validate(TwinVariation, load_yaml(path), path)
    if classes is not None:
        unknown = sorted(set(variation.classes) - set(classes))
        if unknown:
            raise RocsError(f"{path}: key classes.{unknown[0]}: the catalog has no class {unknown[0]!r} (it has {', '.join(sorted(classes))})")
    return variation


def variation_for(catalog: Path | str, classes: set[str]) -> TwinVariation | None:
    """The variation file beside ``catalog``, or None when there is none (the twin then
    varies as it did before variation files existed)."""
    path = variation_path(catalog)
    if not path.exists():
        return None
    return load_variation(path, classes)


def generator(seed: int, source: int, index: int = 0) -> np.random.Generator:
    """The generator of one source's draws for one placement (and capture ``index``)."""
    return np.random.default_rng([int(seed), source, index])


def lognormal_factor(sigma: float, rng: np.random.Generator) -> float:
    """A multiplicative spread with median 1: exp(sigma * N(0, 1))."""
    return float(np.exp(sigma * rng.standard_normal()))


def smooth_field(shape: tuple[int, int], cell: int, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """A spatially correlated random field: independent N(0, sigma^2) values every ``cell``
    pixels, cubic-interpolated in between (cheap: one small draw and one resize).

    Returns:
        Shape ``shape`` (h, w), float64 metres.
    """
    h, w = shape
    grid = rng.standard_normal((h // cell + 3, w // cell + 3)) * sigma
    # The grid's outer values lie half a cell beyond the image: no edge pixel sits on a knot.
    full = cv2.resize(grid, ((grid.shape[1] - 1) * cell, (grid.shape[0] - 1) * cell), interpolation=cv2.INTER_CUBIC)
    off = cell // 2
    return full[off : off + h, off : off + w]


def fatten_foreground(depth: np.ndarray, pixels: int, focal_baseline: float, min_disparity: float) -> np.ndarray:
    """Foreground fattening of a depth image along its rows (see ``edge_fattening``).

    Args:
        depth: depth, shape (h, w), metres, 0 where nothing returns (read as infinitely far).
        pixels: half the correlation window: how far a nearer surface reaches.
        focal_baseline: the camera's focal length (pixels) times its baseline (metres):
            disparity = focal_baseline / depth.
        min_disparity: pixels of disparity by which the nearer surface must be nearer.

    Returns:
        The fattened depth, same shape and dtype.
    """
    if pixels <= 0:
        return depth
    out = depth.copy()
    # Only rows whose disparities span more than min_disparity can change (on the side
    # view: those across the object and the table's far edge). Division and subtraction
    # round monotonically, so a row's largest and smallest disparities are those of its
    # nearest and farthest depths, and no difference within the row exceeds theirs.
    positive = depth > 0
    nearest_depth = np.where(positive, depth, np.inf).min(axis=1)
    with np.errstate(divide="ignore"):
        largest = np.where(np.isfinite(nearest_depth), focal_baseline / nearest_depth, 0.0)
        smallest = np.where(positive.all(axis=1), focal_baseline / depth.max(axis=1), 0.0)
    rows = np.flatnonzero(largest - smallest > min_disparity)
    if len(rows) == 0:
        return out
    part = depth[rows]
    disparity = np.zeros(part.shape, dtype=np.float64)
    np.divide(focal_baseline, part, out=disparity, where=part > 0)
    # The nearest surface within the window is the one with the largest disparity (the
    # window lies along a row: the rows are dilated on their own).
    nearest = cv2.dilate(disparity, np.ones((1, 2 * pixels + 1), np.uint8), borderType=cv2.BORDER_REPLICATE)
    wins = nearest - disparity > min_disparity
    part[wins] = focal_baseline / nearest[wins]
    out[rows] = part
    return out


def disk(shape: tuple[int, int], centre: tuple[float, float], radius: float) -> np.ndarray:
    """Boolean mask (h, w) of the pixels within ``radius`` pixels of ``centre`` (u, v)."""
    mask = np.zeros(shape, dtype=np.uint8)
    cv2.circle(mask, (int(round(centre[0])), int(round(centre[1]))), max(1, int(round(radius))), 1, thickness=-1)
    return mask.astype(bool)
