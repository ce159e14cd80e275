"""Household objects as PyBullet multi-bodies, built from catalog entries.

Every object is two rigid parts: the *body* (what rests on the table, the ramp and the
scale, and what the cameras see) and a thin *cap* on its top (box top, vessel rim, ball
crown; a tray's floor, which is what a plate narrower than the tray meets) that only the
press plate touches. The cap is one box, so its contact with the plate is one manifold of
four points, each a compliant spring-damper (Bullet's contact stiffness, an implicit
penalty spring) of a quarter of the stiffness: the plate sinks into the object by F / k
for a press force F, so deformation follows from the force.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from acquisition.twin.catalog import ClassSpec, InstanceSpec

# Collision groups: the world (table, ramp, scale) meets object bodies; the plate meets caps only.
GROUP_WORLD, GROUP_BODY, GROUP_PLATE, GROUP_CAP = 1, 2, 4, 8
WALL_SEGMENTS = 12  # PyBullet takes at most 16 visual shapes per link: floor + 12 walls + 3 handle bars
CAP_HALF_THICKNESS = 0.05  # m: thicker than any press goes deep, so the contact normal stays vertical
CAP_CONTACT_POINTS = 4  # a box-on-box manifold: the stiffness is shared by its points
CAP_PROUD = 0.0005  # m the cap stands above the body, so that the plate meets it first
# m a visual cylinder's rendered caps stand beyond its nominal length, at each end (PyBullet
# builds its mesh from the convex hull of a shape with a collision margin; measured 0.91-0.92
# mm for radii 2-10 cm and lengths 4-50 mm, checked by tests/twin)
RENDERED_CYLINDER_GROWTH = 0.00092


@dataclass(frozen=True)
class ObjectModel:
    """A built object.

    Attributes:
        body: PyBullet body id.
        cap_link: link index of the cap.
        spec: the catalog entry.
        shape: the class's shape.
        marker_height: where the cavity marker lies: the inner floor of a vessel, the top of
            a closed object, metres above the footprint.
        cavity_depth: rendered top minus inner floor for vessels, 0 for closed objects, metres.
        extent: (length, width, height) of the rendered body in the object frame, metres
            (see :func:`rendered_extent`).
        capacity: the cavity's volume below the rim, m³ (see :func:`capacity`).
        top_area: the outline area of the top band seen from above, m² (see :func:`top_area`).
    """

    body: int
    cap_link: int
    spec: InstanceSpec
    shape: str
    marker_height: float
    cavity_depth: float
    extent: tuple[float, float, float]
    capacity: float = 0.0
    top_area: float = 0.0


def _quat_zy(yaw: float, tilt: float) -> tuple[float, float, float, float]:
    """Quaternion of a rotation about y by ``tilt`` followed by one about z by ``yaw``."""
    cz, sz = math.cos(yaw / 2), math.sin(yaw / 2)
    cy, sy = math.cos(tilt / 2), math.sin(tilt / 2)
    # q = qz * qy, (x, y, z, w)
    return (-sz * sy, cz * sy, sz * cy, cz * cy)


def _parts(shape: str, s: InstanceSpec) -> tuple[list[dict], list[dict], tuple[float, float, float]]:
    """Body parts, cap parts and the body's centre of mass, in the object frame."""
    l, w, h = s.size
    body: list[dict] = []
    cap: list[dict] = []
    ident = (0.0, 0.0, 0.0, 1.0)
    z_cap = h - CAP_HALF_THICKNESS + CAP_PROUD
    if shape == "box":
        body.append({"type": "box", "half": (l / 2, w / 2, h / 2), "pos": (0, 0, h / 2), "orn": ident})
        cap.append({"type": "box", "half": (l / 2 * 0.98, w / 2 * 0.98, CAP_HALF_THICKNESS), "pos": (0, 0, z_cap), "orn": ident})
        com = (0.0, 0.0, h / 2)
    elif shape == "ball":
        r = h / 2
        body.append({"type": "sphere", "radius": r, "pos": (0, 0, r), "orn": ident})
        cap.append({"type": "box", "half": (0.8 * r, 0.8 * r, CAP_HALF_THICKNESS), "pos": (0, 0, z_cap), "orn": ident})
        com = (0.0, 0.0, r)
    elif shape == "round_vessel":
        rt = l / 2
        rb = s.bottom_ratio * rt
        t = s.wall
        tilt = math.atan2(rt - rb, h)
        r_mid = (rt + rb) / 2 - t / 2
        seg = 2 * math.pi * r_mid / WALL_SEGMENTS * 1.08
        # Walls start above the table by their tilted thickness and 3 mm more: the vessel
        # stands on its floor, never on a wall edge (edges dig into the ramp and stick).
        lift = 0.003 + t / 2 * math.sin(tilt)
        # ... and end so that their tilted top edges are at the rim's height h, where the
        # plate meets the cap: a plate's walls lean by 60 degrees and would stand 1.7 mm
        # above it, taller than the object the press measures.
        crown = h - t / 2 * math.sin(tilt)
        half_len = (crown - lift) / (2 * math.cos(tilt))
        r_floor = rb + (rt - rb) * s.floor / h - t / 2
        # TinyRenderer draws a cylinder's caps RENDERED_CYLINDER_GROWTH beyond its length: the
        # drawn floor is shortened by that much so that its top is the floor the cavity
        # marker lies on and the collision floor's top.
        body.append(
            {"type": "cylinder", "radius": r_floor, "length": s.floor - 2 * RENDERED_CYLINDER_GROWTH, "pos": (0, 0, s.floor / 2), "orn": ident, "only": "visual"}
        )
        # Bullet's cylinder-on-box contacts hold on far past the friction angle; the floor
        # collides as an octagon of two boxes instead.
        half = r_floor / math.sqrt(2)
        for yaw in (0.0, math.pi / 4):
            body.append({"type": "box", "half": (half, half, s.floor / 2), "pos": (0, 0, s.floor / 2), "orn": _quat_zy(yaw, 0.0), "only": "collision"})
        for i in range(WALL_SEGMENTS):
            a = 2 * math.pi * i / WALL_SEGMENTS
            body.append(
                {
                    "type": "box",
                    "half": (t / 2, seg / 2, half_len),
                    "pos": (r_mid * math.cos(a), r_mid * math.sin(a), (lift + crown) / 2),
                    "orn": _quat_zy(a, tilt),
                }
            )
        # A plate wider than the rim rests on the rim as on a lid: one slab stands for it.
        cap.append({"type": "box", "half": (rt * 0.7, rt * 0.7, CAP_HALF_THICKNESS), "pos": (0, 0, z_cap), "orn": ident})
        reach = w - l  # how far the handle stands out of the rim
        if s.handle and reach > 0.006:
            bar = 0.004  # half thickness of the handle's bars
            y0 = rt - t
            y_out = rt + reach - bar
            for zc in (0.78 * h, 0.28 * h):
                body.append({"type": "box", "half": (bar, (y_out - y0) / 2 + bar, bar), "pos": (0, (y0 + y_out) / 2, zc), "orn": ident})
            body.append({"type": "box", "half": (bar, bar, 0.25 * h + bar), "pos": (0, y_out, 0.53 * h), "orn": ident})
        com = (0.0, 0.0, 0.35 * h)
    elif shape == "rect_vessel":
        t = s.wall
        body.append({"type": "box", "half": (l / 2, w / 2, s.floor / 2), "pos": (0, 0, s.floor / 2), "orn": ident})
        for sx in (-1, 1):
            body.append({"type": "box", "half": (t / 2, w / 2, h / 2), "pos": (sx * (l / 2 - t / 2), 0, h / 2), "orn": ident})
        for sy in (-1, 1):
            body.append({"type": "box", "half": (l / 2 - t, t / 2, h / 2), "pos": (0, sy * (w / 2 - t / 2), h / 2), "orn": ident})
        # The tray's rim lies outside the plate: the plate goes in and presses the floor.
        z_floor = s.floor - CAP_HALF_THICKNESS + CAP_PROUD
        cap.append({"type": "box", "half": (l / 2 - t, w / 2 - t, CAP_HALF_THICKNESS), "pos": (0, 0, z_floor), "orn": ident})
        com = (0.0, 0.0, 0.3 * s.floor + 0.2 * h)
    else:  # the catalog validator admits no other shape
        raise ValueError(shape)
    return body, cap, com


