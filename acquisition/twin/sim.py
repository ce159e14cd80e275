"""The physics engine behind the twin: the one module that imports ``pybullet``.

A :class:`Simulator` is one headless (``DIRECT``) PyBullet client. The rig and the objects
are built through its client (:attr:`Simulator.p`, used for the engine's creation and
control calls, which take arguments and return ids); every query whose answer PyBullet
gives as a bare tuple is answered here with named values (:class:`ContactPoint`,
:class:`LinkState`, :class:`JointState`), so that no other module indexes PyBullet's
results. Rendering, stepping (timed, for benchmarks) and saved states are here too.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@contextlib.contextmanager
def quiet_stdout():
    """Silence the C library's banner ("argv[0]=") that would mix with a command's output."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


with quiet_stdout():  # pybullet prints its build time when first imported
    import pybullet
import pybullet_data
from pybullet_utils.bullet_client import BulletClient

from rocs.core.observation import CameraModel

GRAVITY = 9.81  # m/s^2
_NORMAL_FORCE = 9  # the normal force's place in a getContactPoints tuple
NEAR, FAR = 0.02, 4.0  # m: the renderer's clipping planes
PyBulletError = pybullet.error


def data_path() -> Path:
    """The directory of the models that come with PyBullet (``pybullet_data``)."""
    return Path(pybullet_data.getDataPath())


@dataclass(frozen=True)
class ContactPoint:
    """One contact point between two bodies after a step.

    Attributes:
        body_a, body_b: the bodies' ids; link_a, link_b: their links (-1: the base).
        position_on_a, position_on_b: world positions, metres.
        normal_on_b: contact normal on ``body_b``, pointing towards ``body_a``.
        distance: signed separation, metres (negative: penetration).
        normal_force: the normal force the solver applied in the last step, newtons.
    """

    body_a: int
    body_b: int
    link_a: int
    link_b: int
    position_on_a: tuple[float, float, float]
    position_on_b: tuple[float, float, float]
    normal_on_b: tuple[float, float, float]
    distance: float
    normal_force: float


@dataclass(frozen=True)
class LinkState:
    """A link's frame in the world (forward kinematics of the current joint positions).

    Attributes:
        position: the link frame's origin, metres, shape (3,).
        orientation: its quaternion (x, y, z, w).
    """

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]


@dataclass(frozen=True)
class JointState:
    """One joint's state.

    Attributes:
        position: radians (metres for a prismatic joint).
        velocity: rad/s (m/s).
        applied_effort: the motor torque (force) applied in the last step, N m (N).
    """

    position: float
    velocity: float
    applied_effort: float


class _Client(BulletClient):
    """pybullet_utils' client, binding each pybullet function to the client once.

    ``BulletClient`` builds a new ``functools.partial`` (and inspects the function) on
    every attribute access; the twin makes about 2x10^4 calls per observation, where that
    was 5 % of the time. Keeping the first binding in the instance makes later accesses
    plain attribute lookups.
    """

    def __getattr__(self, name):
        attribute = super().__getattr__(name)
        if callable(attribute) and name != "disconnect":
            self.__dict__[name] = attribute
        return attribute


