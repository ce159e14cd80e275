"""How each experiment's data go into a bag and come back (:mod:`acquisition.ros.bag`).

A :class:`BagCodec` says which mapped topics a bag of its experiment holds, what its
session message adds, which messages its data make and how they are read back. The four
built-in codecs are defined here; an experiment's spec (:mod:`rocs.experiments`) names its
codec, and :mod:`acquisition.ros.bag` does the rest (files, the session message, camera
frames, errors) the same way for every experiment.

No ``rosbags`` import here: messages are built by the :class:`~acquisition.ros.messages.Builder`
the bag writer hands in.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from acquisition.ros import messages as m
from acquisition.ros.config import CLOUD, Topic, TopicMap
from rocs.config import ExperimentConfig
from rocs.core.errors import RocsError
from rocs.core.observation import JointTrace, MarkerSpec, RGBDFrame, RigidityData, RoughnessData, VisualData, WeightData

Message = tuple[Topic, int, object]  # (topic, time ns, message)


def camera_topics(topics: TopicMap, *cameras: str) -> dict[str, Topic]:
    """The four topics of each named camera, by role (``side.rgb``, ``side.depth``, ...)."""
    out: dict[str, Topic] = {}
    for cam in cameras:
        c = topics.cameras[cam]
        out.update({f"{cam}.rgb": c.rgb, f"{cam}.depth": c.depth, f"{cam}.camera_info": c.camera_info, f"{cam}.pose": c.pose})
    return out


@dataclass
class BagWriting:
    """What a codec writes with: the topic map, the message builder and the scale's
    reading times (seconds since placement, when the recorder took them)."""

    topics: TopicMap
    b: m.Builder
    scale_times: list[float] | None = None

    def frame(self, cam: str, f: RGBDFrame) -> list[Message]:
        """The pose, camera info, colour and depth messages of one camera frame."""
        c = self.topics.cameras[cam]
        ns = m.ORIGIN_NS + m.seconds_to_ns(f.stamp)
        optical = f"{cam}_optical"
        depth = m.depth_cloud(self.b, f, ns, optical) if c.depth.type == CLOUD else m.depth_image(self.b, f.depth, ns, optical)
        return [
            (c.pose, ns, m.pose(self.b, f.camera.world_from_camera, ns, c.pose.type)),
            (c.camera_info, ns, m.camera_info(self.b, f.camera, ns, optical)),
            (c.rgb, ns, m.rgb_image(self.b, f.rgb, ns, optical)),
            (c.depth, ns, depth),
        ]


def _by_stamp(items: list, stamp: int):
    """The latest (time, msg) at or before ``stamp``, else the earliest."""
    best = None
    for t, msg in items:
        if t <= stamp:
            best = (t, msg)
        else:
            break
    return best if best is not None else (items[0] if items else None)


@dataclass
class BagReading:
    """What a codec reads from: one bag's messages by topic, its session message, the
    experiment parameters (for what an older bag does not say) and the time origin.

    Attributes:
        by_topic: ``{topic: [(bag time ns, message), ...]}`` in bag order.
        origin: bag time of the placement, ns (the session message's, else the first).
    """

    path: Path
    topics: TopicMap
    by_topic: dict[str, list]
    session: dict
    params: ExperimentConfig
    origin: int

    @property
    def markers(self) -> dict[str, MarkerSpec]:
        return self.topics.marker_specs()

    @property
    def where(self) -> str:
        return str(self.path)

    def need(self, role: str, topic: Topic) -> list:
        """The messages on ``topic``, at least one."""
        items = self.by_topic.get(topic.topic, [])
        if not items:
            raise RocsError(f"{self.path}: no {role} message on {topic.topic} ({topic.type}); the experiment needs at least one")
        return items

    def frame(self, cam: str, depth_item) -> RGBDFrame:
        """The frame of ``cam`` whose depth message is ``depth_item``, with the colour
        image nearest in stamp and the latest calibration and pose at its time."""
        c = self.topics.cameras[cam]
        depth_t, depth_msg = depth_item
        stamp = m.stamp_ns(depth_msg.header.stamp)
        rgbs = self.need(f"{cam}.rgb", c.rgb)
        rgb_t, rgb_msg = min(rgbs, key=lambda item: abs(m.stamp_ns(item[1].header.stamp) - stamp))
        _, info = _by_stamp(self.need(f"{cam}.camera_info", c.camera_info), depth_t)
        _, pose = _by_stamp(self.need(f"{cam}.pose", c.pose), depth_t)
        return m.decode_frame(cam, rgb_msg, depth_msg, c.depth.type, info, pose, (stamp - self.origin) / 1e9, f"{self.where} {cam}")


@dataclass(frozen=True)
class BagCodec:
    """One experiment's bag layout.

    Attributes:
        data_type: the experiment data class.
        topics: ``topics(topic_map)``: the mapped topics a bag of it must hold, by role.
        session: ``session(data)``: what its session message adds (the parameters a
            reader would otherwise have to be told).
        write: ``write(data, writing)``: its messages, any order (the writer sorts them).
        read: ``read(reading)``: its data back from a bag's messages.
    """

    data_type: type
    topics: Callable[[TopicMap], dict[str, Topic]]
    session: Callable[[object], dict]
    write: Callable[[object, BagWriting], list[Message]]
    read: Callable[[BagReading], object]


# -- visual -----------------------------------------------------------------------------------


def _read_visual(r: BagReading) -> VisualData:
    side = r.frame("side", r.need("side.depth", r.topics.cameras["side"].depth)[-1])
    top = r.frame("top", r.need("top.depth", r.topics.cameras["top"].depth)[-1])
    return VisualData(side, top, r.markers["reference"], r.markers["cavity"])


VISUAL = BagCodec(
    VisualData,
    topics=lambda t: camera_topics(t, "side", "top"),
    session=lambda d: dict(reference_marker=asdict(d.reference_marker), cavity_marker=asdict(d.cavity_marker)),
    write=lambda d, w: w.frame("side", d.side) + w.frame("top", d.top),
    read=_read_visual,
)


# -- rigidity ---------------------------------------------------------------------------------


def _write_rigidity(d: RigidityData, w: BagWriting) -> list[Message]:
    tr, arm, out = d.trace, w.topics.arm, []
    for k in range(len(tr.t)):
        ns = m.ORIGIN_NS + m.seconds_to_ns(tr.t[k])
        out.append((arm.joint_states, ns, m.joint_state(w.b, tr.names, tr.position[k], tr.effort[k], ns)))
        out.append((arm.tool_height, ns, m.number(w.b, float(tr.tool_z[k]), arm.tool_height.type)))
    return out


def _read_rigidity(r: BagReading) -> RigidityData:
    arm = r.topics.arm
    states = r.need("arm.joint_states", arm.joint_states)
    tools = r.need("arm.tool_height", arm.tool_height)
    names = None
    pos, eff, stamps = [], [], []
    for _, msg in states:
        n, p, e = m.decode_joint_state(msg, f"{r.where} {arm.joint_states.topic}")
        if names is not None and n != names:
            raise RocsError(f"{r.path}: joint names change within the recording ({list(names)} then {list(n)})")
        names = n
        pos.append(p)
        eff.append(e)
        stamps.append(m.stamp_ns(msg.header.stamp))
    t_bag = np.array([t for t, _ in states], dtype=np.int64)
    tool_t = np.array([t for t, _ in tools], dtype=np.int64)
    tool_v = np.array([float(msg.data) for _, msg in tools])
    # Pair each joint state with the tool height at its arrival (bag) time: both
    # streams share the recorder's clock, whatever the drivers stamp.
    tool_z = np.interp(t_bag - t_bag[0], tool_t - t_bag[0], tool_v)
    t = (np.array(stamps, dtype=np.int64) - stamps[0]) / 1e9
    limit = float(r.session.get("effort_limit", r.params.effort_limit))
    return RigidityData(JointTrace(tuple(names), t, np.array(pos), np.array(eff), tool_z), limit)


RIGIDITY = BagCodec(
    RigidityData,
    topics=lambda t: {"arm.joint_states": t.arm.joint_states, "arm.tool_height": t.arm.tool_height},
    session=lambda d: {"effort_limit": d.effort_limit},
    write=_write_rigidity,
    read=_read_rigidity,
)


# -- roughness --------------------------------------------------------------------------------


def _write_roughness(d: RoughnessData, w: BagWriting) -> list[Message]:
    ramp, out = w.topics.ramp, []
    for angle, f in zip(d.ramp_angle, d.frames):
        ns = m.ORIGIN_NS + m.seconds_to_ns(f.stamp)
        out.append((ramp.joint_states, ns, m.joint_state(w.b, [ramp.joint], [float(angle)], [0.0], ns)))
        out += w.frame("ramp", f)
    return out


def _read_roughness(r: BagReading) -> RoughnessData:
    ramp = r.need("ramp.joint_states", r.topics.ramp.joint_states)
    ramp_topic = r.topics.ramp.joint_states.topic
    angles, frames = [], []
    for item in r.need("ramp.depth", r.topics.cameras["ramp"].depth):
        f = r.frame("ramp", item)
        before = [(t, msg) for t, msg in ramp if t <= item[0]]
        if not before:
            raise RocsError(f"{r.path}: ramp frame at {f.stamp:.3f} s comes before any ramp joint state on {ramp_topic}")
        angles.append(m.joint_value(before[-1][1], r.topics.ramp.joint, f"{r.where} {ramp_topic}"))
        frames.append(f)
    return RoughnessData(np.array(angles), frames, r.markers["ramp"], float(r.session.get("rate", r.params.ramp_rate)))


ROUGHNESS = BagCodec(
    RoughnessData,
    topics=lambda t: {**camera_topics(t, "ramp"), "ramp.joint_states": t.ramp.joint_states},
    session=lambda d: dict(rate=d.rate, marker=asdict(d.marker)),
    write=_write_roughness,
    read=_read_roughness,
)


# -- weight -----------------------------------------------------------------------------------


def _write_weight(d: WeightData, w: BagWriting) -> list[Message]:
    scale, out = w.topics.scale, []
    unit = 1000.0 if scale.unit == "g" else 1.0
    kind = scale.weight.type
    times = w.scale_times
    for k, reading in enumerate(d.readings):
        t = times[k] if times and k < len(times) else 0.001 * k
        value = float(reading) * unit
        out.append((scale.weight, m.ORIGIN_NS + m.seconds_to_ns(t), m.number(w.b, int(round(value)) if "Int" in kind else value, kind)))
    return out


def _read_weight(r: BagReading) -> WeightData:
    scale = r.topics.scale
    readings = r.need("scale.weight", scale.weight)
    unit = 0.001 if scale.unit == "g" else 1.0
    resolution = float(r.session.get("resolution", scale.resolution))
    return WeightData(np.array([float(msg.data) * unit for _, msg in readings]), resolution)


WEIGHT = BagCodec(
    WeightData,
    topics=lambda t: {"scale.weight": t.scale.weight},
    session=lambda d: {"resolution": d.resolution},
    write=_write_weight,
    read=_read_weight,
)
