"""The twin published as a ROS 1 robot: a lock-step node answering the live backend.

``python -m acquisition.ros.twin_robot [--config FILE] [--topics FILE]`` (with
``ROS_MASTER_URI`` set) runs a :class:`~acquisition.twin.backend.TwinBackend` behind the
topic map: it places objects when asked on ``live.operator_request`` (the helper that
stands in for the person), answers each sensor trigger with one message, and executes
each arm, ramp or hold command, acknowledging it on ``live.done`` with the twin's clock.

Lock-step is what makes a live run equal a direct twin run: the twin steps only when
commanded and draws sensor noise only when a sensor is read, so the live backend's calls
meet exactly the states and random draws of the direct run. Callbacks only queue the
requests; the main thread serves them in arrival order, one at a time (PyBullet is not
thread-safe, and the backend waits for each answer before its next request).
"""

from __future__ import annotations

import argparse
import json
import queue
import sys
import time

from acquisition.ros import messages as m
from acquisition.ros.config import DEFAULT_TOPIC_MAP, HEADER, STRING, TRAJECTORY, load_topic_map
from acquisition.ros.live import RospyBuilder, load_rospy
from rocs.config import DEFAULT_CONFIG, load_config
from rocs.core.errors import RocsError


class TwinRobot:
    """Serve a twin over ROS with the topic map ``topics``."""

    def __init__(self, twin, topics, node_name: str = "rocs_twin_robot"):
        self.rospy = rospy = load_rospy()
        self.twin = twin
        self.topics = topics
        self.b = RospyBuilder()
        live = topics.live
        if live.clock != "robot":
            raise RocsError("the twin robot runs in lock-step: set live.clock to robot in the topic map")
        rospy.init_node(node_name, disable_signals=True)
        self.requests: queue.Queue = queue.Queue()
        self.pubs: dict[str, object] = {}

        def pub(t):
            self.pubs[t.topic] = rospy.Publisher(t.topic, self.b.cls(t.type), queue_size=64, tcp_nodelay=True)

        for cam in topics.cameras.values():
            for t in (cam.rgb, cam.depth, cam.camera_info, cam.pose):
                pub(t)
        for t in (topics.arm.joint_states, topics.arm.tool_height, topics.ramp.joint_states, topics.scale.weight):
            pub(t)
        self.done = rospy.Publisher(live.done, self.b.cls(HEADER), queue_size=64, tcp_nodelay=True)
        self.operator_done = rospy.Publisher(live.operator_done, self.b.cls(HEADER), queue_size=8, tcp_nodelay=True) if live.operator_done else None
        self.subs = []

        def sub(topic, type_name, kind):
            self.subs.append(rospy.Subscriber(topic, self.b.cls(type_name), lambda msg: self.requests.put((kind, msg)), queue_size=256, tcp_nodelay=True))

        for name, cam in topics.cameras.items():
            if cam.trigger:
                sub(cam.trigger, HEADER, ("camera", name))
        for trig, kind in ((topics.arm.joint_states_trigger, ("joints",)), (topics.arm.tool_height_trigger, ("tool",)),
                           (topics.ramp.joint_states_trigger, ("ramp",)), (topics.scale.weight_trigger, ("scale",))):
            if not trig:
                raise RocsError(f"the twin robot answers triggers only; the topic map leaves the {kind[0]} trigger out")
            sub(trig, HEADER, kind)
        sub(topics.arm.command.topic, TRAJECTORY, ("move_tool",))
        sub(topics.ramp.command.topic, TRAJECTORY, ("set_ramp",))
        sub(live.hold, TRAJECTORY, ("hold",))
        sub(live.operator_request, STRING, ("place",))

    def _send(self, pub, msg) -> None:
        """Publish once the subscriber is connected on this side too: a subscriber counts
        its connection a moment before the publisher does, and a message sent in that
        moment is lost, which in lock-step would leave the backend waiting."""
        deadline = time.monotonic() + 60.0
        while pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.005)
        pub.publish(msg)

    def _ns(self) -> int:
        return m.ORIGIN_NS + m.seconds_to_ns(self.twin.time())

    def serve(self) -> None:
        """Answer requests until ROS shuts down."""
        while not self.rospy.is_shutdown():
            try:
                kind, msg = self.requests.get(timeout=0.2)
            except queue.Empty:
                continue
            self.handle(kind, msg)

    def handle(self, kind: tuple, msg) -> None:
        b, tw, topics = self.b, self.twin, self.topics
        if kind[0] == "place":
            req = json.loads(msg.data)
            tw.place(req["instance"], int(req["repetition"]), int(req["seed"]), req["station"])
            if self.operator_done is not None:
                self._send(self.operator_done, m.header(b, self._ns(), req["id"]))
        elif kind[0] == "camera":
            c = topics.cameras[kind[1]]
            frame = tw.capture(kind[1])
            ns, optical = self._ns(), f"{kind[1]}_optical"
            self._send(self.pubs[c.pose.topic], m.pose(b, frame.camera.world_from_camera, ns, c.pose.type))
            self._send(self.pubs[c.camera_info.topic], m.camera_info(b, frame.camera, ns, optical))
            depth = m.depth_cloud(b, frame, ns, optical) if c.depth.type.endswith("PointCloud2") else m.depth_image(b, frame.depth, ns, optical)
            self._send(self.pubs[c.depth.topic], depth)
            self._send(self.pubs[c.rgb.topic], m.rgb_image(b, frame.rgb, ns, optical))
        elif kind[0] == "joints":
            names, q, effort = tw.joint_state()
            self._send(self.pubs[topics.arm.joint_states.topic], m.joint_state(b, names, q, effort, self._ns()))
        elif kind[0] == "tool":
            self._send(self.pubs[topics.arm.tool_height.topic], m.number(b, tw.tool_height(), topics.arm.tool_height.type))
        elif kind[0] == "ramp":
            self._send(self.pubs[topics.ramp.joint_states.topic], m.joint_state(b, [topics.ramp.joint], [tw.ramp_angle()], [0.0], self._ns()))
        elif kind[0] == "scale":
            value = tw.read_scale() * (1000.0 if topics.scale.unit == "g" else 1.0)
            kind_name = topics.scale.weight.type
            self._send(self.pubs[topics.scale.weight.topic], m.number(b, int(round(value)) if "Int" in kind_name else value, kind_name))
        else:
            joint = {"move_tool": topics.arm.tool_joint, "set_ramp": topics.ramp.joint}.get(kind[0])
            names = list(msg.joint_names)
            if len(msg.points) != 1 or (joint is not None and joint not in names) or (joint is None and names):
                # Someone else's message on a command topic: not ours to execute or acknowledge.
                print(f"twin robot: ignored a {kind[0]} command with joints {names} and {len(msg.points)} points", file=sys.stderr, flush=True)
                return
            point = msg.points[0]
            duration = m.stamp_ns(point.time_from_start) / 1e9
            if kind[0] == "move_tool":
                tw.move_tool(float(point.positions[names.index(joint)]), duration)
            elif kind[0] == "set_ramp":
                tw.set_ramp(float(point.positions[names.index(joint)]), duration)
            else:
                tw.wait(duration)
            # The acknowledgement names the command it answers (the backend matches them).
            self._send(self.done, m.header(b, self._ns(), msg.header.frame_id))

    def close(self) -> None:
        self.twin.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Publish the RoCS twin as a lock-step ROS 1 robot (ROS_MASTER_URI).")
    parser.add_argument("--config", type=str, default=str(DEFAULT_CONFIG), help="RoCS configuration (twin and catalog)")
    parser.add_argument("--topics", type=str, default=str(DEFAULT_TOPIC_MAP), help="topic map")
    parser.add_argument("--catalog", type=str, default=None, help="object catalog (default: the config's)")
    args = parser.parse_args(argv)
    try:
        from acquisition.twin.backend import TwinBackend
        from acquisition.twin.catalog import load_catalog

        from acquisition.twin.variation import variation_for

        cfg = load_config(args.config)
        catalog_path = args.catalog or cfg.acquisition.catalog
        catalog = load_catalog(catalog_path)
        twin = TwinBackend(catalog, cfg.acquisition.twin, variation=variation_for(catalog_path, set(catalog.classes)))
        robot = TwinRobot(twin, load_topic_map(args.topics))
    except RocsError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print("twin robot ready", file=sys.stderr, flush=True)
    try:
        robot.serve()
    except KeyboardInterrupt:
        pass
    finally:
        robot.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
