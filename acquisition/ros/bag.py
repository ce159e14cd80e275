"""Recorded sessions: ROS 1 and ROS 2 bags of the RoCS experiments (the ``rosbags`` library).

One bag holds one experiment on one object instance and repetition, laid out as
``<root>/<instance>/r<repetition>_<experiment>.bag`` (ROS 1) or the rosbag2 directory
``<root>/<instance>/r<repetition>_<experiment>/``. The topics are those of the topic map
(``config/ros.yaml``). A bag written by RoCS also carries a session message (JSON on the
map's ``session`` topic) with the instance's class, the seed and the twin's verdict.

:func:`write_bag` writes an :class:`~rocs.core.observation.Observation` as a bag (what
``rocs acquire --backend twin --record-bags DIR`` does for every experiment);
:func:`read_bag` reads a bag back into an ``Observation``. :class:`RosbagBackend` is the
``rosbag`` backend: its observations come from the recordings, no control loop runs.
"""

from __future__ import annotations

import json
import re
import shutil
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import ReaderError as Ros1ReaderError
from rosbags.rosbag1 import Writer as Ros1Writer
from rosbags.rosbag2 import ReaderError as Ros2ReaderError
from rosbags.rosbag2 import Writer as Ros2Writer
from rosbags.typesys import Stores, get_typestore

from acquisition.backend import DeferredCapture, GroundTruth, Robot, Timed, Trial
from acquisition.ros import messages as m
from acquisition.ros.codecs import BagCodec, BagReading, BagWriting
from acquisition.ros.config import Topic, TopicMap
from rocs.config import ExperimentConfig
from rocs.core.errors import RocsError
from rocs.core.names import check_instance_name
from rocs.core.observation import Observation, RGBDFrame

FORMATS = ("ros1", "ros2")
SESSION_FORMAT = "rocs-bag-1"
_STORES = {"ros1": Stores.ROS1_NOETIC, "ros2": Stores.ROS2_HUMBLE}
_READ_ERRORS = (AnyReaderError, Ros1ReaderError, Ros2ReaderError)


