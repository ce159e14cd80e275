"""Identify the twin's catalog from the real RoCS measurements, instance by instance.

Run ``python -m rocs.calibrate`` to rewrite ``config/catalog/household.yaml`` from
``data/rocs-dataset``; ``python -m rocs.calibrate --compare RUN_DIR`` compares a twin run's
per-class means with the real ones, and ``--residuals RUN_DIR`` prints, per class, how far
the twin's instance means in a run landed from the values the catalog was identified from
(the numbers the rig corrections below are measured with). Instance ``<class>_<n>`` of the
twin is a twin of the real instance of that name: its parameters come from that instance's
location over its ten repetitions (``--location``: the mean by default, see below), through
the physics of each experiment, never by copying a property value:

* size: the real normalised (length, width, height) times a class scale, the largest
  dimension of such objects in a household, spread over the class's range in the order
  of the instances' masses (of one material, heavier is bigger). Round objects are round:
  a ball's three dimensions are its diameter and a cup's rim is as long as it is wide
  (the real lengths of round objects are short because the side camera sees only their
  front half; the twin's camera will see the same), plus a handle across the view where
  the real proportions show one. A box's, a tray's and a (to-go) cup's width across the
  view is the real one less the width the sensor's foreground fattening adds (the variation
  file's ``edge_fattening``, ``--variation``). A cup's rim holds the 3 cm cavity marker
  (``MIN_RIM``): a cup whose real proportions give a narrower rim at its class's scale is
  scaled up as a whole (a taller mug), so that its normalised size stays the real one;
  widening the rim alone made every cup widest across the view (a width of 1, real
  0.56-1), which turned the width's correlations with flatness, height and hollowness.
* mass: the real weight (kg).
* hollowness: a vessel's inner floor is put where the real cavity marker was,
  floor = h (1 - ho); a tray's at 6 mm below its rim (its real hollowness was sanitised
  to 0, i.e. the floor lies less than 1 cm below the rim). A closed vessel (a cup with a
  lid, real hollowness 0) has its lid 9 mm below the rim, within the 1 cm under which
  hollowness is sanitised, when its real top plane was rejected (real flatness below
  ``REJECTED_FLATNESS``): the step from rim to lid breaks the top plane's normals as the
  real lid did; a lid flush with the rim would make a flat top the real cup did not have.
  Closed boxes were measured closed and are closed.
* roughness: the static friction coefficient is tan(a) for the real onset angle
  a = ro * pi / 2 less the twin rig's detection lag of the class (see ``ROUGHNESS_LAG``);
  a ball's rolling resistance is r tan(a) instead.
* rigidity: the real deformation ri * h under the force at which a joint of the twin's arm
  reaches the effort limit (times the twin's stop-force ratio of the class,
  ``STOP_FORCE_RATIO``), less the compression of the plate's facing under that force,
  gives the object's stiffness F / def (at least 0.5 mm of the object's own, at most
  ``MAX_STRAIN`` of its height).

Why the mean: knowledge generation, the correlations and the fidelity report all work on
per-instance means over repetitions, and the real repetitions have outliers (a metal box
that slid at 0.57 once and at 0.21 nine times; a sponge pressed 1.13 deep of its height).
The twin's repetitions vary about its parameters roughly symmetrically, so parameters
identified from the real median put the twin's instance means at the real medians, up to
0.06 from the real means, and the twin's KB then split the classes differently (roughness:
67 % of class pairs agreed with the real KB; the real data itself aggregated by median
agrees to 67 %). ``--location median`` is for a twin whose noise model reproduces the real
outliers themselves.

Identification steps (each a twin run compared with the real data, the corrections below
measured on it):

1. the physics above with no rig corrections;
2. (14 Dec, first three instances of every class, two repetitions) the twin rig's marker
   detection lag on the ramp and the press's contact travel;
3. (14 Dec, whole catalog, one repetition) the press's stop force over the Jacobian's
   estimate (1.16) and the strain cap;
4. (16 Dec, the full protocol of main at db9f60a, ``--residuals``) per class: the lag and
   the stop-force ratio, and the cap raised so that the softest sponges reach their real
   deformation;
5. (16 Dec, session 5) the press's force estimate taken at the press line's own joint
   angles, the stop-force ratios re-expressed against it;
6. (16 Dec, session 5, the full protocol with the fitted variation, ``--residuals``) per
   class the lag and the stop-force ratio again.
"""

