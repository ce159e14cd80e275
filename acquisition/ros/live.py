"""A live robot over ROS 1 (rospy): the :class:`~acquisition.backend.Robot` of a real set-up.

The backend subscribes to the mapped sensor topics, publishes the arm and ramp commands
and asks a person to place each object. ``rospy`` comes from Debian's ``python3-rospy``
(pure Python, installed for Debian's interpreter under ``/usr/lib/python3/dist-packages``);
that directory is appended to ``sys.path`` when this module loads it, after the project's
own packages, so numpy and the rest stay the venv's.

Two ways of keeping time (``live.clock`` in the topic map):

- ``wall``: a real robot. A command takes its duration in real time; ``wait`` sleeps;
  a sensor read takes the next message that arrives after the request.
- ``robot``: a lock-step simulator such as the twin published as a ROS robot
  (:mod:`acquisition.ros.twin_robot`). It advances only when told: every command and
  every ``hold`` (the backend's ``wait``) is acknowledged on ``live.done`` with the robot's
  clock in the stamp, and sensors answer their trigger topics, so that the experiment sees
  exactly the sequence of states a direct run of the simulator sees.
"""

from __future__ import annotations

import importlib
import json
import queue
import sys
import threading
import time as _time
from collections import deque
from pathlib import Path

import numpy as np

from rocs.core.observation import RGBDFrame
from acquisition.ros import messages as m
from acquisition.ros.config import HEADER, STRING, TRAJECTORY, Topic, TopicMap
from rocs.core.errors import RocsError

DEBIAN_DIST_PACKAGES = Path("/usr/lib/python3/dist-packages")
PROMPTS = {  # by station (acquisition.backend.Robot.place)
    "table": "put {instance} on the table in its natural pose, the reference marker beside it and the cavity marker in its cavity (or on top)",
    "press": "put {instance} under the arm's plate at the press station",
    "ramp": "put {instance} on the level ramp over the ramp marker",
    "scale": "put {instance} on the scale",
}


def load_rospy():
    """Import rospy (Debian's python3-rospy), or say how to install it."""
    try:
        import rospy
        return rospy
    except ImportError:
        if DEBIAN_DIST_PACKAGES.is_dir() and str(DEBIAN_DIST_PACKAGES) not in sys.path:
            sys.path.append(str(DEBIAN_DIST_PACKAGES))
    try:
        import rospy
    except ImportError as exc:
        raise RocsError(
            f"the live ROS backend needs rospy ({exc}); on Debian 12: apt-get install ros-core python3-rospy "
            "python3-sensor-msgs python3-std-msgs python3-geometry-msgs python3-trajectory-msgs"
        ) from None
    return rospy


