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
from dataclasses import dataclass

import cv2
import numpy as np

from acquisition.twin import rig as layout
from acquisition.twin.catalog import Catalog
from acquisition.twin.rig import Rig, RigParams
from acquisition.twin.sensors import degrade_depth, degrade_rgb
from acquisition.twin.shapes import ObjectModel, build_object, cap_contact_stiffness, com_offset
from acquisition.twin.sim import Simulator
from acquisition.twin import variation as var
from acquisition.twin.truth import TruthTracker
from acquisition.twin.variation import TwinVariation
from rocs.config import TwinConfig
from rocs.core.errors import RocsError
from rocs.core.observation import RGBDFrame

SLIP_DISPLACEMENT = 0.0005  # m on the ramp after which friction is kinetic
# m above the table top from which a pixel is the object's: TinyRenderer's depth buffer puts
# the table top up to 1.8 mm above 0 at 1 m, and an object's own error must leave the
# table beside it alone (at 1 mm the side view's ripple lifted table pixels into the object).
ABOVE_TABLE = 0.004
# m: the cavity marker is a printed sticker on the surface under it. Objects settle to
# within 0.02 mm of where they are placed, so a sticker's own thickness keeps it in front
# of that surface in the depth buffer; a thicker card would stand between the measured
# marker height and the cavity floor (2 mm was 0.05 of a plate's hollowness).
MARKER_LIFT = 0.0002
IK_STEPS = 3  # physics steps between joint targets of a tool motion
STATIONS = ("table", "press", "ramp", "scale")


def _quat_yaw(yaw: float) -> list[float]:
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


@dataclass
class _World:
    """One simulator with the rig and the loaded object built in it, and the state saved
    after building them."""

    sim: Simulator
    rig: Rig
    obj: ObjectModel | None = None
    state: int | None = None