class RosbagsBuilder:
    """Messages as rosbags dataclasses of one type store."""

    def __init__(self, fmt: str):
        self.fmt = fmt
        self.ros1 = fmt == "ros1"
        self.store = get_typestore(_STORES[fmt])

    def msg(self, type_name: str, **fields):
        return self.store.types[type_name](**fields)

    def time(self, ns: int):
        return self.store.types["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def duration(self, ns: int):
        return self.store.types["builtin_interfaces/msg/Duration"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def payload(self, data: bytes):
        return np.frombuffer(data, dtype=np.uint8)

    def floats(self, values):
        return np.asarray(values, dtype=np.float64)

    def serialize(self, msg, type_name: str) -> bytes:
        if self.ros1:
            return bytes(self.store.serialize_ros1(msg, type_name))
        return bytes(self.store.serialize_cdr(msg, type_name))


def bag_path(root: Path, instance: str, repetition: int, experiment: str, fmt: str = "ros1") -> Path:
    """Where the bag of one experiment lives (a file for ROS 1, a directory for ROS 2)."""
    name = f"r{repetition}_{experiment}"
    return Path(root) / instance / (name + ".bag" if fmt == "ros1" else name)


def _name_pattern(experiments) -> re.Pattern:
    # ASCII digits: \d also matches look-alike digits, which int() folds.
    return re.compile(rf"^r([0-9]+)_({'|'.join(re.escape(e) for e in experiments)})(\.bag)?$")


def _session(obs: Observation, codec: BagCodec) -> dict:
    extra = codec.session(obs.data) if obs.data is not None else {}
    return {
        "format": SESSION_FORMAT, "instance": obs.instance, "class_name": obs.class_name, "repetition": obs.repetition,
        "experiment": obs.experiment, "source_backend": obs.backend, "seed": obs.seed, "status": obs.status, "reason": obs.reason, **extra,
    }


def _messages(obs: Observation, topics: TopicMap, b: RosbagsBuilder, scale_times: list[float] | None, codec: BagCodec):
    """(topic, type, time ns, message) of one observation, in time order."""
    out = [(topics.session, m.ORIGIN_NS, m.string(b, json.dumps(_session(obs, codec), sort_keys=True)))]
    if obs.data is not None:
        if not isinstance(obs.data, codec.data_type):
            raise RocsError(f"cannot write experiment data of type {type(obs.data).__name__} to a bag as {codec.data_type.__name__}")
        out += codec.write(obs.data, BagWriting(topics, b, scale_times))
    out.sort(key=lambda item: item[1])  # stable: same-time messages keep their order
    return out


def write_bag(path: Path, obs: Observation, topics: TopicMap, codec: BagCodec, fmt: str = "ros1", *, scale_times: list[float] | None = None) -> Path:
    """Write one observation as a bag with the mapped topics, atomically (a bag that is
    there is complete).

    Args:
        path: the bag file (ROS 1) or directory (ROS 2); parents are created.
        obs: the observation; a failed one gives a bag with only the session message.
        topics: the topic map.
        codec: the bag codec of the observation's experiment.
        fmt: ``"ros1"`` or ``"ros2"``.
        scale_times: seconds since placement of each scale reading (spaced 1 ms apart
            when not given).
    """
    if fmt not in FORMATS:
        raise RocsError(f"bag format {fmt!r}; expected one of {', '.join(FORMATS)}")
    b = RosbagsBuilder(fmt)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".partial")
    if tmp.is_dir():
        shutil.rmtree(tmp)
    elif tmp.exists():
        tmp.unlink()
    msgs = _messages(obs, topics, b, scale_times, codec)
    writer = Ros1Writer(tmp) if fmt == "ros1" else Ros2Writer(tmp, version=9)
    with writer:
        conns: dict[str, object] = {}
        for topic, ns, msg in msgs:
            if topic.topic not in conns:
                conns[topic.topic] = writer.add_connection(topic.topic, topic.type, typestore=b.store)
            writer.write(conns[topic.topic], ns, b.serialize(msg, topic.type))
    if path.is_dir():
        shutil.rmtree(path)
    elif path.exists():
        path.unlink()
    tmp.replace(path)
    return path


# -- reading ----------------------------------------------------------------------------------


def _describe(items) -> str:
    return ", ".join(f"{topic} ({kind})" for topic, kind in items) or "nothing"


def _check_topics(path: Path, experiment: str, wanted: dict[str, Topic], held: dict[str, str], map_path: str) -> None:
    missing = [(role, t) for role, t in wanted.items() if t.topic not in held]
    wrong = [(role, t, held[t.topic]) for role, t in wanted.items() if t.topic in held and held[t.topic] != t.type]
    if not missing and not wrong:
        return
    lines = [f"{path}: the recording does not match the topic map {map_path} for a {experiment} bag"]
    for role, t in missing:
        lines.append(f"  missing: {role} on {t.topic} ({t.type})")
    for role, t, got in wrong:
        lines.append(f"  wrong message type: {role} on {t.topic} carries {got}, the map says {t.type}")
    lines.append("  the map wants: " + _describe((t.topic, t.type) for t in wanted.values()))
    lines.append("  the recording holds: " + _describe(sorted(held.items())))
    raise RocsError("\n".join(lines))


def _parse_name(path: Path, experiments) -> tuple[str, int, str]:
    match = _name_pattern(experiments).match(path.name)
    if not match:
        raise RocsError(f"{path}: not a RoCS bag name; expected <instance>/r<repetition>_<experiment>.bag (or a rosbag2 directory r<repetition>_<experiment>)")
    return path.parent.name, int(match.group(1)), match.group(2)


def read_bag(path: Path, topics: TopicMap, params: ExperimentConfig, codecs: Mapping[str, BagCodec], *, map_path: str = "config/ros.yaml") -> Observation:
    """Read one experiment's bag into an :class:`Observation` (backend ``"rosbag"``).

    The instance, repetition and experiment come from the bag's name (and must agree
    with its session message, when it has one); ``codecs`` are the experiments' bag codecs
    by name. The experiment parameters ``params`` (the effort limit, the ramp rate) are
    used when the bag has no session message saying what they were.

    Raises:
        RocsError: the bag is missing, unreadable or truncated, lacks a mapped topic,
            carries another message type on one, or holds data that do not fit together.
    """
    path = Path(path)
    instance, repetition, experiment = _parse_name(path, codecs)
    codec = codecs[experiment]
    wanted = codec.topics(topics)
    if not path.exists():
        raise RocsError(f"{path}: bag not found")
    try:
        with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            held = {c.topic: c.msgtype for c in reader.connections}
            by_topic: dict[str, list] = {}
            session_conns = [c for c in reader.connections if c.topic == topics.session.topic]
            if session_conns and held[topics.session.topic] != topics.session.type:
                raise RocsError(f"{path}: session topic {topics.session.topic} carries {held[topics.session.topic]}, the map says {topics.session.type}")
            # rosbags reads every connection when given none: ask only for what is there.
            for conn, t, raw in reader.messages(connections=session_conns) if session_conns else ():
                by_topic.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
            failed = _failed_session(path, by_topic.get(topics.session.topic, []))
            if not failed:  # a failed experiment was recorded with its verdict only
                _check_topics(path, experiment, wanted, held, map_path)
                names = {t.topic for t in wanted.values()}
                conns = [c for c in reader.connections if c.topic in names]
                for conn, t, raw in reader.messages(connections=conns) if conns else ():
                    by_topic.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    except RocsError:
        raise
    except _READ_ERRORS as exc:
        raise RocsError(f"{path}: unreadable bag (truncated or not a bag?): {exc}") from None
    except (ValueError, IndexError, KeyError, OSError, EOFError) as exc:
        raise RocsError(f"{path}: unreadable bag (truncated or corrupt message?): {type(exc).__name__}: {exc}") from None
    return _observation(path, instance, repetition, experiment, topics, by_topic, params, codec)


def _failed_session(path: Path, sessions: list) -> bool:
    if not sessions:
        return False
    try:
        return json.loads(str(sessions[0][1].data)).get("status") == "failed"
    except (ValueError, AttributeError):
        return False  # _observation reports the unreadable session


def _observation(path, instance, repetition, experiment, topics: TopicMap, by_topic, params: ExperimentConfig, codec: BagCodec) -> Observation:
    session: dict = {}
    sessions = by_topic.get(topics.session.topic, [])
    if sessions:
        try:
            session = json.loads(str(sessions[0][1].data))
        except ValueError as exc:
            raise RocsError(f"{path}: session message on {topics.session.topic} is not JSON ({exc})") from None
        if not isinstance(session, dict):
            raise RocsError(f"{path}: session message on {topics.session.topic} is JSON but not an object: {str(sessions[0][1].data)[:80]}")
        for key, value in (("instance", instance), ("repetition", repetition), ("experiment", experiment)):
            if key in session and session[key] != value:
                raise RocsError(f"{path}: the bag's name says {key} {value!r}, its session message says {session[key]!r}")
    origin = sessions[0][0] if sessions else min((items[0][0] for items in by_topic.values() if items), default=0)
    class_name = session.get("class_name") or instance.rsplit("_", 1)[0]
    base = dict(instance=instance, class_name=class_name, repetition=repetition, experiment=experiment, backend="rosbag", seed=session.get("seed"))
    if session.get("status") == "failed":
        return Observation(**base, data=None, status="failed", reason=session.get("reason") or "failed when recorded")
    data = codec.read(BagReading(Path(path), topics, by_topic, session, params, origin))
    return Observation(**base, data=data, status="ok", reason="")


# -- the rosbag backend ----------------------------------------------------------------------


def scan(root: Path, experiments) -> dict[tuple[str, int, str], Path]:
    """Every RoCS bag of one of ``experiments`` under ``root``, by (instance, repetition, experiment)."""
    root = Path(root)
    pattern = _name_pattern(experiments)
    if not root.is_dir():
        raise RocsError(f"--bags {root}: not a directory of recordings")
    found: dict[tuple[str, int, str], Path] = {}
    for inst_dir in sorted(p for p in root.iterdir() if p.is_dir()):
        for entry in sorted(inst_dir.iterdir()):
            match = pattern.match(entry.name)
            if not match:
                continue
            is_ros2 = entry.is_dir() and match.group(3) is None
            if not (is_ros2 or (entry.is_file() and match.group(3))):
                continue
            # The directory names the instance: the one name rule applies, as at every door.
            check_instance_name(inst_dir.name, f"--bags {inst_dir}")
            key = (inst_dir.name, int(match.group(1)), match.group(2))
            if key in found:
                raise RocsError(f"{root}: two recordings of {key[0]} repetition {key[1]} {key[2]}: {found[key]} and {entry}")
            found[key] = entry
    if not found:
        raise RocsError(f"--bags {root}: no recordings (expected <instance>/r<repetition>_<experiment>.bag)")
    return found


def _instance_number(instance: str) -> tuple[str, int]:
    cls, _, num = instance.rpartition("_")
    return (cls, int(num)) if num.isdigit() else (instance, 0)


class RosbagBackend:
    """Observations from recorded bags, one per (instance, repetition, experiment): an
    :class:`~acquisition.backend.ObservationSource`.

    Args:
        root: the recordings directory.
        topics: the topic map.
        params: the experiment parameters, for bags that do not say what they were.
        codecs: the bag codec of every experiment to read, by name, in acquisition order.
        map_path: the topic map's file, named in errors.
    """

    name = "rosbag"

    def __init__(self, root: Path, topics: TopicMap, params: ExperimentConfig, codecs: Mapping[str, BagCodec], *, map_path: str = "config/ros.yaml"):
        self.root = Path(root)
        self.topics = topics
        self.params = params
        self.codecs = dict(codecs)
        self.map_path = map_path
        self.bags = scan(self.root, self.codecs)

    def selection(self, classes: list[str] | None, instances: int | None, repetitions: int) -> tuple[list[tuple[str, str]], int]:
        """The recorded (instance, class)es to acquire and the repetitions, checking that
        each has every experiment of every repetition up to that number."""
        by_instance: dict[str, set[tuple[int, str]]] = {}
        for inst, rep, exp in self.bags:
            by_instance.setdefault(inst, set()).add((rep, exp))
        known = sorted({_instance_number(i)[0] for i in by_instance})
        if classes:
            unknown = [c for c in classes if c not in known]
            if unknown:
                raise RocsError(f"--classes {', '.join(unknown)}: no recordings of that class under {self.root} (it has {', '.join(known)})")
        chosen: list[tuple[str, str]] = []
        for cls in (classes or known):
            names = sorted((i for i in by_instance if _instance_number(i)[0] == cls), key=lambda i: _instance_number(i)[1])
            chosen += [(i, cls) for i in names[: instances if instances is not None else None]]
        reps = min(repetitions, min(max(r for r, _ in by_instance[i]) for i, _ in chosen))
        missing = [f"{i} r{r} {e}" for i, _ in chosen for r in range(1, reps + 1) for e in self.codecs if (r, e) not in by_instance[i]]
        if missing:
            raise RocsError(f"{self.root}: recordings missing for " + ", ".join(missing[:20]) + (f" and {len(missing) - 20} more" if len(missing) > 20 else ""))
        return chosen, reps

    def validate(self, selection: list[tuple[str, str]], repetitions: int) -> None:
        """Read every bag of a selection, so that a bad one stops the run before anything is stored."""
        for inst, _ in selection:
            for rep in range(1, repetitions + 1):
                for exp in self.codecs:
                    self.read(inst, rep, exp)

    def read(self, instance: str, repetition: int, experiment: str) -> Observation:
        path = self.bags.get((instance, repetition, experiment))
        if path is None:
            raise RocsError(f"{self.root}: no recording of {instance} repetition {repetition} {experiment}")
        return read_bag(path, self.topics, self.params, self.codecs, map_path=self.map_path)

    def observe(self, experiment: str, trial: Trial) -> Observation:
        """The recorded observation (the bag's own seed, when it has one, is kept)."""
        obs = self.read(trial.instance, trial.repetition, experiment)
        if obs.class_name != trial.class_name:
            raise RocsError(f"{self.bags[(trial.instance, trial.repetition, experiment)]}: recorded as class {obs.class_name!r}, selected as {trial.class_name!r}")
        return obs

    def close(self) -> None:
        pass


class RecordingBackend:
    """A robot that also writes every observation made with it as a bag (``--record-bags``).

    A :class:`~acquisition.backend.Robot` and a :class:`~acquisition.backend.Recorder`: the
    robot's calls go to the wrapped one, and the acquisition pipeline hands it each
    finished observation through :meth:`record`. Scale reading times are taken from the
    wrapped robot's clock as they happen (an observation keeps only the readings). The
    wrapped robot's optional abilities (ground truth, timing, deferred capture) are
    offered when it has them, with the same results.
    """

    def __init__(self, inner: Robot, root: Path, topics: TopicMap, codecs: Mapping[str, BagCodec], fmt: str = "ros1"):
        if fmt not in FORMATS:
            raise RocsError(f"bag format {fmt!r}; expected one of {', '.join(FORMATS)}")
        self._inner = inner
        self.root = Path(root)
        self.topics = topics
        self.codecs = dict(codecs)
        self.fmt = fmt
        self.name = inner.name
        self.markers = inner.markers
        self.scale_resolution = inner.scale_resolution
        self._scale_times: list[float] = []

    # -- the robot --------------------------------------------------------------------------

    def place(self, instance: str, repetition: int, seed: int, station: str) -> None:
        self._scale_times = []
        self._inner.place(instance, repetition, seed, station)

    def read_scale(self) -> float:
        value = self._inner.read_scale()
        self._scale_times.append(self._inner.time())
        return value

    def capture(self, camera: str) -> RGBDFrame:
        return self._inner.capture(camera)

    def capture_later(self, camera: str) -> Callable[[], RGBDFrame]:
        if isinstance(self._inner, DeferredCapture):
            return self._inner.capture_later(camera)
        frame = self._inner.capture(camera)
        return lambda: frame

    def joint_state(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        return self._inner.joint_state()

    def tool_height(self) -> float:
        return self._inner.tool_height()

    def move_tool(self, z: float, duration: float) -> None:
        self._inner.move_tool(z, duration)

    def set_ramp(self, angle: float, duration: float) -> None:
        self._inner.set_ramp(angle, duration)

    def ramp_angle(self) -> float:
        return self._inner.ramp_angle()

    def wait(self, duration: float) -> None:
        self._inner.wait(duration)

    def time(self) -> float:
        return self._inner.time()

    # -- optional abilities of the wrapped robot --------------------------------------------

    def ground_truth(self) -> dict[str, float]:
        return self._inner.ground_truth() if isinstance(self._inner, GroundTruth) else {}

    @property
    def physics_seconds(self) -> float:
        return self._inner.physics_seconds if isinstance(self._inner, Timed) else 0.0

    @property
    def render_seconds(self) -> float:
        return self._inner.render_seconds if isinstance(self._inner, Timed) else 0.0

    # -- recording --------------------------------------------------------------------------

    def record(self, obs: Observation) -> Path:
        codec = self.codecs.get(obs.experiment)
        if codec is None:
            raise RocsError(f"no bag codec for the {obs.experiment} experiment: it cannot be recorded as a bag")
        path = bag_path(self.root, obs.instance, obs.repetition, obs.experiment, self.fmt)
        return write_bag(path, obs, self.topics, codec, self.fmt, scale_times=self._scale_times)

    def close(self) -> None:
        self._inner.close()
