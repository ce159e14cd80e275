"""Identify the twin's catalog from the real RoCS measurements, class by class.

Run ``python -m rocs.calibrate`` to rewrite ``config/catalog/household.yaml``
from ``data/rocs-dataset``, and ``python -m rocs.calibrate --compare RUN_DIR``
to compare a twin run's per-class means with the real ones. Instance ``<class>_<n>`` of the twin is a twin of the real
instance of that name: its parameters come from that instance's median over its ten
repetitions, through the physics of each experiment, never by copying a property value:

* size: the real normalised (length, width, height) times a class scale, the largest
  dimension of such objects in a household, spread over the class's range in the order
  of the instances' masses (of one material, heavier is bigger). Round objects are round:
  a ball's three dimensions are its diameter and a cup's rim is as long as it is wide
  (the real lengths of round objects are short because the side camera sees only their
  front half; the twin's camera will see the same).
* mass: the real weight (kg).
* hollowness: a vessel's inner floor is put where the real cavity marker was,
  floor = h (1 - ho); a tray's at 6 mm below its rim (its real hollowness was sanitised
  to 0, i.e. the floor lies less than 1 cm below the rim); closed objects were measured
  closed and are closed.
* roughness: the static friction coefficient is tan(a) for the real onset angle
  a = ro * pi / 2 less the twin rig's detection lag (see ``ROUGHNESS_LAG``); a ball's
  rolling resistance is r tan(a) instead.
* rigidity: the real deformation ri * h under the force at which a joint of the twin's arm
  reaches the effort limit (times the twin's ``STOP_FORCE_RATIO``), less the compression of
  the plate's facing under that force and the twin rig's contact-detection travel
  (``RIGIDITY_LAG``), gives the object's
  stiffness F / def (at least 0.5 mm of the object's own, at most half its height).
"""

from __future__ import annotations

import argparse
import math
import statistics
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

from rocs.config import AcquisitionConfig
from rocs.core.definitions import PHYSICAL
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
ROUGHNESS_LAG = {"slide": 0.018, "roll": 0.041}  # in units of roughness (pi/2 rad)
RIGIDITY_LAG = 0.0  # m of plate travel
STOP_FORCE_RATIO = 1.16  # the twin's press force at the stop over the Jacobian's estimate
# The most an object's height is compressed under the press. With the soft pad, 0.5 of the
# object plus the pad let the tool travel up to ~0.8 h; with the stiff plate the object's
# own 0.5 h capped 7 of 110 instances (sponges down to 0.48 against their real 0.57).
MAX_STRAIN = 0.75
TRAY_RIM = 0.006  # m from a tray's floor to its rim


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


def _medians(dataset: Path) -> dict[str, dict[str, list[float]]]:
    """``{instance: {property: per-dimension medians}}`` over the repetitions."""
    return {
        inst: {prop: [statistics.median(col) for col in zip(*vectors)] for prop, vectors in props.items()}
        for inst, props in _physical_values(dataset).items()
    }


def press_force_limit(height: float, effort_limit: float) -> float:
    """The vertical plate force at which the twin's first arm joint reaches the effort
    limit, pressing an object of ``height`` metres (from the arm's Jacobian, N)."""
    from acquisition.twin.rig import PRESS_XY, Rig
    from acquisition.twin.sim import Simulator

    global _RIG
    if _RIG is None:
        _RIG = Rig(Simulator(), AcquisitionConfig().twin)
        _RIG.build()
    rig = _RIG
    # The rig's level-plate inverse kinematics on the bare rig; the arm stays where it
    # is solved, the start of the next instance's solve.
    q = rig.ik(np.array([PRESS_XY[0], PRESS_XY[1], height]), reset_iterations=30)
    jac_t, _ = rig.p.calculateJacobian(rig.arm, rig.plate_link, [0, 0, 0], q.tolist(), [0.0] * len(q), [0.0] * len(q))
    jz = np.abs(np.asarray(jac_t)[2])
    return float(effort_limit / jz.max())


_RIG = None


def calibrate(dataset: Path) -> dict:
    """The catalog as a YAML-ready dict."""
    cfg = AcquisitionConfig()
    k_pad = cfg.twin.pad_stiffness
    limit = cfg.experiments.effort_limit
    med = _medians(dataset)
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
            if shape == "ball":
                size = (S, S, S)
            elif cls == "cup":
                h = hn * S
                width = max(wn * S, MIN_RIM + HANDLE_REACH)
                size = (width - HANDLE_REACH, width, h)
            elif cls == "to_go_cup":
                d = max(max(wn, ln) * S, MIN_RIM)
                size = (d, d, hn * S)
            elif cls in ("bowl", "plate"):
                size = (S, S, max(hn * S, 0.015))
            elif cls == "tray":
                size = (max(ln, 0.5) * S, wn * S, max(hn * S, 0.02))
            else:
                size = (ln * S, wn * S, max(hn * S, 0.01))
            l, w, h = size
            entry["size"] = [round(v, 4) for v in size]
            entry["mass"] = round(m["heaviness"][0], 4)
            lag = ROUGHNESS_LAG["roll" if shape == "ball" else "slide"]
            angle = max(m["roughness"][0] - lag, 0.01) * math.pi / 2
            if shape == "ball":
                entry["friction"] = 0.9
                entry["rolling_friction"] = round(h / 2 * math.tan(angle), 5)
            else:
                entry["friction"] = round(min(1.5, max(0.05, math.tan(angle))), 4)
            force = STOP_FORCE_RATIO * press_force_limit(h, limit)
            # A real object compresses to a fraction of its height; larger real values are
            # contact-detection noise of the real arm, not deformation.
            own = min(max(m["rigidity"][0] * h - force / k_pad - RIGIDITY_LAG, 0.0005), MAX_STRAIN * h)
            entry["stiffness"] = round(force / own, 1)
            if shape in ("round_vessel", "rect_vessel"):
                entry["wall"] = WALL[cls]
                if cls == "tray":
                    floor = h - TRAY_RIM
                else:
                    floor = h * (1.0 - m["hollowness"][0])
                entry["floor"] = round(min(max(floor, 0.003), h - 0.004), 4)
            if shape == "round_vessel":
                entry["bottom_ratio"] = BOTTOM_RATIO[cls]
                entry["handle"] = cls == "cup"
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


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", type=Path, default=Path("data/rocs-dataset"))
    parser.add_argument("--out", type=Path, default=Path("config/catalog/household.yaml"))
    parser.add_argument("--compare", type=Path, default=None, metavar="RUN_DIR", help="instead, compare a twin run's class means with the real ones")
    args = parser.parse_args(argv)
    if args.compare is not None:
        print(f"{'class':12s} {'property':22s} {'twin':>8s} {'real':>8s}  n")
        for cls, key, t, r, n in compare(args.compare, args.dataset):
            print(f"{cls:12s} {key:22s} {t:8.3f} {r:8.3f}  {n}")
        return
    catalog = calibrate(args.dataset)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    header = "# Generated by `python -m rocs.calibrate`; edit the calibration, not this file.\n"
    args.out.write_text(header + yaml.safe_dump(catalog, sort_keys=False, default_flow_style=None, width=120))
    print(f"wrote {args.out}: {sum(len(c['instances']) for c in catalog['classes'].values())} instances")


if __name__ == "__main__":
    main()