def _shape_arrays(p, parts: list[dict], com: tuple[float, float, float], visual: bool, rgba=None):
    types, half, radii, lengths, pos, orn = [], [], [], [], [], []
    for part in parts:
        if part.get("only", "visual" if visual else "collision") != ("visual" if visual else "collision"):
            continue
        kind = {"box": p.GEOM_BOX, "sphere": p.GEOM_SPHERE, "cylinder": p.GEOM_CYLINDER}[part["type"]]
        types.append(kind)
        half.append(list(part.get("half", (0.0, 0.0, 0.0))))
        radii.append(part.get("radius", 0.0))
        lengths.append(part.get("length", 0.0))
        pos.append([part["pos"][i] - com[i] for i in range(3)])
        orn.append(list(part["orn"]))
    if visual:
        return p.createVisualShapeArray(
            shapeTypes=types, halfExtents=half, radii=radii, lengths=lengths,
            rgbaColors=[list(rgba)] * len(types), visualFramePositions=pos, visualFrameOrientations=orn,
        )
    return p.createCollisionShapeArray(
        shapeTypes=types, halfExtents=half, radii=radii, lengths=lengths,
        collisionFramePositions=pos, collisionFrameOrientations=orn,
    )


def build_object(p, cls: ClassSpec, spec: InstanceSpec, *, pad_stiffness: float, damping_time: float, like: ObjectModel | None = None) -> ObjectModel:
    """Create the object in the client ``p`` (a ``BulletClient``), parked out of the way.

    Args:
        p: the PyBullet client.
        cls: the object's class (shape, colour).
        spec: the instance.
        pad_stiffness: stiffness of the press plate's facing, N/m; it acts in series with
            the object's own stiffness at the cap contact.
        damping_time: contact damping divided by contact stiffness, seconds.
        like: the model of the same object built in another client: its body is built
            alike and its ground-truth geometry reused (the top area's outline is most of
            the cost of a model).
    """
    body_parts, cap_parts, com = _parts(cls.shape, spec)
    col = _shape_arrays(p, body_parts, com, visual=False)
    vis = _shape_arrays(p, body_parts, com, visual=True, rgba=(*cls.color, 1.0))
    cap_col = _shape_arrays(p, cap_parts, (0.0, 0.0, 0.0), visual=False)
    cap_mass = min(0.001, 0.05 * spec.mass)
    body = p.createMultiBody(
        baseMass=spec.mass - cap_mass,
        baseCollisionShapeIndex=col,
        baseVisualShapeIndex=vis,
        basePosition=[0, 0, -5],
        linkMasses=[cap_mass],
        linkCollisionShapeIndices=[cap_col],
        # A link without a visual shape is drawn with its collision shape; the cap is
        # invisible (a point inside the body) because it stands for a compliant top.
        linkVisualShapeIndices=[p.createVisualShape(p.GEOM_SPHERE, radius=1e-4, visualFramePosition=[0, 0, -spec.size[2] / 2])],
        linkPositions=[[-com[0], -com[1], -com[2]]],
        linkOrientations=[[0, 0, 0, 1]],
        linkInertialFramePositions=[[0, 0, spec.size[2] - CAP_HALF_THICKNESS]],
        linkInertialFrameOrientations=[[0, 0, 0, 1]],
        linkParentIndices=[0],
        linkJointTypes=[p.JOINT_FIXED],
        linkJointAxis=[[0, 0, 1]],
    )
    p.setCollisionFilterGroupMask(body, -1, GROUP_BODY, GROUP_WORLD)
    p.setCollisionFilterGroupMask(body, 0, GROUP_CAP, GROUP_PLATE)
    p.changeDynamics(body, -1, lateralFriction=spec.friction, rollingFriction=spec.rolling_friction, spinningFriction=0.0, restitution=0.0)
    k = cap_contact_stiffness(spec.stiffness, pad_stiffness)
    p.changeDynamics(body, 0, lateralFriction=0.5, contactStiffness=k, contactDamping=k * damping_time)
    if like is not None:
        return replace(like, body=body)
    extent = rendered_extent(cls.shape, spec)
    top = extent[2]
    if cls.shape in ("round_vessel", "rect_vessel"):
        marker_height, cavity = spec.floor, top - spec.floor
    else:
        # On the visible top: the cap standing CAP_PROUD above it is not drawn.
        marker_height, cavity = top, 0.0
    return ObjectModel(
        body=body,
        cap_link=0,
        spec=spec,
        shape=cls.shape,
        marker_height=marker_height,
        cavity_depth=cavity,
        extent=extent,
        capacity=capacity(cls.shape, spec),
        top_area=top_area(cls.shape, spec),
    )