from __future__ import annotations

import argparse
import math
import statistics
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

from acquisition.twin.variation import TwinVariation, load_variation
from rocs.config import AcquisitionConfig, ExtractionConfig
from rocs.core.definitions import PHYSICAL
from rocs.core.errors import RocsError
from rocs.dataset import read_rocs_dir

# Largest dimension of each class, metres (low, high), from common household objects.
SCALE = {
    "ball": (0.065, 0.22),
    "book": (0.18, 0.30),
    "bowl": (0.12, 0.22),
    "cup": (0.10, 0.13),
    "metal_box": (0.10, 0.25),
    "paper_box": (0.10, 0.30),
    "plastic_box": (0.10, 0.25),
    "plate": (0.18, 0.28),
    "sponge": (0.08, 0.14),
    "to_go_cup": (0.09, 0.16),
    "tray": (0.30, 0.45),
}
SHAPE = {
    "ball": "ball", "book": "box", "metal_box": "box", "paper_box": "box", "plastic_box": "box", "sponge": "box",
    "bowl": "round_vessel", "cup": "round_vessel", "plate": "round_vessel", "to_go_cup": "round_vessel", "tray": "rect_vessel",
}
COLOR = {
    "ball": (0.85, 0.25, 0.2), "book": (0.2, 0.35, 0.7), "bowl": (0.95, 0.95, 0.9), "cup": (0.9, 0.85, 0.3),
    "metal_box": (0.7, 0.72, 0.75), "paper_box": (0.75, 0.6, 0.4), "plastic_box": (0.3, 0.7, 0.4), "plate": (0.96, 0.96, 0.96),
    "sponge": (0.95, 0.8, 0.1), "to_go_cup": (0.9, 0.9, 0.85), "tray": (0.35, 0.25, 0.2),
}
WALL = {"bowl": 0.004, "cup": 0.005, "plate": 0.004, "to_go_cup": 0.002, "tray": 0.004}
BOTTOM_RATIO = {"bowl": 0.55, "cup": 0.9, "plate": 0.6, "to_go_cup": 0.78}
HANDLE_REACH = 0.028  # m a cup's handle stands out of its rim
HANDLE_LENGTH_RATIO = 0.8  # below it, a cup's length-to-width ratio shows a handle (see _shows_handle)
MIN_RIM = 0.075  # m: a drinking cup's rim; the 3 cm cavity marker lies flat on its floor
# Second identification step, from `--compare` on a twin run of the first three instances of
# every class, two repetitions each, with the first-step catalog (14 Dec 2026, 17:20 UTC):
# the twin's measured roughness exceeded the real one of the same instances by 0.014-0.024
# (mean 0.018) for sliding objects and by 0.041 for balls, because the marker is seen only
# once the object has moved off it; its rigidity exceeded the real one by about 1.7 mm of
# travel. The real values contain the real rig's lags too, so the object parameters are
# identified from the real values less the twin rig's own lag.
# Third step (14 Dec 18:07 UTC, whole catalog, stiff press plate, 1 repetition): the
# extracted travel equals the true deformation (median difference 0.01 mm), so the twin
# rig has no contact-detection lag; the true deformation exceeded F / k with F from the
# arm's Jacobian at the effort limit by a median 1.7 mm because the plate stops at 1.16
# times that force (0.99-1.28: the stopping joint's effort includes the arm's dynamics and
# the last control step's overshoot). The 1.7 mm of travel seen in the second step was that
# force excess, which scales with the object's compliance rather than adding to it.
# Fourth step (16 Dec 12:22 UTC, the full protocol of main at db9f60a, 110 x 10, catalog from
# medians, `--residuals RUN --location median --strain-cap 0.75`): per class, the twin's
# instance means missed their targets by -0.002 to +0.007 in roughness (a tray slides
# furthest before its marker shows) and by 0.94-1.07 times in rigidity (the stopping joint
# and the arm's dynamics differ with the plate's height and the object's mass: thin heavy
# books stop early, cups late). Each class's lag and stop-force ratio below cancels its
# mean miss (the lag plus the bias; 1.16 times the ratio); rounded to 4 and 3 digits.
# in units of roughness (pi/2 rad): "slide" and "roll" by shape, a class's own where measured
ROUGHNESS_LAG = {
    "slide": 0.018, "roll": 0.041,
    "ball": 0.0427, "book": 0.0183, "bowl": 0.0194, "cup": 0.0146, "metal_box": 0.0284, "paper_box": 0.0205,
    "plastic_box": 0.0212, "plate": 0.0214, "sponge": 0.0051, "to_go_cup": 0.0151, "tray": 0.0248,
}
RIGIDITY_LAG = 0.0  # m of plate travel
# the twin's press force at the stop over the Jacobian's estimate: "default", a class's own where measured.
# Fifth step (16 Dec 2026, session 5): the estimate is now taken at the press line's joint angles
# (see press_force_limit); the ratios measured in the fourth step against the old estimate (1.09-1.24,
# default 1.16) were divided by each class's median of new estimate / old estimate (1.10 ball, 1.19-1.22
# the others): the plate stops at 0.91-1.02 times the force the press's own pose predicts, which was
# what the old step's 1.16 "excess" had been absorbing. Sixth step (same session, the full protocol
# with that catalog and the shipped variation, `--residuals RUN`): per class the lag and the stop-force
# ratio again (the repetition-to-repetition variation had moved the means: metal boxes slid 0.0085
# late on average, sponges 0.011 early, books pressed 8 % deep).
STOP_FORCE_RATIO = {
    "default": 1.0,
    "ball": 0.999, "book": 0.991, "bowl": 0.973, "cup": 1.016, "metal_box": 1.002, "paper_box": 1.012,
    "plastic_box": 0.990, "plate": 0.949, "sponge": 1.024, "to_go_cup": 1.048, "tray": 0.996,
}
# The most an object's height is compressed under the press. With the soft pad, 0.5 of the
# object plus the pad let the tool travel up to ~0.8 h; with the stiff plate the object's
# own 0.5 h capped 7 of 110 instances (sponges down to 0.48 against their real 0.57); 0.75
# still capped the two softest sponges (real means 0.89 and 0.86, twin 0.77).
MAX_STRAIN = 0.95
# A closed vessel whose real top plane was rejected (real flatness below this) has a lid
# LID_DEPTH below its rim: less than the 1 cm under which hollowness is sanitised, deep enough
# that the rim-to-lid step breaks the top plane's normals.
REJECTED_FLATNESS = 0.1
LID_DEPTH = 0.009  # m
CLOSED_LID_DEPTH = 0.004  # m: a closed vessel's lid under its rim when its real top was flat
TRAY_RIM = 0.006  # m from a tray's floor to its rim
# The twin's depth sensor fattens the foreground along its rows (the variation file's
# edge_fattening, pixels, when it acts on the side camera): the side camera sees every object
# wider by that margin on both sides at its distance (about 1.08 m to the visual station). A
# box's (and a tray's, a cup's) width across the view is identified as the real width less
# that widening, so that the twin measures the real width. Round objects stay round: their
# width is their diameter, and the widening is why the real robot measured them widest
# across the view.
SIDE_DISTANCE = 1.08  # m
VARIATION = Path("config/catalog/household_variation.yaml")  # the shipped twin's