class Simulator:
    """One headless PyBullet client.

    Attributes:
        p: the client, for building bodies and driving their motors.
        physics_seconds: wall time spent stepping so far, seconds (for benchmarks).
    """

    def __init__(self) -> None:
        with quiet_stdout():
            self.p = _Client(connection_mode=pybullet.DIRECT)
        self.physics_seconds = 0.0

    def reset(self, timestep: float, solver_iterations: int) -> None:
        """Empty the world: gravity down, a fixed step of ``timestep`` seconds, and
        deterministic contact pairs (the same world steps the same way every time)."""
        p = self.p
        p.resetSimulation()
        p.setGravity(0, 0, -GRAVITY)
        p.setPhysicsEngineParameter(fixedTimeStep=timestep, numSolverIterations=solver_iterations, deterministicOverlappingPairs=1, numSubSteps=0)

    def step(self) -> None:
        """Advance the world by one fixed step."""
        t0 = _time.perf_counter()
        self.p.stepSimulation()
        self.physics_seconds += _time.perf_counter() - t0

    # -- queries with named answers ---------------------------------------------------------

    def contact_points(self, body_a: int, body_b: int, link_a: int | None = None, link_b: int | None = None) -> list[ContactPoint]:
        """The contact points between two bodies (or two of their links) after the last step."""
        if link_a is None:
            raw = self.p.getContactPoints(body_a, body_b)
        else:
            raw = self.p.getContactPoints(body_a, body_b, link_a, link_b)
        return [ContactPoint(c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9]) for c in raw]

    def normal_force(self, body_a: int, body_b: int, link_a: int | None = None, link_b: int | None = None) -> float:
        """The summed normal force between two bodies (or links), newtons."""
        # Asked after every physics step under the press and on the scale: summed from
        # PyBullet's tuples, without a ContactPoint for each (the same sum, in the same order).
        if link_a is None:
            raw = self.p.getContactPoints(body_a, body_b)
        else:
            raw = self.p.getContactPoints(body_a, body_b, link_a, link_b)
        return sum(c[_NORMAL_FORCE] for c in raw)

    def link_state(self, body: int, link: int) -> LinkState:
        """A link's world frame by forward kinematics of the current joint positions."""
        state = self.p.getLinkState(body, link, computeForwardKinematics=True)
        return LinkState(state[4], state[5])

    def joint_state(self, body: int, joint: int) -> JointState:
        s = self.p.getJointState(body, joint)
        return JointState(s[0], s[1], s[3])

    def joint_states(self, body: int, joints: list[int]) -> list[JointState]:
        return [JointState(s[0], s[1], s[3]) for s in self.p.getJointStates(body, joints)]

    def joint_names(self, body: int, joints: list[int]) -> tuple[str, ...]:
        return tuple(self.p.getJointInfo(body, j)[1].decode() for j in joints)

    def link_index(self, body: int, name: str) -> int:
        """The index of the link called ``name`` (a link's index is its parent joint's)."""
        for j in range(self.p.getNumJoints(body)):
            if self.p.getJointInfo(body, j)[12].decode() == name:
                return j
        raise KeyError(name)

    def revolute_joints(self, body: int) -> list[int]:
        p = self.p
        return [j for j in range(p.getNumJoints(body)) if p.getJointInfo(body, j)[2] == p.JOINT_REVOLUTE]

    def base_pose(self, body: int) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """A body's base position (metres) and orientation (quaternion)."""
        return self.p.getBasePositionAndOrientation(body)

    def base_velocity(self, body: int) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """A body's base linear (m/s) and angular (rad/s) velocity."""
        return self.p.getBaseVelocity(body)

    def rotation(self, quaternion) -> np.ndarray:
        """The 3x3 rotation matrix of a quaternion (x, y, z, w)."""
        return np.array(self.p.getMatrixFromQuaternion(quaternion)).reshape(3, 3)

    def z_axis_z(self, quaternion) -> float:
        """The z component of the rotated z axis, ``rotation(quaternion)[2, 2]``, without
        building the matrix (asked after every step on the ramp)."""
        return self.p.getMatrixFromQuaternion(quaternion)[8]

    def pose_in_link(self, body: int, frame_body: int, frame_link: int) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """A body's base pose in the frame of another body's link (forward kinematics of
        its current joint positions): position (metres) and orientation (quaternion)."""
        p = self.p
        pos, orn = p.getBasePositionAndOrientation(body)
        link = p.getLinkState(frame_body, frame_link, computeForwardKinematics=True)
        inv_pos, inv_orn = p.invertTransform(link[4], link[5])
        return p.multiplyTransforms(inv_pos, inv_orn, pos, orn)

    # -- states -----------------------------------------------------------------------------

    def save_state(self) -> int:
        return self.p.saveState()

    def restore_state(self, state: int) -> None:
        self.p.restoreState(state)

    # -- rendering --------------------------------------------------------------------------

    def render(self, cam: CameraModel, segmentation: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Render a perfect image with TinyRenderer.

        Returns:
            ``(rgb, depth, seg)``: rgb shape (h, w, 3) uint8; depth shape (h, w) float64
            metres along the optical axis, 0 for background; seg shape (h, w) int32 body
            ids (-1 background) when ``segmentation``, else None.
        """
        p = self.p
        T = cam.world_from_camera
        eye = T[:3, 3]
        view = p.computeViewMatrix(eye.tolist(), (eye + T[:3, 2]).tolist(), (-T[:3, 1]).tolist())
        fov = math.degrees(2 * math.atan((cam.height / 2) / cam.fy))
        proj = p.computeProjectionMatrixFOV(fov, cam.width / cam.height, NEAR, FAR)
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        _, _, rgba, zbuf, seg = p.getCameraImage(
            cam.width, cam.height, view, proj, renderer=p.ER_TINY_RENDERER, flags=flags, shadow=0, lightDirection=[0.4, -0.3, 1.0]
        )
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(cam.height, cam.width, 4)
        # FAR NEAR / (FAR - (FAR - NEAR) zbuf), in place on one float64 copy of the buffer.
        depth = np.array(zbuf, dtype=np.float64).reshape(cam.height, cam.width)
        background = depth >= 1.0
        depth *= FAR - NEAR
        np.subtract(FAR, depth, out=depth)
        np.divide(FAR * NEAR, depth, out=depth)
        depth[background] = 0.0
        segm = np.asarray(seg, dtype=np.int32).reshape(cam.height, cam.width) if segmentation else None
        return np.ascontiguousarray(rgba[..., :3]), depth, segm

    def close(self) -> None:
        try:
            self.p.disconnect()
        except PyBulletError:
            pass