def cap_contact_stiffness(stiffness: float, pad_stiffness: float) -> float:
    """Bullet's contact stiffness of each of the cap's contact points, N/m: the object's
    top and the plate's facing in series, shared by the manifold's points."""
    return 1.0 / (1.0 / stiffness + 1.0 / pad_stiffness) / CAP_CONTACT_POINTS


def _rotation(q) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _support(part: dict, d: np.ndarray) -> float:
    """The largest projection of a part's points on the direction ``d`` (object frame)."""
    return _support_function(part)(d)


def _support_function(part: dict) -> Callable[[np.ndarray], float]:
    """:func:`_support` of one part as a function of the direction, the part's arrays
    made once (the top area's outline asks 720 directions of every part; the same
    operations on the same operands, so the same numbers)."""
    pos = np.asarray(part["pos"])
    if part["type"] == "box":
        rotation_t = _rotation(part["orn"]).T
        half = np.asarray(part["half"])
        return lambda d: float(np.dot(pos, d)) + float(np.dot(np.abs(rotation_t @ d), half))
    if part["type"] == "sphere":
        radius = part["radius"]
        return lambda d: float(np.dot(pos, d)) + radius * float(np.linalg.norm(d))
    # cylinders are built upright (identity orientation): axis along z
    radius, reach = part["radius"], part["length"] / 2 + RENDERED_CYLINDER_GROWTH
    return lambda d: float(np.dot(pos, d)) + radius * float(np.hypot(d[0], d[1])) + reach * abs(float(d[2]))