def _physical_values(dataset: Path) -> dict[str, dict[str, list[list[float]]]]:
    """``{instance: {property: [one value vector per repetition]}}`` of the physical
    properties, read and checked by :func:`rocs.dataset.read_rocs_dir` (vectors in the
    property's dimension order)."""
    out: dict[str, dict[str, list[list[float]]]] = defaultdict(lambda: defaultdict(list))
    for record in read_rocs_dir(dataset).records:
        for prop, values in _by_property(record.values).items():
            out[record.instance][prop].append(values)
    return out


def _by_property(values: dict) -> dict[str, list[float]]:
    """A record's physical values as ``{property: [value per dimension]}``."""
    return {
        name: [values[(name, dim)][0] for dim in prop.dimensions]
        for name, prop in PHYSICAL.items()
        if all((name, dim) in values for dim in prop.dimensions)
    }


LOCATIONS = {"mean": statistics.fmean, "median": statistics.median}


def _locations(dataset: Path, location: str = "mean") -> dict[str, dict[str, list[float]]]:
    """``{instance: {property: per-dimension location}}`` over the repetitions, the location
    one of :data:`LOCATIONS` (see the module's docstring for why the mean is the default)."""
    if location not in LOCATIONS:
        raise RocsError(f"location {location!r} is not one of {', '.join(LOCATIONS)}")
    reduce = LOCATIONS[location]
    return {
        inst: {prop: [reduce(col) for col in zip(*vectors)] for prop, vectors in props.items()}
        for inst, props in _physical_values(dataset).items()
    }