class RospyBuilder:
    """Messages as rospy (genpy) objects."""

    ros1 = True

    def __init__(self):
        self.rospy = load_rospy()

    def cls(self, type_name: str):
        pkg, _, name = type_name.split("/")
        try:
            return getattr(importlib.import_module(f"{pkg}.msg"), name)
        except (ImportError, AttributeError):
            raise RocsError(f"message type {type_name} is not installed for rospy (apt-get install python3-{pkg.replace('_', '-')})") from None

    def msg(self, type_name: str, **fields):
        return self.cls(type_name)(**fields)

    def time(self, ns: int):
        return self.rospy.Time(ns // 1_000_000_000, ns % 1_000_000_000)

    def duration(self, ns: int):
        return self.rospy.Duration(ns // 1_000_000_000, ns % 1_000_000_000)

    def payload(self, data: bytes):
        return bytes(data)

    def floats(self, values):
        return [float(v) for v in np.asarray(values, dtype=float).ravel()]


class _Inbox:
    """Messages of one topic as they arrive, for waiting on the next one."""

    def __init__(self):
        self.cond = threading.Condition()
        # A short history: enough to pair a depth image with a colour image that came a
        # few frames earlier, small enough that camera streams do not pile up.
        self.items: deque = deque(maxlen=8)
        self.latest = None

    def put(self, msg) -> None:
        with self.cond:
            self.items.append(msg)
            self.latest = msg
            self.cond.notify_all()

    def clear(self) -> None:
        with self.cond:
            self.items.clear()

    def next(self, timeout: float, what: str):
        with self.cond:
            if not self.cond.wait_for(lambda: self.items, timeout=timeout):
                raise RocsError(f"no {what} within {timeout:.0f} s")
            return self.items.popleft()

    def recent(self, enough, timeout: float, what: str) -> list:
        """The messages held once ``enough(messages)`` is true."""
        with self.cond:
            if not self.cond.wait_for(lambda: enough(list(self.items)), timeout=timeout):
                raise RocsError(f"no {what} within {timeout:.0f} s")
            return list(self.items)

    def current(self, timeout: float, what: str):
        with self.cond:
            if not self.cond.wait_for(lambda: self.latest is not None, timeout=timeout):
                raise RocsError(f"no {what} within {timeout:.0f} s")
            return self.latest


class LiveBackend:
    """The RoCS set-up as a ROS 1 robot (``ROS_MASTER_URI``).

    Args:
        topics: the topic map.
        node_name: this process's ROS node name (made unique).
    """

    name = "ros"

    def __init__(self, topics: TopicMap, node_name: str = "rocs_acquire"):
        self.rospy = rospy = load_rospy()
        self.topics = topics
        self.live = topics.live
        self.markers = topics.marker_specs()
        self.scale_resolution = topics.scale.resolution
        self.b = RospyBuilder()
        import rosgraph

        if not rosgraph.is_master_online():
            raise RocsError(f"no ROS master at {rosgraph.get_master_uri()} (start roscore, or set ROS_MASTER_URI)")
        # Two commanders would interleave their motions on one robot (a second run, or
        # --workers > 1): refuse while another node publishes the arm's commands.
        state = rosgraph.Master("/rocs_acquire_check").getSystemState()
        others = [nodes for topic, nodes in state[0] if topic == topics.arm.command.topic]
        if others and others[0]:
            raise RocsError(f"{', '.join(others[0])} already command(s) {topics.arm.command.topic}: one RoCS run per robot (and --workers 1 with --backend ros)")
        rospy.init_node(node_name, anonymous=True, disable_signals=True)
        self._inbox: dict[str, _Inbox] = {}
        self._subs = []
        self._pubs: dict[str, object] = {}
        for cam in topics.cameras.values():
            for t in (cam.rgb, cam.depth, cam.camera_info, cam.pose):
                self._subscribe(t)
        for t in (topics.arm.joint_states, topics.arm.tool_height, topics.ramp.joint_states, topics.scale.weight):
            self._subscribe(t)
        triggers = [c.trigger for c in topics.cameras.values()] + [
            topics.arm.joint_states_trigger, topics.arm.tool_height_trigger, topics.ramp.joint_states_trigger, topics.scale.weight_trigger,
        ]
        for trig in triggers:
            if trig:
                self._publish(Topic(topic=trig, type=HEADER))
        self._publish(topics.arm.command)
        self._publish(topics.ramp.command)
        self._publish(Topic(topic=self.live.operator_request, type=STRING), latch=True)
        if self.live.operator_done:
            self._subscribe(Topic(topic=self.live.operator_done, type=HEADER))
        if self.live.clock == "robot":
            self._subscribe(Topic(topic=self.live.done, type=HEADER))
            self._publish(Topic(topic=self.live.hold, type=TRAJECTORY))
        self._wait_connected()
        self._request = 0
        self._origin_ns = 0
        self._now_ns = 0
        self._t_place = _time.monotonic()
        self._stdin: queue.Queue | None = None

    # -- plumbing ---------------------------------------------------------------------------

    def _subscribe(self, t: Topic) -> None:
        if t.topic in self._inbox:
            return
        inbox = self._inbox[t.topic] = _Inbox()
        self._subs.append(self.rospy.Subscriber(t.topic, self.b.cls(t.type), inbox.put, queue_size=64, buff_size=2**26, tcp_nodelay=True))

    def _publish(self, t: Topic, latch: bool = False) -> None:
        self._pubs[t.topic] = self.rospy.Publisher(t.topic, self.b.cls(t.type), queue_size=64, latch=latch, tcp_nodelay=True)

    def _wait_connected(self) -> None:
        """Messages published before a peer connects are lost: wait for every mapped topic
        to have one (the operator request has none until a robot-side helper listens)."""
        deadline = _time.monotonic() + self.live.connect_timeout
        while True:
            # A person may answer placements instead of a helper; a lock-step robot must.
            optional = self.live.operator_done if self.live.clock == "wall" else None
            subs = [s.name for s in self._subs if s.get_num_connections() == 0 and s.name != optional]
            pubs = [name for name, p in self._pubs.items() if p.get_num_connections() == 0 and name != self.live.operator_request]
            if not subs and not pubs:
                return
            if _time.monotonic() > deadline:
                raise RocsError(
                    f"the robot did not connect within {self.live.connect_timeout:.0f} s: nobody publishes {', '.join(subs) or '-'}; "
                    f"nobody subscribes to {', '.join(pubs) or '-'} (is the robot running with the topic map's names?)"
                )
            _time.sleep(0.05)

    def _ask(self, trigger: str | None, topics: list[str], what: str) -> list:
        """Trigger (when mapped) and take the next message of each topic."""
        for t in topics:
            self._inbox[t].clear()
        if trigger:
            self._request += 1
            self._pubs[trigger].publish(m.header(self.b, self._now_ns, f"rocs-{self._request}"))
        return [self._inbox[t].next(self.live.message_timeout, f"{what} on {t}") for t in topics]

    def _command(self, topic: str, make, duration: float, what: str) -> None:
        """Publish the command ``make(id)`` and wait until it is done: its acknowledgement
        (robot clock) or its duration (wall clock)."""
        self._request += 1
        ident = f"rocs-{self._request}"
        msg = make(ident)
        if self.live.clock == "robot":
            done = self._inbox[self.live.done]
            done.clear()
            self._pubs[topic].publish(msg)
            deadline = _time.monotonic() + self.live.message_timeout + duration
            while True:
                ack = done.next(max(0.0, deadline - _time.monotonic()), f"acknowledgement of {what} on {self.live.done}")
                if ack.frame_id == ident:  # anything else answers a command that was not ours
                    break
            self._now_ns = m.stamp_ns(ack.stamp)
        else:
            self._pubs[topic].publish(msg)
            _time.sleep(max(0.0, duration))

    # -- Backend --------------------------------------------------------------------------

    def place(self, instance: str, repetition: int, seed: int, station: str) -> None:
        """Ask for ``instance`` to be put at ``station``, and wait: for Enter on the
        terminal, or an acknowledgement on ``live.operator_done``."""
        prompt = PROMPTS.get(station, "put {instance} at the " + station + " station").format(instance=instance)
        self._request += 1
        request = {"id": f"rocs-{self._request}", "instance": instance, "repetition": repetition, "seed": seed, "station": station, "prompt": prompt}
        done = self._inbox.get(self.live.operator_done) if self.live.operator_done else None
        if done is not None:
            done.clear()
        self._pubs[self.live.operator_request].publish(m.string(self.b, json.dumps(request)))
        print(f"[rocs] {instance} repetition {repetition}, {station} station: {prompt}; then press Enter", file=sys.stderr, flush=True)
        lines = self._stdin_lines()
        deadline = _time.monotonic() + self.live.message_timeout
        while True:
            if done is not None:
                try:
                    ack = done.next(0.1, "")
                except RocsError:
                    ack = None
                if ack is not None and ack.frame_id == request["id"]:
                    self._now_ns = self._origin_ns = m.stamp_ns(ack.stamp)
                    break
            else:
                _time.sleep(0.1)
            try:
                if lines.get_nowait() is not None:
                    self._origin_ns = self._now_ns
                    break
            except queue.Empty:
                pass
            if lines.empty() and self._stdin_closed:
                # Nobody at the terminal: only a robot-side helper can answer, and promptly.
                if done is None:
                    raise RocsError("placing needs a person (no terminal input) or a helper acknowledging on live.operator_done; neither is there")
                if _time.monotonic() > deadline:
                    raise RocsError(f"no person at the terminal and no acknowledgement on {self.live.operator_done} within {self.live.message_timeout:.0f} s of asking: {prompt}")
        self._t_place = _time.monotonic()

    def _stdin_lines(self) -> queue.Queue:
        if self._stdin is None:
            self._stdin = queue.Queue()
            self._stdin_closed = False

            def read():
                for line in sys.stdin:
                    self._stdin.put(line)
                self._stdin_closed = True

            threading.Thread(target=read, daemon=True, name="rocs-operator").start()
        return self._stdin

    def capture(self, camera: str) -> RGBDFrame:
        if camera not in self.topics.cameras:
            raise RocsError(f"the topic map has no camera {camera!r}; it maps {', '.join(self.topics.cameras)}")
        c = self.topics.cameras[camera]
        if c.trigger:
            rgb, depth, info, pose = self._ask(c.trigger, [c.rgb.topic, c.depth.topic, c.camera_info.topic, c.pose.topic], f"{camera} camera frame")
        else:
            timeout = self.live.message_timeout
            (depth,) = self._ask(None, [c.depth.topic], f"{camera} depth image")
            stamp = m.stamp_ns(depth.header.stamp)
            # Colour and depth are separate streams: wait until a colour image at or after
            # the depth image's stamp is there, then take the one nearest to it.
            seen = self._inbox[c.rgb.topic].recent(lambda items: any(m.stamp_ns(x.header.stamp) >= stamp for x in items), timeout, f"{camera} colour image on {c.rgb.topic}")
            rgb = min(seen, key=lambda x: abs(m.stamp_ns(x.header.stamp) - stamp))
            # Calibration topics are often latched or slow: the latest will do.
            info = self._inbox[c.camera_info.topic].current(timeout, f"camera_info on {c.camera_info.topic}")
            pose = self._inbox[c.pose.topic].current(timeout, f"pose on {c.pose.topic}")
        stamp = m.stamp_ns(depth.header.stamp)
        return m.decode_frame(camera, rgb, depth, c.depth.type, info, pose, self._seconds(stamp), f"{camera} camera")

    def joint_state(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        t = self.topics.arm.joint_states.topic
        (msg,) = self._ask(self.topics.arm.joint_states_trigger, [t], "arm joint state")
        return m.decode_joint_state(msg, t)

    def tool_height(self) -> float:
        (msg,) = self._ask(self.topics.arm.tool_height_trigger, [self.topics.arm.tool_height.topic], "tool height")
        return float(msg.data)

    def ramp_angle(self) -> float:
        t = self.topics.ramp.joint_states.topic
        (msg,) = self._ask(self.topics.ramp.joint_states_trigger, [t], "ramp joint state")
        return m.joint_value(msg, self.topics.ramp.joint, t)

    def read_scale(self) -> float:
        (msg,) = self._ask(self.topics.scale.weight_trigger, [self.topics.scale.weight.topic], "scale reading")
        return float(msg.data) * (0.001 if self.topics.scale.unit == "g" else 1.0)

    def move_tool(self, z: float, duration: float) -> None:
        arm = self.topics.arm
        make = lambda ident: m.trajectory(self.b, [arm.tool_joint], [z], duration, self._now_ns, ident)
        self._command(arm.command.topic, make, duration, f"the tool move to {z:.4f} m")

    def set_ramp(self, angle: float, duration: float) -> None:
        ramp = self.topics.ramp
        make = lambda ident: m.trajectory(self.b, [ramp.joint], [angle], duration, self._now_ns, ident)
        self._command(ramp.command.topic, make, duration, f"the ramp move to {angle:.4f} rad")

    def wait(self, duration: float) -> None:
        if duration <= 0:
            return
        if self.live.clock == "robot":
            self._command(self.live.hold, lambda ident: m.trajectory(self.b, [], [], duration, self._now_ns, ident), duration, f"a {duration:.3f} s hold")
        else:
            _time.sleep(duration)

    def _seconds(self, stamp_ns: int) -> float:
        if self.live.clock == "robot":
            return (stamp_ns - self._origin_ns) / 1e9
        return _time.monotonic() - self._t_place

    def time(self) -> float:
        if self.live.clock == "robot":
            return (self._now_ns - self._origin_ns) / 1e9
        return _time.monotonic() - self._t_place

    def close(self) -> None:
        for sub in self._subs:
            sub.unregister()
        for pub in self._pubs.values():
            pub.unregister()
        self.rospy.signal_shutdown("rocs acquire finished")
