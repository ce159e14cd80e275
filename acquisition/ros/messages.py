"""Between RoCS sensor data and ROS messages, for bags (rosbags) and the live robot (rospy).

The two libraries spell messages differently (rosbags: ``stamp.sec`` and numpy payloads;
rospy: ``stamp.secs`` and bytes; ROS 1 ``CameraInfo.K``, ROS 2 ``k``). Decoding reads
either; encoding goes through a :class:`Builder`, one per library.

Conventions: depth images are ``32FC1`` metres (``16UC1`` millimetres is read too), colour
``rgb8`` (``bgr8`` read too); an organised ``PointCloud2`` in the camera's optical frame
gives depth as its ``z`` (NaN = no return). A camera pose travels as a ``PoseStamped``
(the rotation as a quaternion, so it comes back to within about 1e-16 of each element,
enough to move an ArUco-based length by 1e-6) or as a row-major 4x4 ``Float64MultiArray``
(exact: the twin's default, so that replays give the twin's numbers bit for bit).
Times are integer nanoseconds.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from rocs.core.observation import CameraModel, RGBDFrame
from acquisition.ros.config import CLOUD, IMAGE, MATRIX
from rocs.core.errors import RocsError

# ROS 1 treats time 0 as "unset": twin bags count from 1 s after the epoch.
ORIGIN_NS = 1_000_000_000


class Builder(Protocol):
    """Makes messages of one library."""

    ros1: bool

    def msg(self, type_name: str, **fields): ...

    def time(self, ns: int): ...

    def duration(self, ns: int): ...

    def payload(self, data: bytes): ...

    def floats(self, values) -> object: ...


def seconds_to_ns(t: float) -> int:
    return int(round(float(t) * 1e9))


def stamp_ns(stamp) -> int:
    """Nanoseconds of a ``Time`` or ``Duration`` of either library."""
    sec = getattr(stamp, "sec", None)
    if sec is None:
        sec = stamp.secs
    nsec = getattr(stamp, "nanosec", None)
    if nsec is None:
        nsec = stamp.nsecs
    return int(sec) * 1_000_000_000 + int(nsec)


def _field(msg, *names):
    for name in names:
        if hasattr(msg, name):
            return getattr(msg, name)
    raise RocsError(f"{type(msg).__name__} has none of the fields {', '.join(names)}")


def _bytes(data) -> np.ndarray:
    if isinstance(data, np.ndarray):
        return data.astype(np.uint8, copy=False).ravel()
    return np.frombuffer(bytes(data), dtype=np.uint8)


def header(b: Builder, ns: int, frame_id: str = ""):
    if b.ros1:
        return b.msg("std_msgs/msg/Header", seq=0, stamp=b.time(ns), frame_id=frame_id)
    return b.msg("std_msgs/msg/Header", stamp=b.time(ns), frame_id=frame_id)


# -- encoding ---------------------------------------------------------------------------------


def rgb_image(b: Builder, rgb: np.ndarray, ns: int, frame_id: str):
    h, w = rgb.shape[:2]
    data = np.ascontiguousarray(rgb, dtype=np.uint8)
    return b.msg(IMAGE, header=header(b, ns, frame_id), height=h, width=w, encoding="rgb8", is_bigendian=0, step=w * 3, data=b.payload(data.tobytes()))


def depth_image(b: Builder, depth: np.ndarray, ns: int, frame_id: str):
    h, w = depth.shape
    data = np.ascontiguousarray(depth, dtype="<f4")
    return b.msg(IMAGE, header=header(b, ns, frame_id), height=h, width=w, encoding="32FC1", is_bigendian=0, step=w * 4, data=b.payload(data.tobytes()))


def depth_cloud(b: Builder, frame: RGBDFrame, ns: int, frame_id: str):
    """An organised cloud (x, y, z float32, rgb packed as float32) of a depth image."""
    cam, z = frame.camera, frame.depth.astype(np.float32)
    v, u = np.mgrid[0 : cam.height, 0 : cam.width]
    x = ((u - cam.cx) / cam.fx * z).astype(np.float32)
    y = ((v - cam.cy) / cam.fy * z).astype(np.float32)
    rgb = frame.rgb.astype(np.uint32)
    packed = ((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]).astype("<u4").view("<f4")
    invalid = z <= 0
    pts = np.stack([x, y, z, packed], axis=-1).astype("<f4")
    pts[invalid, :3] = np.nan
    fields = [
        b.msg("sensor_msgs/msg/PointField", name=n, offset=4 * i, datatype=7, count=1) for i, n in enumerate(("x", "y", "z", "rgb"))
    ]
    return b.msg(
        CLOUD, header=header(b, ns, frame_id), height=cam.height, width=cam.width, fields=fields, is_bigendian=False,
        point_step=16, row_step=16 * cam.width, data=b.payload(pts.tobytes()), is_dense=False,
    )


def camera_info(b: Builder, cam: CameraModel, ns: int, frame_id: str):
    K = cam.K.ravel().tolist()
    P = [cam.fx, 0.0, cam.cx, 0.0, 0.0, cam.fy, cam.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    R = np.eye(3).ravel().tolist()
    roi = b.msg("sensor_msgs/msg/RegionOfInterest", x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
    names = ("D", "K", "R", "P") if b.ros1 else ("d", "k", "r", "p")
    fields = dict(zip(names, (b.floats([]), b.floats(K), b.floats(R), b.floats(P))))
    return b.msg(
        "sensor_msgs/msg/CameraInfo", header=header(b, ns, frame_id), height=cam.height, width=cam.width,
        distortion_model="plumb_bob", binning_x=0, binning_y=0, roi=roi, **fields,
    )


def _quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix (Shepperd's method: the largest pivot, for accuracy)."""
    m = R
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
    return float(x), float(y), float(z), float(w)