def _medians(dataset: Path) -> dict[str, dict[str, list[float]]]:
    """``{instance: {property: per-dimension medians}}`` over the repetitions."""
    return _locations(dataset, "median")


def press_force_limit(height: float, effort_limit: float) -> float:
    """The vertical plate force at which the twin's first arm joint reaches the effort
    limit, pressing an object of ``height`` metres (from the arm's Jacobian, N).

    The Jacobian is taken at the joint angles the twin's press holds the plate at that
    height with (its solved press line), so each instance's force depends on its height
    alone. (It was taken at a separate inverse-kinematics solve started from the previous
    instance's solution: a change to one class moved later classes' stiffnesses, the
    balls' by up to 8 %, and that solve's arm pose gave 10-20 % less force than the pose
    the press holds.)
    """
    from acquisition.twin.rig import Rig
    from acquisition.twin.sim import Simulator

    global _RIG
    if _RIG is None:
        _RIG = Rig(Simulator(), AcquisitionConfig().twin)
        _RIG.build()
        _RIG.solve_press_line()
    rig = _RIG
    q = rig.press_joints(height)
    jac_t, _ = rig.p.calculateJacobian(rig.arm, rig.plate_link, [0, 0, 0], q.tolist(), [0.0] * len(q), [0.0] * len(q))
    jz = np.abs(np.asarray(jac_t)[2])
    return float(effort_limit / jz.max())


_RIG = None


def _roughness_lag(cls: str) -> float:
    return ROUGHNESS_LAG.get(cls, ROUGHNESS_LAG["roll" if SHAPE.get(cls) == "ball" else "slide"])


def _stop_force_ratio(cls: str) -> float:
    return STOP_FORCE_RATIO.get(cls, STOP_FORCE_RATIO["default"])


def side_widening(variation: TwinVariation | None, cfg: AcquisitionConfig) -> float:
    """How much wider than true the side camera measures an object, metres: the foreground
    fattening (``edge_fattening`` pixels at each edge, when the side camera has it) at the
    side camera's distance from the objects (``SIDE_DISTANCE``)."""
    fattening = variation.edge_fattening if variation is not None and "side" in variation.fattening_cameras else 0
    focal = (cfg.twin.height / 2) / math.tan(math.radians(cfg.twin.fov_vertical) / 2)
    return 2 * fattening * SIDE_DISTANCE / focal


def _shows_handle(length: float, width: float) -> bool:
    """Whether a real cup's measured proportions show a handle across the view.

    The side camera sees a round rim about as long as it is wide; a handle across the view
    adds to the width alone (real cups 2, 9 and 10: length 0.68-0.76 of the width). Cups
    whose length matches their width (0.84-1.07) showed no handle to the camera.
    """
    return length < HANDLE_LENGTH_RATIO * width