class TwinBackend:
    """The embedded RoCS set-up: a :class:`~acquisition.backend.Robot` with ground truth,
    timing and deferred capture.

    Args:
        catalog: the objects.
        cfg: twin parameters.
        rig: the rig's hardware (the default is the paper's set-up).
        variation: what varies from one repetition to the next besides placement and
            pixel noise (:mod:`acquisition.twin.variation`); None: nothing more.
        arm_at_press_only: simulate the arm only while the object is at the press station.
            The stations other than the press then have a world of their own, built alike
            without the arm, and the arm (:meth:`joint_state`, :meth:`tool_height`,
            :meth:`move_tool`) answers at the press only. Nothing they measure changes:
            the arm stands out of every camera's view and touches nothing but the object's
            cap, PyBullet solves each simulation island on its own (its solver's minimum
            batch size is 0), and an object away from the press shares no island with the
            arm; but stepping the arm's seven motors was two thirds of every physics step
            on the ramp, the scale and the table.
    """

    name = "twin"
    markers = {"reference": layout.REFERENCE_MARKER, "cavity": layout.CAVITY_MARKER, "ramp": layout.RAMP_MARKER}

    def __init__(
        self, catalog: Catalog, cfg: TwinConfig, rig: RigParams = RigParams(), variation: TwinVariation | None = None, *, arm_at_press_only: bool = False
    ):
        self.catalog = catalog
        self.variation = variation
        self.cfg = cfg
        press = Simulator()
        self._press_world = _World(press, Rig(press, cfg, rig))
        if arm_at_press_only:
            free = Simulator()
            self._free_world = _World(free, Rig(free, cfg, rig, with_arm=False))
        else:
            self._free_world = self._press_world
        self._use(self._press_world)
        self.scale_resolution = rig.scale_resolution
        self.truth = TruthTracker()
        self.instance: str | None = None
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
        self._class = ""
        self._seed = 0
        self._captures = 0  # captures noted in this placement: the index of a capture's draws
        self._base = np.zeros(3)
        self._friction = 0.0  # the placement's static friction
        self._stiffness = 0.0  # the placement's top stiffness, N/m

    @property
    def physics_seconds(self) -> float:
        """Wall time spent stepping physics so far, seconds (for benchmarks)."""
        return sum(world.sim.physics_seconds for world in self._worlds())

    def _worlds(self) -> list[_World]:
        """The press's world, then the other stations' when they have one of their own."""
        return [self._press_world] if self._free_world is self._press_world else [self._press_world, self._free_world]

    def _use(self, world: _World) -> None:
        """Make ``world`` the one that steps, renders and is asked (``sim``, ``p``, ``rig``, ``obj``)."""
        self._world = world
        self.sim, self.p, self.rig, self.obj = world.sim, world.sim.p, world.rig, world.obj

    # -- set-up ---------------------------------------------------------------------------

    def load(self, instance: str) -> None:
        """Build the world with ``instance`` in it (does nothing if it is already loaded)."""
        if instance == self.instance:
            return
        self._hold_constraint = None  # resetSimulation removes it
        cls_name, cls, spec = self.catalog.instance(instance)
        self._class = cls_name
        model = None
        for world in self._worlds():
            world.rig.build()
            model = build_object(world.sim.p, cls, spec, pad_stiffness=self.cfg.pad_stiffness, damping_time=self.cfg.contact_damping_time, like=model)
            world.obj = model
            # The cap's joint needs no motor; the ramp and the arm are driven explicitly.
            world.rig.drive_ramp(0.0)
            if world.rig.with_arm:
                world.rig.solve_press_line()
            world.state = world.sim.save_state()
        self._use(self._press_world)
        self.instance = instance

    def place(self, instance: str, repetition: int, seed: int, station: str) -> None:
        """Put ``instance`` at ``station`` (table, press, ramp, scale) with a seeded placement error."""
        self.load(instance)
        if self._hold_constraint is not None:
            self._press_world.sim.p.removeConstraint(self._hold_constraint)
            self._hold_constraint = None
        self._use(self._press_world if station == "press" else self._free_world)
        p, rig, obj = self.p, self.rig, self.obj
        self.sim.restore_state(self._world.state)
        # Saved states hold poses and velocities, not dynamics parameters: undo the slip.
        p.changeDynamics(obj.body, -1, lateralFriction=obj.spec.friction)
        self._friction, self._stiffness = obj.spec.friction, obj.spec.stiffness
        self._seed, self._captures = seed, 0
        if self.variation is not None:
            self._vary_contacts(seed)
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
        self._base = base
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

    def _vary_contacts(self, seed: int) -> None:
        """This placement's friction and top stiffness (:class:`~acquisition.twin.variation.ClassVariation`)."""
        p, obj, cv = self.p, self.obj, self.variation.of(self._class)
        spec = obj.spec
        if cv.friction_sigma > 0:
            f = var.lognormal_factor(cv.friction_sigma, var.generator(seed, var.SOURCE_FRICTION))
            self._friction = spec.friction * f
            p.changeDynamics(obj.body, -1, lateralFriction=self._friction, rollingFriction=spec.rolling_friction * f)
        if cv.stiffness_sigma > 0:
            self._stiffness = spec.stiffness * var.lognormal_factor(cv.stiffness_sigma, var.generator(seed, var.SOURCE_STIFFNESS))
        # Set at every placement (a saved state holds no dynamics): the last one's may differ.
        k = cap_contact_stiffness(self._stiffness, self.cfg.pad_stiffness)
        p.changeDynamics(obj.body, obj.cap_link, contactStiffness=k, contactDamping=k * self.cfg.contact_damping_time)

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
        the press station, motors holding there (in a world with the arm)."""
        if self.rig.arm is None:
            return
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
        self.truth.pressed(force, self.tool_height, self._stiffness, self.cfg.pad_stiffness)

    def _on_ramp(self) -> None:
        """The object's motion relative to the ramp: static friction gives way to kinetic
        once it has slipped; the truth tracker watches for the onset."""
        # Watched until the onset only, as the identification of the catalog assumed: an
        # object that tips before it slips keeps its static friction.
        if self.truth.onset_seen:
            return
        sim, body = self.sim, self.obj.body
        rel_pos, rel_orn = sim.pose_in_link(body, self.rig.ramp, 0)
        if self._ramp_ref is None:
            self._ramp_ref = np.asarray(rel_pos)
            self._slipping = False
            return
        offset = np.subtract(rel_pos, self._ramp_ref)
        moved = math.sqrt(offset.dot(offset))  # np.linalg.norm's own sum, without its checks
        tilt = math.acos(min(1.0, abs(sim.z_axis_z(rel_orn))))  # of the object's axis from the ramp normal
        if not self._slipping and moved > SLIP_DISPLACEMENT and self.obj.shape != "ball":
            # Static friction is broken: from now on the object slides on kinetic friction.
            spec = self.obj.spec
            self.p.changeDynamics(body, -1, lateralFriction=self._friction * spec.kinetic_ratio)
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
        return self._image(self.rig.camera(camera), camera, self._rng, self._t, self._next_capture())

    def _next_capture(self) -> int:
        self._captures += 1
        return self._captures

    def _image(self, cam, camera: str, rng: np.random.Generator, stamp: float, index: int) -> RGBDFrame:
        oracle = camera in ("top", "side") and self._station == "table"
        t0 = _time.perf_counter()
        rgb, depth, seg = self.rig.render(cam, segmentation=oracle)
        self.render_seconds += _time.perf_counter() - t0
        if oracle:
            # A marker lying on the object is part of what the cameras see of it.
            self.truth.table_view(camera, depth, (seg == self.obj.body) | (seg == self.rig.cavity_marker), cam)
        if self.variation is not None:
            rgb, depth = self._vary_capture(rgb, depth, cam, camera, index)
        noise = self.cfg.depth_noise
        return RGBDFrame(cam, degrade_rgb(rgb, noise, rng), degrade_depth(depth, cam.fx, noise, rng), stamp)

    def _vary_capture(self, rgb: np.ndarray, depth: np.ndarray, cam, camera: str, index: int) -> tuple[np.ndarray, np.ndarray]:
        """The capture's exposure, correlated depth error, the object's own sources
        (:meth:`_vary_object`) and the foreground fattening (before pixel noise): ``rgb``
        (h, w, 3) uint8 and true ``depth`` (h, w) metres in, the same shapes out. The object's
        sources work on the window of the image the object can appear in, which keeps their
        cost to a few milliseconds."""
        v, seed = self.variation, self._seed
        if v.exposure_sigma > 0:
            gain = var.lognormal_factor(v.exposure_sigma, var.generator(seed, var.SOURCE_EXPOSURE, index))
            rgb = cv2.convertScaleAbs(rgb, alpha=gain)  # saturating, like the sensor
        varied = depth.copy()
        seen = depth > 0
        if v.depth_ripple > 0:
            ripple = var.smooth_field(depth.shape, v.ripple_cell, v.depth_ripple, var.generator(seed, var.SOURCE_RIPPLE, index))
            # In place where seen (the same additions as varied[seen] += ripple[seen], without
            # gathering and scattering the 3x10^5 pixels: 4.1 -> 1.1 ms a 640x480 view).
            np.add(varied, ripple, out=varied, where=seen)
        if self._station != "table" or camera not in ("side", "top"):
            return rgb, varied  # only the table's two cameras have their depth read
        self._vary_object(varied, depth, seen, cam, camera, index)
        # Last: the correlation window matches whatever depth the surfaces read.
        fattening = v.edge_fattening if camera in v.fattening_cameras else 0
        return rgb, var.fatten_foreground(varied, fattening, cam.fx * self.cfg.depth_noise.baseline, v.fattening_disparity)

    def _vary_object(self, varied: np.ndarray, depth: np.ndarray, seen: np.ndarray, cam, camera: str, index: int) -> None:
        """The object's own sources (in place on ``varied``): the side view's surface error
        and depth bias, the top view's multipath and glare."""
        v, cv, seed = self.variation, self.variation.of(self._class), self._seed
        side_ripple = camera == "side" and cv.side_ripple > 0
        side_offset = camera == "side" and cv.side_offset > 0
        multipath = None  # the multipath source's generator, when a patch interreflects in this capture
        if camera == "top" and cv.multipath_probability > 0:
            rng = var.generator(seed, var.SOURCE_MULTIPATH, index)
            multipath = rng if rng.random() < cv.multipath_probability else None
        if side_ripple or side_offset or multipath is not None:
            window, on_object = self._object_pixels(depth, cam)
            part = varied[window]
            shape = on_object.shape
            if side_ripple:
                field = var.smooth_field(shape, v.side_cell, cv.side_ripple, var.generator(seed, var.SOURCE_SURFACE, index))
                np.add(part, field, out=part, where=on_object)
            if side_offset:
                np.add(part, cv.side_offset * float(var.generator(seed, var.SOURCE_SIDE_OFFSET, index).standard_normal()), out=part, where=on_object)
            rows, cols = np.nonzero(on_object) if multipath is not None else ((), ())
            if len(rows):  # the patch centred on one of the object's pixels
                k = int(multipath.integers(len(rows)))
                length, width, _ = self.obj.extent
                radius = max(v.multipath_radius, v.multipath_share * 0.5 * math.hypot(length, width))
                patch = on_object & var.disk(shape, (cols[k], rows[k]), radius * cam.fx / depth[window][rows[k], cols[k]])
                field = var.smooth_field(shape, v.surface_cell, v.multipath_sigma, multipath)
                np.add(part, field, out=part, where=patch)
        if camera == "top" and cv.glare_probability > 0:
            rng = var.generator(seed, var.SOURCE_GLARE, index)
            if rng.random() < cv.glare_probability:
                marker, _ = self.sim.base_pose(self.rig.cavity_marker)
                centre = np.linalg.inv(cam.world_from_camera) @ np.array([*marker, 1.0])
                u = cam.cx + cam.fx * centre[0] / centre[2]
                w = cam.cy + cam.fy * centre[1] / centre[2]
                spot = seen & var.disk(depth.shape, (u, w), v.glare_radius * cam.fx / centre[2])
                # A wrong match lies behind the surface, by the magnitude of a normal draw.
                np.add(varied, abs(float(rng.standard_normal())) * v.glare_depth_error, out=varied, where=spot)

    def _object_pixels(self, depth: np.ndarray, cam) -> tuple[tuple[slice, slice], np.ndarray]:
        """Where the object is in a fixed camera's image, without a segmentation render:
        the window (rows, columns) its bounding box projects to, and in it the pixels whose
        back-projection lies above the table within its footprint's circumcircle around
        where it was put (shape of the window, bool)."""
        length, width, height = self.obj.extent
        reach = 0.5 * math.hypot(length, width) + 0.005
        T = cam.world_from_camera
        bx, by = self._base[0], self._base[1]
        corners = np.array([[bx + sx * reach, by + sy * reach, z, 1.0] for sx in (-1, 1) for sy in (-1, 1) for z in (0.0, height + 0.01)])
        in_camera = corners @ np.linalg.inv(T).T
        h, w = depth.shape
        if np.all(in_camera[:, 2] > 0.05):
            u = cam.cx + cam.fx * in_camera[:, 0] / in_camera[:, 2]
            v = cam.cy + cam.fy * in_camera[:, 1] / in_camera[:, 2]
            r0, r1 = max(0, int(v.min()) - 2), min(h, int(v.max()) + 3)
            c0, c1 = max(0, int(u.min()) - 2), min(w, int(u.max()) + 3)
        else:  # a corner behind the camera: the whole image
            r0, r1, c0, c1 = 0, h, 0, w
        window = (slice(r0, r1), slice(c0, c1))
        z = depth[window]
        uu = np.arange(c0, c1, dtype=np.float64)[None, :]
        vv = np.arange(r0, r1, dtype=np.float64)[:, None]
        x = (uu - cam.cx) / cam.fx * z
        y = (vv - cam.cy) / cam.fy * z
        wx = T[0, 0] * x + T[0, 1] * y + T[0, 2] * z + T[0, 3]
        wy = T[1, 0] * x + T[1, 1] * y + T[1, 2] * z + T[1, 3]
        wz = T[2, 0] * x + T[2, 1] * y + T[2, 2] * z + T[2, 3]
        near = (wx - bx) ** 2 + (wy - by) ** 2 <= reach**2
        return window, (z > 0) & (wz > ABOVE_TABLE) & near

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

        The ramp camera's pose is found when the frame is imaged, from the noted ramp
        joint: forward kinematics of the same joint position give the same pose, and most
        noted frames are never imaged.
        """
        fixed = self.rig.camera(camera) if camera != "ramp" else None
        noted = (self._world_version, self._placement, self._pose(), int(self._rng.integers(2**63)), self._t, self._next_capture())

        def image() -> RGBDFrame:
            version, placement, pose, noise_seed, stamp, index = noted
            if placement != self._placement:
                raise RocsError("a noted twin frame must be imaged before the next placement")
            rng = np.random.default_rng(noise_seed)
            if version == self._world_version:
                return self._image(fixed if fixed is not None else self.rig.camera(camera), camera, rng, stamp, index)
            now = self._pose()
            self._set_pose(pose)
            try:
                return self._image(fixed if fixed is not None else self.rig.camera(camera), camera, rng, stamp, index)
            finally:
                self._set_pose(now)

        return image

    def _pose(self) -> tuple:
        """The state of what moves in an experiment: object base, ramp and arm joints."""
        sim, rig, body = self.sim, self.rig, self.obj.body
        joints = [(rig.ramp, 0)] + [(rig.arm, j) for j in rig.arm_joints]  # no arm joints without the arm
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
        q, external = self._arm().arm_efforts()
        effort = external + self._rng.normal(0.0, self.cfg.effort_noise, len(q))
        return self.rig.arm_joint_names, q, effort

    def tool_height(self) -> float:
        """Height of the plate's face by forward kinematics of the measured joints, metres
        (the plate facing's compression is invisible to it, as on a real arm)."""
        return self._arm().tool_height()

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
        self._arm()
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

    def _arm(self) -> Rig:
        """The rig, when the world the object is in has the arm."""
        if self.rig.arm is None:
            raise RocsError(f"this twin simulates the arm at the press station only (arm_at_press_only), and the object is at the {self._station}")
        return self.rig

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
        for world in self._worlds():
            world.sim.close()
            world.rig.close()