def _rotation(x: float, y: float, z: float, w: float) -> np.ndarray:
    n = np.sqrt(x * x + y * y + z * z + w * w)
    if not np.isfinite(n) or n < 1e-9:
        raise RocsError(f"camera pose: quaternion ({x}, {y}, {z}, {w}) has no length")
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def pose(b: Builder, world_from_camera: np.ndarray, ns: int, type_name: str = "geometry_msgs/msg/PoseStamped"):
    T = np.asarray(world_from_camera, dtype=float)
    if type_name == MATRIX:
        dims = [b.msg("std_msgs/msg/MultiArrayDimension", label=label, size=4, stride=stride) for label, stride in (("row", 16), ("column", 4))]
        layout = b.msg("std_msgs/msg/MultiArrayLayout", dim=dims, data_offset=0)
        return b.msg(MATRIX, layout=layout, data=b.floats(T.ravel()))
    x, y, z, w = _quaternion(T[:3, :3])
    p = b.msg("geometry_msgs/msg/Point", x=float(T[0, 3]), y=float(T[1, 3]), z=float(T[2, 3]))
    q = b.msg("geometry_msgs/msg/Quaternion", x=x, y=y, z=z, w=w)
    return b.msg("geometry_msgs/msg/PoseStamped", header=header(b, ns, "world"), pose=b.msg("geometry_msgs/msg/Pose", position=p, orientation=q))


def joint_state(b: Builder, names, position, effort, ns: int):
    return b.msg(
        "sensor_msgs/msg/JointState", header=header(b, ns), name=list(names),
        position=b.floats(np.asarray(position, dtype=float)), velocity=b.floats([]), effort=b.floats(np.asarray(effort, dtype=float)),
    )


def number(b: Builder, value: float, type_name: str = "std_msgs/msg/Float64"):
    return b.msg(type_name, data=value)


def string(b: Builder, text: str):
    return b.msg("std_msgs/msg/String", data=text)


def trajectory(b: Builder, joints: list[str], positions: list[float], duration: float, ns: int, frame_id: str = ""):
    """A one-point trajectory: reach ``positions`` ``duration`` seconds from now."""
    point = b.msg(
        "trajectory_msgs/msg/JointTrajectoryPoint", positions=b.floats(positions), velocities=b.floats([]),
        accelerations=b.floats([]), effort=b.floats([]), time_from_start=b.duration(seconds_to_ns(duration)),
    )
    return b.msg("trajectory_msgs/msg/JointTrajectory", header=header(b, ns, frame_id), joint_names=list(joints), points=[point])


# -- decoding ---------------------------------------------------------------------------------


def decode_rgb(msg, where: str) -> np.ndarray:
    h, w, enc = int(msg.height), int(msg.width), str(msg.encoding)
    data = _bytes(msg.data)
    if enc not in ("rgb8", "bgr8"):
        raise RocsError(f"{where}: colour image encoding {enc!r}; expected rgb8 or bgr8")
    step = int(msg.step)
    if step < w * 3 or len(data) < step * h:
        raise RocsError(f"{where}: image of {w}x{h} {enc} holds {len(data)} bytes (step {step})")
    img = data[: step * h].reshape(h, step)[:, : w * 3].reshape(h, w, 3)
    return np.ascontiguousarray(img[..., ::-1] if enc == "bgr8" else img)