def calibrate(dataset: Path, location: str = "mean", variation: TwinVariation | None = None) -> dict:
    """The catalog as a YAML-ready dict, identified from each real instance's ``location``
    (``mean`` or ``median``) over its repetitions, for a twin that varies by ``variation``
    (None: a twin without a variation file)."""
    cfg = AcquisitionConfig()
    k_pad = cfg.twin.pad_stiffness
    limit = cfg.experiments.effort_limit
    cfg_extraction = ExtractionConfig()
    med = _locations(dataset, location)
    widening = side_widening(variation, cfg)
    by_class: dict[str, list[str]] = defaultdict(list)
    for inst in med:
        by_class[inst.rsplit("_", 1)[0]].append(inst)
    classes = {}
    for cls in sorted(by_class):
        members = sorted(by_class[cls], key=lambda n: int(n.rsplit("_", 1)[1]))
        lo, hi = SCALE[cls]
        by_mass = sorted(members, key=lambda n: (med[n]["heaviness"][0], n))
        instances = []
        for inst in members:
            m = med[inst]
            rank = by_mass.index(inst) / max(1, len(members) - 1)
            S = lo + (hi - lo) * rank
            ln, wn, hn = m["size"]
            top = max(ln, wn, hn)
            ln, wn, hn = ln / top, wn / top, hn / top
            shape = SHAPE[cls]
            entry: dict = {"name": inst}
            handle = cls == "cup" and _shows_handle(ln, wn)
            if shape == "ball":
                size = (S, S, S)
            elif handle:
                S = max(S, (MIN_RIM + HANDLE_REACH + widening) / wn)
                width = wn * S - widening
                size = (width - HANDLE_REACH, width, hn * S)
            elif cls in ("cup", "to_go_cup"):
                S = max(S, (MIN_RIM + widening) / max(wn, ln))
                d = max(wn, ln) * S - widening
                size = (d, d, hn * S)
            elif cls in ("bowl", "plate"):
                size = (S, S, max(hn * S, 0.015))
            elif cls == "tray":
                size = (max(ln, 0.5) * S, wn * S - widening, max(hn * S, 0.02))
            else:
                size = (ln * S, wn * S - widening, max(hn * S, 0.01))
            l, w, h = size
            entry["size"] = [round(v, 4) for v in size]
            entry["mass"] = round(m["heaviness"][0], 4)
            lag = _roughness_lag(cls)
            angle = max(m["roughness"][0] - lag, 0.01) * math.pi / 2
            if shape == "ball":
                entry["friction"] = 0.9
                entry["rolling_friction"] = round(h / 2 * math.tan(angle), 5)
            else:
                entry["friction"] = round(min(1.5, max(0.05, math.tan(angle))), 4)
            force = _stop_force_ratio(cls) * press_force_limit(h, limit)
            # A real object compresses to a fraction of its height; larger real values are
            # contact-detection noise of the real arm, not deformation.
            own = min(max(m["rigidity"][0] * h - force / k_pad - RIGIDITY_LAG, 0.0005), MAX_STRAIN * h)
            entry["stiffness"] = round(force / own, 1)
            if shape in ("round_vessel", "rect_vessel"):
                entry["wall"] = WALL[cls]
                closed = m["hollowness"][0] * h < cfg_extraction.hollowness_min_depth
                if cls == "tray":
                    floor = h - TRAY_RIM
                elif closed and m["flatness"][0] < REJECTED_FLATNESS:
                    floor = h - LID_DEPTH
                else:
                    floor = min(h * (1.0 - m["hollowness"][0]), h - CLOSED_LID_DEPTH)
                entry["floor"] = round(max(floor, 0.003), 4)
            if shape == "round_vessel":
                entry["bottom_ratio"] = BOTTOM_RATIO[cls]
                entry["handle"] = handle
            instances.append(entry)
        classes[cls] = {"shape": SHAPE[cls], "color": list(COLOR[cls]), "instances": instances}
    return {
        "description": "Twin of the 110 RoCS objects, identified from data/rocs-dataset by rocs/calibrate.py "
        f"(pad stiffness {k_pad} N/m, effort limit {limit} N m).",
        "classes": classes,
    }


def compare(run_dir: Path, dataset: Path) -> list[tuple[str, str, float, float, int]]:
    """Per class and property dimension: the twin's mean extracted value in ``run_dir``'s
    store against the real mean, ``(class, property.dimension, twin, real, n_twin)``; the
    check that closes the identification loop (values, not parameters, are compared)."""
    from rocs.store import Store

    with Store(run_dir) as store:
        acquired = set(store.instances())
    real: dict[tuple[str, str], list[float]] = defaultdict(list)
    for record in read_rocs_dir(dataset).records:
        if record.instance not in acquired:
            continue  # the same instances on both sides
        for prop, values in _by_property(record.values).items():
            for dim, value in zip(PHYSICAL[prop].dimensions, values):
                real[(record.class_name, f"{prop}.{dim}")].append(value)
    twin: dict[tuple[str, str], list[float]] = defaultdict(list)
    with Store(run_dir) as store:
        for m in store.measurements():
            twin[(m.class_name, f"{m.property}.{m.dimension}")].append(m.value)
    return [
        (cls, key, statistics.mean(values), statistics.mean(real[(cls, key)]), len(values))
        for (cls, key), values in sorted(twin.items())
        if (cls, key) in real
    ]