def rendered_extent(shape: str, spec: InstanceSpec, yaw: float = 0.0) -> tuple[float, float, float]:
    """Extent of the body the cameras see, turned by ``yaw`` about z: (along world x, the
    side camera's view; across it, world y; height above the footprint), metres.

    This, not the catalog's nominal size, is what a box fitted to the rendered body finds:
    a round vessel is a polygon of ``WALL_SEGMENTS`` tilted wall boxes, narrower across its
    flats than the nominal diameter (a plate's leaning walls by 5-6 %) and wider across its
    corners."""
    parts = [part for part in _parts(shape, spec)[0] if part.get("only") != "collision"]
    c, s = math.cos(yaw), math.sin(yaw)
    out = []
    # World x and y seen from the object frame (the object is turned by yaw).
    for d in (np.array([c, -s, 0.0]), np.array([s, c, 0.0])):
        out.append(max(_support(part, d) for part in parts) + max(_support(part, -d) for part in parts))
    up = np.array([0.0, 0.0, 1.0])
    out.append(max(_support(part, up) for part in parts))
    return out[0], out[1], out[2]


def com_offset(model: ObjectModel) -> np.ndarray:
    """Position of the body frame (its centre of mass) in the object frame, metres, (3,)."""
    return np.asarray(_parts(model.shape, model.spec)[2])


