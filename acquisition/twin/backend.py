"""The PyBullet twin as a :class:`acquisition.backend.Robot`.

Three parts, composed here: the simulator (:mod:`acquisition.twin.sim`, the only
``pybullet`` importer), the rig and its hardware (:mod:`acquisition.twin.rig`: arm,
cameras, ramp, scale) and the ground truth (:mod:`acquisition.twin.truth`). This module
places the catalog's objects at the stations, keeps time, adds sensor noise
(:mod:`acquisition.twin.sensors`) and tells the truth tracker what happens at the station
the object is at after every physics step. Physics runs headless at a fixed step; images
come from TinyRenderer.

Determinism: :meth:`TwinBackend.load` rebuilds the whole world for every instance and
saves its state; every experiment starts by restoring that state, and every random draw
comes from the generator of the experiment's seed. An (instance, repetition, experiment)
therefore gives the same numbers whatever ran before it and in whichever process.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable

import numpy as np

from acquisition.twin import rig as layout
from acquisition.twin.catalog import Catalog
from acquisition.twin.rig import Rig, RigParams
from acquisition.twin.sensors import degrade_depth, degrade_rgb
from acquisition.twin.shapes import ObjectModel, build_object, com_offset
from acquisition.twin.sim import Simulator
from acquisition.twin.truth import TruthTracker
from rocs.config import TwinConfig
from rocs.core.errors import RocsError
from rocs.core.observation import RGBDFrame

SLIP_DISPLACEMENT = 0.0005  # m on the ramp after which friction is kinetic
# m: the cavity marker is a printed sticker on the surface under it. Objects settle to
# within 0.02 mm of where they are placed, so a sticker's own thickness keeps it in front
# of that surface in the depth buffer; a thicker card would stand between the measured
# marker height and the cavity floor (2 mm was 0.05 of a plate's hollowness).
MARKER_LIFT = 0.0002
IK_STEPS = 3  # physics steps between joint targets of a tool motion
STATIONS = ("table", "press", "ramp", "scale")


def _quat_yaw(yaw: float) -> list[float]:
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


class TwinBackend:
    """The embedded RoCS set-up: a :class:`~acquisition.backend.Robot` with ground truth,
    timing and deferred capture.

    Args:
        catalog: the objects.
        cfg: twin parameters.
        rig: the rig's hardware (the default is the paper's set-up).
    """

    name = "twin"
    markers = {"reference": layout.REFERENCE_MARKER, "cavity": layout.CAVITY_MARKER, "ramp": layout.RAMP_MARKER}

    def __init__(self, catalog: Catalog, cfg: TwinConfig, rig: RigParams = RigParams()):
        self.catalog = catalog
        self.cfg = cfg
        self.sim = Simulator()
        self.p = self.sim.p
        self.rig = Rig(self.sim, cfg, rig)
        self.scale_resolution = rig.scale_resolution
        self.truth = TruthTracker()
        self.obj: ObjectModel | None = None
        self.instance: str | None = None
        self._state = None
        self._rng = np.random.default_rng(0)
        self._t = 0.0
        self._world_version = 0  # changes at every physics step and placement
        self._placement = 0  # changes at every placement
        self._station = ""
        self._after_step: Callable[[], None] | None = None
        self._ramp_ref = None
        self._hold_constraint = None
        self._slipping = False
        self.render_seconds = 0.0  # wall time spent rendering, for benchmarks

    @property
    def physics_seconds(self) -> float:
        """Wall time spent stepping physics so far, seconds (for benchmarks)."""
        return self.sim.physics_seconds

    # -- set-up ---------------------------------------------------------------------------

    def load(self, instance: str) -> None:
        """Build the world with ``instance`` in it (does nothing if it is already loaded)."""
        if instance == self.instance:
            return
        self._hold_constraint = None  # resetSimulation removes it
        cls_name, cls, spec = self.catalog.instance(instance)
        self.rig.build()
        self.obj = build_object(self.p, cls, spec, pad_stiffness=self.cfg.pad_stiffness, damping_time=self.cfg.contact_damping_time)
        # The cap's joint needs no motor; the ramp and the arm are driven explicitly.
        self.rig.drive_ramp(0.0)
        self.rig.solve_press_line()
        self._state = self.sim.save_state()
        self.instance = instance

    def place(self, instance: str, repetition: int, seed: int, station: str) -> None:
        """Put ``instance`` at ``station`` (table, press, ramp, scale) with a seeded placement error."""
        self.load(instance)
        p, rig, obj = self.p, self.rig, self.obj
        if self._hold_constraint is not None:
            p.removeConstraint(self._hold_constraint)
            self._hold_constraint = None
        self.sim.restore_state(self._state)
        # Saved states hold poses and velocities, not dynamics parameters: undo the slip.
        p.changeDynamics(obj.body, -1, lateralFriction=obj.spec.friction)
        self._rng = np.random.default_rng(seed)
        self._t = 0.0
        self._world_version += 1
        self._placement += 1
        self._station = station
        self.truth.placed()
        self._ramp_ref = None
        rig.clear_scale()
        dx, dy = self._rng.normal(0.0, self.cfg.placement_sigma, 2)
        yaw = float(self._rng.normal(0.0, self.cfg.placement_yaw_sigma))
        rig.drive_ramp(0.0)
        p.resetJointState(rig.ramp, 0, 0.0, 0.0)
        self._park_cavity_marker()
        if station == "table":
            base = np.array([dx, dy, 0.0])
        elif station == "press":
            base = np.array([layout.PRESS_XY[0] + dx, layout.PRESS_XY[1] + dy, 0.0])
        elif station == "ramp":
            hx, hy, hz = layout.RAMP_HINGE
            base = np.array([hx + dx, hy + layout.RAMP_OBJECT_AT + dy, hz])
        elif station == "scale":
            base = np.array([layout.SCALE_XY[0] + dx, layout.SCALE_XY[1] + dy, layout.SCALE_TOP])
        else:
            raise RocsError(f"unknown station {station!r}; expected {', '.join(STATIONS[:-1])} or {STATIONS[-1]}")
        self._after_step = {"press": self._pressing, "ramp": self._on_ramp, "scale": self._on_scale}.get(station)
        self._put_object(base, yaw)
        self._home_arm()
        if station == "press":
            # Under the press, Bullet's soft cap contact kicks light objects sideways, which
            # the table's friction (loaded by the press force) prevents on a real rig; the
            # object is held where it stands instead. Vertical compliance is the cap's.
            pos, orn = self.sim.base_pose(obj.body)
            self._hold_constraint = p.createConstraint(obj.body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], pos, childFrameOrientation=orn)
        if station == "table":
            self.truth.on_table(obj, yaw)
            marker_at = base + np.array([0, 0, obj.marker_height + MARKER_LIFT])
            p.resetBasePositionAndOrientation(rig.cavity_marker, marker_at.tolist(), _quat_yaw(yaw))

    def _put_object(self, footprint: np.ndarray, yaw: float) -> None:
        q = _quat_yaw(yaw)
        R = self.sim.rotation(q)
        com = footprint + R @ com_offset(self.obj) + np.array([0.0, 0.0, 0.0003])
        self.p.resetBasePositionAndOrientation(self.obj.body, com.tolist(), q)
        self.p.resetBaseVelocity(self.obj.body, [0, 0, 0], [0, 0, 0])

    def _park_cavity_marker(self) -> None:
        self.p.resetBasePositionAndOrientation(self.rig.cavity_marker, [0, 0, -3], [0, 0, 0, 1])

    def _home_arm(self) -> None:
        """Put the arm in its ready pose: plate level, its face at the ready height above
        the press station, motors holding there."""
        ready = self.rig.params.ready_height
        q = self.rig.press_joints(ready)
        self.rig.set_arm(q)
        self.rig.hold(q)
        self._q_target = q
        self._z_target = ready

    # -- time -----------------------------------------------------------------------------

    def _step(self) -> None:
        self.sim.step()
        self._t += self.cfg.timestep
        self._world_version += 1
        if self._after_step is not None:
            self._after_step()

    def _on_scale(self) -> None:
        self.rig.sample_scale(self.obj.body)

    def _pressing(self) -> None:
        force = self.sim.normal_force(self.rig.arm, self.obj.body, self.rig.plate_link, self.obj.cap_link)
        self.truth.pressed(force, self.tool_height, self.obj.spec.stiffness, self.cfg.pad_stiffness)

    def _on_ramp(self) -> None:
        """The object's motion relative to the ramp: static friction gives way to kinetic
        once it has slipped; the truth tracker watches for the onset."""
        # Watched until the onset only, as the identification of the catalog assumed: an
        # object that tips before it slips keeps its static friction.
        if self.truth.onset_seen:
            return
        sim, body = self.sim, self.obj.body
        pos, orn = sim.base_pose(body)
        link = sim.link_state(self.rig.ramp, 0)
        inv_pos, inv_orn = self.p.invertTransform(link.position, link.orientation)
        rel_pos, rel_orn = self.p.multiplyTransforms(inv_pos, inv_orn, pos, orn)
        up = sim.rotation(rel_orn)[:, 2]
        if self._ramp_ref is None:
            self._ramp_ref = np.asarray(rel_pos)
            self._slipping = False
            return
        moved = float(np.linalg.norm(np.asarray(rel_pos) - self._ramp_ref))
        tilt = math.acos(min(1.0, abs(float(up[2]))))  # of the object's axis from the ramp normal
        if not self._slipping and moved > SLIP_DISPLACEMENT and self.obj.shape != "ball":
            # Static friction is broken: from now on the object slides on kinetic friction.
            spec = self.obj.spec
            self.p.changeDynamics(body, -1, lateralFriction=spec.friction * spec.kinetic_ratio)
            self._slipping = True
        self.truth.on_ramp(moved, tilt, self.ramp_angle, rolls=self.obj.shape == "ball")

    def _steps(self, duration: float) -> int:
        return max(1, int(round(duration / self.cfg.timestep)))

    def wait(self, duration: float) -> None:
        """Let ``duration`` seconds pass with every actuator holding (0 does nothing)."""
        if duration <= 0:
            return
        for _ in range(self._steps(duration)):
            self._step()

    def time(self) -> float:
        return self._t

    # -- sensors --------------------------------------------------------------------------

    def capture(self, camera: str) -> RGBDFrame:
        """One RGB-D frame from ``"side"``, ``"top"`` or ``"ramp"``, with sensor noise."""
        return self._image(self.rig.camera(camera), camera, self._rng, self._t)

    def _image(self, cam, camera: str, rng: np.random.Generator, stamp: float) -> RGBDFrame:
        oracle = camera == "top" and self._station == "table"
        t0 = _time.perf_counter()
        rgb, depth, seg = self.rig.render(cam, segmentation=oracle)
        self.render_seconds += _time.perf_counter() - t0
        if oracle:
            # A marker lying on the object is part of what the top camera sees of it.
            self.truth.top_view(depth, (seg == self.obj.body) | (seg == self.rig.cavity_marker), cam)
        noise = self.cfg.depth_noise
        return RGBDFrame(cam, degrade_rgb(rgb, noise, rng), degrade_depth(depth, cam.fx, noise, rng), stamp)

    def capture_later(self, camera: str) -> Callable[[], RGBDFrame]:
        """Note what ``camera`` sees now; return a function that images it when called.

        Rendering is most of the twin's cost, and a controller that watches a stream
        looks at few of its frames (:func:`acquisition.experiments.roughness`). The note
        holds the poses of what moves (the object, the ramp, the arm), the camera's pose
        and a seed for the sensor noise, so a frame imaged later is the render
        :meth:`capture` would have made at the time, with its own noise draw. Imaging a
        past frame puts the world back afterwards, to floating-point rounding (so a
        controller images past frames once it has stopped moving things). Frames must be
        imaged before the next placement.
        """
        cam = self.rig.camera(camera)
        noted = (self._world_version, self._placement, self._pose(), int(self._rng.integers(2**63)), self._t)

        def image() -> RGBDFrame:
            version, placement, pose, noise_seed, stamp = noted
            if placement != self._placement:
                raise RocsError("a noted twin frame must be imaged before the next placement")
            rng = np.random.default_rng(noise_seed)
            if version == self._world_version:
                return self._image(cam, camera, rng, stamp)
            now = self._pose()
            self._set_pose(pose)
            try:
                return self._image(cam, camera, rng, stamp)
            finally:
                self._set_pose(now)

        return image

    def _pose(self) -> tuple:
        """The state of what moves in an experiment: object base, ramp and arm joints."""
        sim, rig, body = self.sim, self.rig, self.obj.body
        joints = [(rig.ramp, 0)] + [(rig.arm, j) for j in rig.arm_joints]
        return (sim.base_pose(body), sim.base_velocity(body), [(b, j, sim.joint_state(b, j)) for b, j in joints])

    def _set_pose(self, pose: tuple) -> None:
        p, body = self.p, self.obj.body
        (pos, orn), (lin, ang), joints = pose
        p.resetBasePositionAndOrientation(body, pos, orn)
        p.resetBaseVelocity(body, lin, ang)
        for b, j, state in joints:
            p.resetJointState(b, j, state.position, state.velocity)

    def joint_state(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """Arm joint names, positions (rad) and external efforts (N m): the rig's
        external-torque estimate (:meth:`acquisition.twin.rig.Rig.arm_efforts`) plus
        sensor noise."""
        q, external = self.rig.arm_efforts()
        effort = external + self._rng.normal(0.0, self.cfg.effort_noise, len(q))
        return self.rig.arm_joint_names, q, effort

    def tool_height(self) -> float:
        """Height of the plate's face by forward kinematics of the measured joints, metres
        (the plate facing's compression is invisible to it, as on a real arm)."""
        return self.rig.tool_height()

    def read_scale(self) -> float:
        """One scale reading from the contact forces on the platform, kg, at the scale's
        resolution (:meth:`acquisition.twin.rig.Rig.read_scale`)."""
        reading = self.rig.read_scale()
        if self._station == "scale":
            self.truth.weighed(self.obj.spec.mass)
        return reading

    def ramp_angle(self) -> float:
        """The ramp joint's angle, radians."""
        return self.rig.ramp_angle()

    # -- actuators ------------------------------------------------------------------------

    def move_tool(self, z: float, duration: float) -> None:
        """Move the plate face, level, to height ``z`` above the press station over
        ``duration`` seconds along a straight vertical line (a joint target on the solved
        press line every ``IK_STEPS`` physics steps, targets interpolated between,
        PyBullet's position control)."""
        n = self._steps(duration)
        z0 = self._z_target
        done = 0
        while done < n:
            chunk = min(IK_STEPS, n - done)
            zk = z0 + (z - z0) * (done + chunk) / n
            q = self.rig.press_joints(zk)
            q0 = self._q_target
            for k in range(chunk):
                self.rig.hold(q0 + (q - q0) * (k + 1) / chunk)
                self._step()
            self._q_target = q
            done += chunk
        self._z_target = z

    def set_ramp(self, angle: float, duration: float) -> None:
        """Turn the ramp joint to ``angle`` radians at a constant rate over ``duration`` s."""
        n = self._steps(duration)
        rate = (angle - self.ramp_angle()) / (n * self.cfg.timestep)
        self.rig.drive_ramp(rate)
        for _ in range(n):
            self._step()
        self.rig.drive_ramp(0.0)

    # -- ground truth ---------------------------------------------------------------------

    def ground_truth(self) -> dict[str, float]:
        """What the last experiment's extractor should find, by quantity name (the list
        is in :mod:`acquisition.twin.truth`)."""
        return self.truth.values()

    def close(self) -> None:
        self.sim.close()
        self.rig.close()