def residuals(run_dir: Path, dataset: Path, location: str = "mean", strain_cap: float | None = None) -> dict[str, dict[str, float]]:
    """How far a twin run's instance means landed from the targets its catalog was
    identified from, per class: the measurement the rig corrections are taken from.

    Args:
        run_dir: a twin run made with a catalog from :func:`calibrate`.
        dataset: the real dataset the catalog was identified from.
        location: the location that catalog used (``mean`` or ``median``).
        strain_cap: the ``MAX_STRAIN`` that catalog used (default: this module's); the
            instances whose target rigidity reached it are left out of the ratio, the cap
            and not the rig having set their deformation.

    Returns:
        ``{class: {"n": instances, "roughness_bias": mean of twin - target (roughness
        units), "rigidity_ratio": mean of twin / target, "roughness_lag": the lag that
        would cancel the bias, "stop_force_ratio": the ratio that would cancel the ratio}}``.
    """
    from rocs.evaluation.samples import physical_samples
    from rocs.store import Store

    cap = MAX_STRAIN if strain_cap is None else strain_cap
    target = _locations(dataset, location)
    with Store(run_dir) as store:
        samples = physical_samples(store)
    bias: dict[str, list[float]] = defaultdict(list)
    ratio: dict[str, list[float]] = defaultdict(list)
    for inst, cls in samples.classes.items():
        if inst not in target:
            continue
        values = samples.values[inst]
        if values.get("roughness"):
            bias[cls].append(statistics.fmean(values["roughness"]) - target[inst]["roughness"][0])
        ri = target[inst]["rigidity"][0]
        if values.get("rigidity") and 0 < ri < cap:
            ratio[cls].append(statistics.fmean(values["rigidity"]) / ri)
    out = {}
    for cls in sorted(set(bias) | set(ratio)):
        b = statistics.fmean(bias[cls]) if bias[cls] else 0.0
        r = statistics.fmean(ratio[cls]) if ratio[cls] else 1.0
        out[cls] = {"n": len(bias[cls]), "roughness_bias": b, "rigidity_ratio": r,
                    "roughness_lag": _roughness_lag(cls) + b, "stop_force_ratio": _stop_force_ratio(cls) * r}
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", type=Path, default=Path("data/rocs-dataset"))
    parser.add_argument("--out", type=Path, default=Path("config/catalog/household.yaml"))
    parser.add_argument("--compare", type=Path, default=None, metavar="RUN_DIR", help="instead, compare a twin run's class means with the real ones")
    parser.add_argument("--residuals", type=Path, default=None, metavar="RUN_DIR",
                        help="instead, print per class how far a twin run landed from its catalog's targets and the rig corrections that would cancel it")
    parser.add_argument("--location", choices=sorted(LOCATIONS), default="mean", help="the real instances' location over repetitions the parameters come from")
    parser.add_argument("--strain-cap", type=float, default=None, help="--residuals: the MAX_STRAIN of the run's catalog (default: the current one)")
    parser.add_argument("--variation", type=Path, default=VARIATION,
                        help="the twin's variation file the catalog is identified for (its edge_fattening narrows the boxes); a missing file: no variation")
    args = parser.parse_args(argv)
    if args.residuals is not None:
        print(f"{'class':12s} {'n':>3s} {'ro bias':>8s} {'ri ratio':>8s} {'-> lag':>7s} {'-> stop force':>13s}")
        for cls, r in residuals(args.residuals, args.dataset, args.location, args.strain_cap).items():
            print(f"{cls:12s} {r['n']:3d} {r['roughness_bias']:+8.4f} {r['rigidity_ratio']:8.3f} {r['roughness_lag']:7.4f} {r['stop_force_ratio']:13.3f}")
        return
    if args.compare is not None:
        print(f"{'class':12s} {'property':22s} {'twin':>8s} {'real':>8s}  n")
        for cls, key, t, r, n in compare(args.compare, args.dataset):
            print(f"{cls:12s} {key:22s} {t:8.3f} {r:8.3f}  {n}")
        return
    catalog = calibrate(args.dataset, args.location, load_variation(args.variation) if args.variation.exists() else None)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    header = "# Generated by `python -m rocs.calibrate`; edit the calibration, not this file.\n"
    args.out.write_text(header + yaml.safe_dump(catalog, sort_keys=False, default_flow_style=None, width=120))
    print(f"wrote {args.out}: {sum(len(c['instances']) for c in catalog['classes'].values())} instances")


if __name__ == "__main__":
    main()