# The top band whose outline is the top area: the inlier distance of the top-level plane
# (config extraction.ransac_threshold, the paper's 2 cm).
TOP_BAND = 0.02


def top_area(shape: str, spec: InstanceSpec, band: float = TOP_BAND) -> float:
    """True area of the outline of the rendered body's top band seen from above, m².

    The top band is the body within ``band`` of its top; a ball's is the cap of that
    depth, a box's or a tray's its whole top face, a round vessel's the rim's outline
    (its walls flare outward, so nothing below the rim stands further out, except a
    handle when it reaches into the band).
    """
    if shape == "ball":
        r = spec.size[2] / 2
        depth = min(band, 2 * r)
        return math.pi * (2 * r * depth - depth**2)
    if shape in ("box", "rect_vessel"):
        return spec.size[0] * spec.size[1]
    parts = [part for part in _parts(shape, spec)[0] if part.get("only") != "collision"]
    up = np.array([0.0, 0.0, 1.0])
    top = max(_support(part, up) for part in parts)
    in_band = [part for part in parts if _support(part, up) >= top - band]
    return _outline_area(in_band)


def _outline_area(parts: list[dict], directions: int = 720) -> float:
    """Area of the convex outline of parts projected on the table, from their support
    function: the polygon of the support lines' consecutive intersections."""
    angles = np.linspace(0.0, 2 * math.pi, directions, endpoint=False)
    normals = np.column_stack([np.cos(angles), np.sin(angles)])
    supports = [_support_function(part) for part in parts]
    reach = np.array([max(support(np.array([nx, ny, 0.0])) for support in supports) for nx, ny in normals])
    following = np.roll(np.arange(directions), -1)
    # vertex i: n_i . v = p_i and n_{i+1} . v = p_{i+1}
    a, b = normals, normals[following]
    det = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    vx = (reach * b[:, 1] - reach[following] * a[:, 1]) / det
    vy = (a[:, 0] * reach[following] - b[:, 0] * reach) / det
    return float(0.5 * abs(np.sum(vx * np.roll(vy, -1) - np.roll(vx, -1) * vy)))


def capacity(shape: str, spec: InstanceSpec, steps: int = 400) -> float:
    """True volume of the cavity between its floor and its rim, m³ (0 for closed shapes).

    A round vessel's cavity is bounded by its ``WALL_SEGMENTS`` tilted wall boxes: at
    height ``z`` a regular polygon whose apothem is the walls' inner face,
    ``r_mid + (z - z_mid) tan(tilt) - t / (2 cos(tilt))``; the volume is its area
    integrated from the floor's top to the rendered rim (Simpson's rule). A tray's is the
    box inside its walls.
    """
    l, w, h = spec.size
    if shape == "rect_vessel":
        t = spec.wall
        return (l - 2 * t) * (w - 2 * t) * (h - spec.floor)
    if shape != "round_vessel":
        return 0.0
    rt = l / 2
    rb = spec.bottom_ratio * rt
    t = spec.wall
    tilt = math.atan2(rt - rb, h)
    r_mid = (rt + rb) / 2 - t / 2
    lift = 0.003 + t / 2 * math.sin(tilt)
    crown = h - t / 2 * math.sin(tilt)
    z_mid = (lift + crown) / 2
    rim = rendered_extent(shape, spec)[2]
    z = np.linspace(spec.floor, rim, steps + 1)
    apothem = r_mid + (z - z_mid) * math.tan(tilt) - t / (2 * math.cos(tilt))
    area = WALL_SEGMENTS * math.tan(math.pi / WALL_SEGMENTS) * apothem**2
    dz = (rim - spec.floor) / steps
    simpson = area[0] + area[-1] + 4 * area[1:-1:2].sum() + 2 * area[2:-1:2].sum()
    return float(simpson * dz / 3)