def decode_depth(msg, type_name: str, where: str) -> np.ndarray:
    """Depth in metres, float32, shape (h, w), 0 where the sensor returned nothing."""
    h, w = int(msg.height), int(msg.width)
    data = _bytes(msg.data)
    big = bool(msg.is_bigendian)
    if type_name == CLOUD:
        names = {str(f.name): int(f.offset) for f in msg.fields}
        if "z" not in names:
            raise RocsError(f"{where}: point cloud without a z field (fields: {', '.join(names)})")
        step, row = int(msg.point_step), int(msg.row_step)
        if h <= 1:
            raise RocsError(f"{where}: unorganised point cloud (height {h}); depth needs an organised cloud, one point per pixel")
        if len(data) < row * h:
            raise RocsError(f"{where}: cloud of {w}x{h} points holds {len(data)} bytes (row step {row})")
        rows = data[: row * h].reshape(h, row)[:, : w * step].reshape(h, w, step)
        z = rows[..., names["z"] : names["z"] + 4].copy().view(">f4" if big else "<f4")[..., 0].astype(np.float32)
        return np.where(np.isfinite(z) & (z > 0), z, 0.0).astype(np.float32)
    enc = str(msg.encoding)
    if enc == "32FC1":
        dtype, scale = (">f4" if big else "<f4"), 1.0
    elif enc in ("16UC1", "mono16"):
        dtype, scale = (">u2" if big else "<u2"), 0.001
    else:
        raise RocsError(f"{where}: depth image encoding {enc!r}; expected 32FC1 (metres) or 16UC1 (millimetres)")
    size = np.dtype(dtype).itemsize
    step = int(msg.step)
    if step < w * size or len(data) < step * h:
        raise RocsError(f"{where}: depth image of {w}x{h} {enc} holds {len(data)} bytes (step {step})")
    z = data[: step * h].reshape(h, step)[:, : w * size].copy().view(dtype).reshape(h, w)
    z = z.astype(np.float32) if scale == 1.0 else (z.astype(np.float64) * scale).astype(np.float32)
    return np.where(np.isfinite(z) & (z > 0), z, 0.0).astype(np.float32)


def decode_pose(pose_msg, where: str) -> np.ndarray:
    """world_from_camera, 4x4, from a PoseStamped or a row-major 4x4 Float64MultiArray."""
    if hasattr(pose_msg, "layout"):
        data = np.asarray(pose_msg.data, dtype=float)[int(pose_msg.layout.data_offset) :]
        if data.size != 16:
            raise RocsError(f"{where}: a pose matrix has 16 elements (row-major 4x4), got {data.size}")
        T = data.reshape(4, 4)
        if not np.allclose(T[3], [0, 0, 0, 1]) or not np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-6):
            raise RocsError(f"{where}: pose matrix is not a rigid transform: {T.tolist()}")
        return T
    p, q = pose_msg.pose.position, pose_msg.pose.orientation
    T = np.eye(4)
    T[:3, :3] = _rotation(float(q.x), float(q.y), float(q.z), float(q.w))
    T[:3, 3] = [float(p.x), float(p.y), float(p.z)]
    return T


def decode_camera(name: str, info, pose_msg, where: str) -> CameraModel:
    K = np.asarray(_field(info, "K", "k"), dtype=float)
    if K.size != 9 or K[0] <= 0 or K[4] <= 0:
        raise RocsError(f"{where}: camera_info without a usable intrinsic matrix K ({K.tolist()})")
    T = decode_pose(pose_msg, f"{where} pose")
    return CameraModel(name, int(info.width), int(info.height), float(K[0]), float(K[4]), float(K[2]), float(K[5]), T)


def decode_frame(name: str, rgb_msg, depth_msg, depth_type: str, info, pose_msg, stamp: float, where: str) -> RGBDFrame:
    cam = decode_camera(name, info, pose_msg, where)
    rgb = decode_rgb(rgb_msg, f"{where} rgb")
    depth = decode_depth(depth_msg, depth_type, f"{where} depth")
    if rgb.shape[:2] != depth.shape or depth.shape != (cam.height, cam.width):
        raise RocsError(f"{where}: rgb {rgb.shape[1]}x{rgb.shape[0]}, depth {depth.shape[1]}x{depth.shape[0]} and camera_info {cam.width}x{cam.height} disagree")
    return RGBDFrame(cam, rgb, depth, stamp)


def decode_joint_state(msg, where: str) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    names = tuple(str(n) for n in msg.name)
    pos = np.asarray(msg.position, dtype=float)
    eff = np.asarray(msg.effort, dtype=float)
    if len(pos) != len(names) or len(eff) != len(names):
        raise RocsError(f"{where}: joint state with {len(names)} names, {len(pos)} positions and {len(eff)} efforts (efforts are required)")
    return names, pos, eff


def joint_value(msg, joint: str, where: str) -> float:
    names = [str(n) for n in msg.name]
    if joint not in names:
        raise RocsError(f"{where}: joint state has no joint {joint!r} (it has {', '.join(names) or 'none'})")
    return float(np.asarray(msg.position, dtype=float)[names.index(joint)])
