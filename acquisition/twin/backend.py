"""The PyBullet twin as a :class:`acquisition.backend.Backend`.

Physics runs headless (``DIRECT``) at a fixed step; images come from TinyRenderer and are
degraded by :mod:`acquisition.twin.sensors`. The twin also keeps the ground truth of what
it simulated (true extents, mass, cavity depth, deformation, motion onset, oracle
flatness) apart from the observations, so that the extractors can be checked against it.

Determinism: :meth:`TwinBackend.load` rebuilds the whole world for every instance and
saves its state; every experiment starts by restoring that state, and every random draw
comes from the generator of the experiment's seed. An (instance, repetition, experiment)
therefore gives the same numbers whatever ran before it and in whichever process.
"""

from __future__ import annotations

import math
import time as _time
from collections import deque
from collections.abc import Callable

import numpy as np

from rocs.core.observation import RGBDFrame
from acquisition.twin import scene as rig_mod
from acquisition.twin.catalog import Catalog
from acquisition.twin.scene import Scene
from acquisition.twin.sensors import degrade_depth, degrade_rgb, quantise_mass
from acquisition.twin.shapes import ObjectModel, build_object, com_offset, rendered_extent
from rocs.config import TwinConfig
from rocs.core.errors import RocsError

GRAVITY = 9.81
SCALE_RESOLUTION = 0.001  # kg: a kitchen scale showing whole grams
SCALE_FILTER_STEPS = 12  # physics steps a scale reading averages (0.05 s at 240 Hz)
ONSET_DISPLACEMENT = 0.002  # m an object must move on the ramp to count as moving
ONSET_MODES = {"slide": 0.0, "roll": 1.0, "tip": 2.0}
TIP_ROTATION = 0.05  # rad of rotation relative to the ramp that marks tipping
SLIP_DISPLACEMENT = 0.0005  # m on the ramp after which friction is kinetic
# m: the cavity marker is a printed sticker on the surface under it. Objects settle to
# within 0.02 mm of where they are placed, so a sticker's own thickness keeps it in front
# of that surface in the depth buffer; a thicker card would stand between the measured
# marker height and the cavity floor (2 mm was 0.05 of a plate's hollowness).
MARKER_LIFT = 0.0002
IK_STEPS = 3  # physics steps between joint targets of a tool motion
PRESS_LINE_STEP = 0.001  # m between the solved heights of the press line


def _quat_yaw(yaw: float) -> list[float]:
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


class TwinBackend:
    """The embedded RoCS set-up.

    Args:
        catalog: the objects.
        cfg: twin parameters.
    """

    name = "twin"
    scale_resolution = SCALE_RESOLUTION
    markers = {"reference": rig_mod.REFERENCE_MARKER, "cavity": rig_mod.CAVITY_MARKER, "ramp": rig_mod.RAMP_MARKER}

    def __init__(self, catalog: Catalog, cfg: TwinConfig):
        self.catalog = catalog
        self.cfg = cfg
        self.scene = Scene(cfg)
        self.p = self.scene.p
        self.rig = None
        self._arm_joint_names: tuple[str, ...] = ()
        self.obj: ObjectModel | None = None
        self.instance: str | None = None
        self._state = None
        self._rng = np.random.default_rng(0)
        self._t = 0.0
        self._world_version = 0  # changes at every physics step and placement
        self._placement = 0  # changes at every placement
        self._station = ""
        self._truth: dict[str, float] = {}
        self._ramp_ref = None
        self._hold_constraint = None
        self._slipping = False
        self._scale_forces: deque[float] = deque(maxlen=SCALE_FILTER_STEPS)
        self._press_line: tuple[np.ndarray, np.ndarray] | None = None
        self.physics_seconds = 0.0  # wall time spent in stepSimulation, for benchmarks
        self.render_seconds = 0.0  # wall time spent rendering

    # -- set-up ---------------------------------------------------------------------------

    def load(self, instance: str) -> None:
        """Build the world with ``instance`` in it (does nothing if it is already loaded)."""
        if instance == self.instance:
            return
        self._hold_constraint = None  # resetSimulation removes it
        cls_name, cls, spec = self.catalog.instance(instance)
        self.rig = self.scene.reset()
        self._arm_joint_names = tuple(self.p.getJointInfo(self.rig.arm, j)[1].decode() for j in self.rig.arm_joints)
        self.obj = build_object(self.p, cls, spec, pad_stiffness=self.cfg.pad_stiffness, damping_time=self.cfg.contact_damping_time)
        p = self.p
        # The cap's joint needs no motor; the ramp and the arm are driven explicitly.
        p.setJointMotorControl2(self.rig.ramp, 0, p.VELOCITY_CONTROL, targetVelocity=0, force=500)
        if self._press_line is None:
            self._press_line = self._solve_press_line()
        self._state = p.saveState()
        self.instance = instance

    def _solve_press_line(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles that hold the plate level at heights along the vertical line over
        the press station, every ``PRESS_LINE_STEP`` from the ready height down to the
        station: ``(heights ascending, shape (n,); angles, shape (n, joints))``.

        The arm and the line are the same in every world, so they are solved once per
        backend rather than at every control step (that was 0.07 s of every rigidity
        observation). Each height starts from the solution above it, so the table follows
        one smooth branch of the redundant arm; linear interpolation between 1 mm steps
        puts the plate within 1e-6 m of the line (``tests/twin``). Leaves the joints at 0,
        as the URDF loads them.
        """
        p, rig = self.p, self.rig
        x, y = rig_mod.PRESS_XY
        n = int(round(rig_mod.READY_HEIGHT / PRESS_LINE_STEP))
        heights = np.linspace(0.0, rig_mod.READY_HEIGHT, n + 1)
        q = self._ik(np.array([x, y, rig_mod.READY_HEIGHT]), reset_iterations=30)
        solutions = []
        for z in heights[::-1]:
            for _ in range(2):  # from the arm at the previous solution: the solver's start
                for j, qj in zip(rig.arm_joints, q):
                    p.resetJointState(rig.arm, j, qj, 0.0)
                q = self._ik(np.array([x, y, z]))
            solutions.append(q)
        for j in rig.arm_joints:
            p.resetJointState(rig.arm, j, 0.0, 0.0)
        return heights, np.array(solutions[::-1])

    def _press_joints(self, z: float) -> np.ndarray:
        """Joint angles that put the plate's face level at height ``z`` over the press
        station (interpolated on the solved press line)."""
        heights, angles = self._press_line
        if not heights[0] - 1e-9 <= z <= heights[-1] + 1e-9:
            raise RocsError(f"the press reaches heights 0 to {heights[-1]:.3f} m over its station, not {z:.4f} m")
        return np.array([np.interp(z, heights, angles[:, j]) for j in range(angles.shape[1])])

    def place(self, instance: str, repetition: int, seed: int, station: str) -> None:
        """Put ``instance`` at ``station`` (table, press, ramp, scale) with a seeded placement error."""
        self.load(instance)
        p, rig, obj = self.p, self.rig, self.obj
        if self._hold_constraint is not None:
            p.removeConstraint(self._hold_constraint)
            self._hold_constraint = None
        p.restoreState(self._state)
        # Saved states hold poses and velocities, not dynamics parameters: undo the slip.
        p.changeDynamics(obj.body, -1, lateralFriction=obj.spec.friction)
        self._rng = np.random.default_rng(seed)
        self._t = 0.0
        self._world_version += 1
        self._placement += 1
        self._station = station
        self._truth = {}
        self._ramp_ref = None
        self._scale_forces.clear()
        dx, dy = self._rng.normal(0.0, self.cfg.placement_sigma, 2)
        yaw = float(self._rng.normal(0.0, self.cfg.placement_yaw_sigma))
        p.setJointMotorControl2(rig.ramp, 0, p.VELOCITY_CONTROL, targetVelocity=0, force=500)
        p.resetJointState(rig.ramp, 0, 0.0, 0.0)
        self._park_cavity_marker()
        if station == "table":
            base = np.array([dx, dy, 0.0])
        elif station == "press":
            base = np.array([rig_mod.PRESS_XY[0] + dx, rig_mod.PRESS_XY[1] + dy, 0.0])
        elif station == "ramp":
            hx, hy, hz = rig_mod.RAMP_HINGE
            base = np.array([hx + dx, hy + rig_mod.RAMP_OBJECT_AT + dy, hz])
        elif station == "scale":
            base = np.array([rig_mod.SCALE_XY[0] + dx, rig_mod.SCALE_XY[1] + dy, rig_mod.SCALE_TOP])
        else:
            raise RocsError(f"unknown station {station!r}; expected table, press, ramp or scale")
        self._put_object(base, yaw)
        self._home_arm()
        if station == "press":
            # Under the press, Bullet's soft cap contact kicks light objects sideways, which
            # the table's friction (loaded by the press force) prevents on a real rig; the
            # object is held where it stands instead. Vertical compliance is the cap's.
            pos, orn = p.getBasePositionAndOrientation(obj.body)
            self._hold_constraint = p.createConstraint(obj.body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], pos, childFrameOrientation=orn)
        if station == "table":
            l, w, h = obj.extent
            along, across, _ = rendered_extent(obj.shape, obj.spec, yaw)
            self._truth.update(
                {"length": l, "width": w, "height": h, "yaw": yaw, "extent_along": along, "extent_across": across,
                 "cavity_depth": obj.cavity_depth, "mass": obj.spec.mass,
                 "capacity": obj.capacity * 1e6, "top_area": obj.top_area}
            )
            marker_at = base + np.array([0, 0, obj.marker_height + MARKER_LIFT])
            p.resetBasePositionAndOrientation(rig.cavity_marker, marker_at.tolist(), _quat_yaw(yaw))

    def _put_object(self, footprint: np.ndarray, yaw: float) -> None:
        p = self.p
        q = _quat_yaw(yaw)
        R = np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)
        com = footprint + R @ com_offset(self.obj) + np.array([0.0, 0.0, 0.0003])
        p.resetBasePositionAndOrientation(self.obj.body, com.tolist(), q)
        p.resetBaseVelocity(self.obj.body, [0, 0, 0], [0, 0, 0])

    def _park_cavity_marker(self) -> None:
        self.p.resetBasePositionAndOrientation(self.rig.cavity_marker, [0, 0, -3], [0, 0, 0, 1])

    def _home_arm(self) -> None:
        """Put the arm in its ready pose: plate level, its face ``READY_HEIGHT`` above the
        press station, motors holding there."""
        q = self._press_joints(rig_mod.READY_HEIGHT)
        p, rig = self.p, self.rig
        for j, qj in zip(rig.arm_joints, q):
            p.resetJointState(rig.arm, j, qj, 0.0)
        self._hold(q)
        self._q_target = q
        self._z_target = rig_mod.READY_HEIGHT

    def _ik(self, face: np.ndarray, reset_iterations: int = 0) -> np.ndarray:
        """Joint angles that put the plate's face centre at ``face`` with the plate level.

        With ``reset_iterations``, the arm is moved there kinematically and the solution
        refined from each new pose (used only to set up, never during a measurement)."""
        p, rig = self.p, self.rig
        target = face + np.array([0.0, 0.0, rig_mod.PLATE_THICKNESS])
        down = p.getQuaternionFromEuler([math.pi, 0.0, 0.0])
        rest = [0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]  # elbow up, wrist over the station
        lower = [-2.96, -2.09, -2.96, -2.09, -2.96, -2.09, -3.05]
        upper = [2.96, 2.09, 2.96, 2.09, 2.96, 2.09, 3.05]
        ranges = [u - l for l, u in zip(lower, upper)]
        precise = dict(maxNumIterations=200, residualThreshold=1e-8)
        if reset_iterations:
            # The null-space solve picks an elbow-up pose; plain solves then make it exact
            # (the null-space solver trades accuracy for the rest pose).
            kwargs = dict(lowerLimits=lower, upperLimits=upper, jointRanges=ranges, restPoses=rest, maxNumIterations=100)
            q = np.array(p.calculateInverseKinematics(rig.arm, rig.plate_link, target.tolist(), down, **kwargs))
            for _ in range(reset_iterations):
                for j, qj in zip(rig.arm_joints, q):
                    p.resetJointState(rig.arm, j, qj, 0.0)
                q = np.array(p.calculateInverseKinematics(rig.arm, rig.plate_link, target.tolist(), down, **precise))
            return q
        return np.array(p.calculateInverseKinematics(rig.arm, rig.plate_link, target.tolist(), down, **precise))

    def _hold(self, q: np.ndarray) -> None:
        p, rig = self.p, self.rig
        n = len(rig.arm_joints)
        p.setJointMotorControlArray(
            rig.arm, rig.arm_joints, p.POSITION_CONTROL, targetPositions=q.tolist(), forces=[300.0] * n, positionGains=[0.3] * n, velocityGains=[1.0] * n
        )

    # -- time -----------------------------------------------------------------------------

    def _step(self) -> None:
        t0 = _time.perf_counter()
        self.p.stepSimulation()
        self.physics_seconds += _time.perf_counter() - t0
        self._t += self.cfg.timestep
        self._world_version += 1
        if self._station == "scale":
            self._scale_forces.append(sum(c[9] for c in self.p.getContactPoints(self.rig.scale, self.obj.body)))
        elif self._station == "ramp":
            self._track_onset()
        elif self._station == "press":
            self._track_press()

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

    def _camera(self, camera: str):
        if camera == "side":
            return self.rig.side
        if camera == "top":
            return self.rig.top
        if camera == "ramp":
            return self.scene.ramp_camera()
        raise RocsError(f"the twin has no camera {camera!r}; it has side, top and ramp")

    def capture(self, camera: str) -> RGBDFrame:
        """One RGB-D frame from ``"side"``, ``"top"`` or ``"ramp"``, with sensor noise."""
        return self._image(self._camera(camera), camera, self._rng, self._t)

    def _image(self, cam, camera: str, rng: np.random.Generator, stamp: float) -> RGBDFrame:
        oracle = camera == "top" and self._station == "table"
        t0 = _time.perf_counter()
        rgb, depth, seg = self.scene.render(cam, segmentation=oracle)
        self.render_seconds += _time.perf_counter() - t0
        if oracle:
            # A marker lying on the object is part of what the top camera sees of it.
            seen = (seg == self.obj.body) | (seg == self.rig.cavity_marker)
            self._truth["oracle_flatness"] = oracle_flatness(depth, seen, cam)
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
        cam = self._camera(camera)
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
        p, rig, body = self.p, self.rig, self.obj.body
        joints = [(rig.ramp, 0)] + [(rig.arm, j) for j in rig.arm_joints]
        return (p.getBasePositionAndOrientation(body), p.getBaseVelocity(body), [(b, j, p.getJointState(b, j)[:2]) for b, j in joints])

    def _set_pose(self, pose: tuple) -> None:
        p, body = self.p, self.obj.body
        (pos, orn), (lin, ang), joints = pose
        p.resetBasePositionAndOrientation(body, pos, orn)
        p.resetBaseVelocity(body, lin, ang)
        for b, j, (q, qd) in joints:
            p.resetJointState(b, j, q, qd)

    def joint_state(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """Arm joint names, positions (rad) and external efforts (N m).

        The effort of each joint is the motor torque PyBullet applied in the last step
        minus the torque the arm's own model needs at its current state (gravity,
        Coriolis, no acceleration), plus sensor noise: the external-torque estimate an
        LBR iiwa's driver reports."""
        p, rig = self.p, self.rig
        states = p.getJointStates(rig.arm, rig.arm_joints)
        q = [s[0] for s in states]
        qd = [s[1] for s in states]
        applied = np.array([s[3] for s in states])
        model = np.array(p.calculateInverseDynamics(rig.arm, q, qd, [0.0] * len(q)))
        effort = applied - model + self._rng.normal(0.0, self.cfg.effort_noise, len(q))
        return self._arm_joint_names, np.array(q), effort

    def tool_height(self) -> float:
        """Height of the plate's face by forward kinematics of the measured joints, metres
        (the plate facing's compression is invisible to it, as on a real arm)."""
        p, rig = self.p, self.rig
        pos, orn = p.getLinkState(rig.arm, rig.plate_link, computeForwardKinematics=True)[4:6]
        R = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return float((np.asarray(pos) + R[:, 2] * rig_mod.PLATE_THICKNESS)[2])

    def read_scale(self) -> float:
        """One scale reading from the contact forces on the platform, kg, to 1 g.

        Like a kitchen scale's load cell filter, the reading averages the force over the
        last ``SCALE_FILTER_STEPS`` physics steps (the solver's contact force jitters from
        step to step by a few grams' worth)."""
        recent = list(self._scale_forces)
        force = float(np.mean(recent)) if recent else 0.0
        reading = quantise_mass(force / GRAVITY, SCALE_RESOLUTION)
        if self._station == "scale":
            self._truth["mass"] = self.obj.spec.mass
        return reading

    def ramp_angle(self) -> float:
        """The ramp joint's angle, radians."""
        return float(self.p.getJointState(self.rig.ramp, 0)[0])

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
            q = self._press_joints(zk)
            q0 = self._q_target
            for k in range(chunk):
                self._hold(q0 + (q - q0) * (k + 1) / chunk)
                self._step()
            self._q_target = q
            done += chunk
        self._z_target = z

    def set_ramp(self, angle: float, duration: float) -> None:
        """Turn the ramp joint to ``angle`` radians at a constant rate over ``duration`` s."""
        p = self.p
        n = self._steps(duration)
        rate = (angle - self.ramp_angle()) / (n * self.cfg.timestep)
        p.setJointMotorControl2(self.rig.ramp, 0, p.VELOCITY_CONTROL, targetVelocity=rate, force=500)
        for _ in range(n):
            self._step()
        p.setJointMotorControl2(self.rig.ramp, 0, p.VELOCITY_CONTROL, targetVelocity=0.0, force=500)

    # -- ground truth ---------------------------------------------------------------------

    def ground_truth(self) -> dict[str, float]:
        """What the last experiment's extractor should find, by quantity name.

        visual: length, width, height (m, of the rendered body, object frame; length along
        the side camera's view when yaw = 0), yaw (rad, about z, relative to that pose),
        extent_along, extent_across (m, the rendered body's extent along and across the side
        camera's view in its placed pose, yaw included), cavity_depth (m), capacity (ml, the
        cavity's volume below the rim), top_area (m², the outline of the top 2 cm),
        mass (kg), oracle_flatness; rigidity: deformation (m, the object's own, at the
        stop), pad_compression (m), press_force (N), contact_tool_z (m, plate height at
        first contact); roughness: onset_angle (rad, ramp angle when the object first
        moved 2 mm or turned relative to the ramp), onset_mode (0 slide, 1 roll, 2 tip);
        weight: mass (kg).
        """
        return dict(self._truth)

    def _track_press(self) -> None:
        p = self.p
        contacts = p.getContactPoints(self.rig.arm, self.obj.body, self.rig.plate_link, self.obj.cap_link)
        force = sum(c[9] for c in contacts)
        if force > 0 and "contact_tool_z" not in self._truth:
            self._truth["contact_tool_z"] = self.tool_height()
        self._truth["press_force"] = force
        self._truth["deformation"] = force / self.obj.spec.stiffness
        self._truth["pad_compression"] = force / self.cfg.pad_stiffness

    def _track_onset(self) -> None:
        if "onset_angle" in self._truth:
            return
        p = self.p
        pos, orn = p.getBasePositionAndOrientation(self.obj.body)
        lpos, lorn = p.getLinkState(self.rig.ramp, 0, computeForwardKinematics=True)[4:6]
        inv_pos, inv_orn = p.invertTransform(lpos, lorn)
        rel_pos, rel_orn = p.multiplyTransforms(inv_pos, inv_orn, pos, orn)
        up = np.array(p.getMatrixFromQuaternion(rel_orn)).reshape(3, 3)[:, 2]
        if self._ramp_ref is None:
            self._ramp_ref = np.asarray(rel_pos)
            self._slipping = False
            return
        moved = float(np.linalg.norm(np.asarray(rel_pos) - self._ramp_ref))
        tilt = math.acos(min(1.0, abs(float(up[2]))))  # of the object's axis from the ramp normal
        if not self._slipping and moved > SLIP_DISPLACEMENT and self.obj.shape != "ball":
            # Static friction is broken: from now on the object slides on kinetic friction.
            spec = self.obj.spec
            p.changeDynamics(self.obj.body, -1, lateralFriction=spec.friction * spec.kinetic_ratio)
            self._slipping = True
        if moved > ONSET_DISPLACEMENT or tilt > TIP_ROTATION:
            if self.obj.shape == "ball":
                mode = "roll"
            else:
                mode = "tip" if tilt > TIP_ROTATION else "slide"
            self._truth["onset_angle"] = self.ramp_angle()
            self._truth["onset_mode"] = ONSET_MODES[mode]

    def close(self) -> None:
        self.scene.close()


def _one_sided(pts: np.ndarray, mask: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel, the difference to the neighbour along ``axis`` (forward or backward) on
    the same surface: of the two neighbours on the object, the one nearer in height.

    A central difference across a depth edge (a tray's rim standing above its floor) joins
    two surfaces and tilts the normal of pixels whose own surface is level; at the finest
    scale of a noise-free render the nearer neighbour lies on the pixel's own surface.

    Returns:
        ``(difference, defined)``: shape (h, w, 3) and (h, w) bool.
    """
    fwd = np.zeros_like(pts)
    bwd = np.zeros_like(pts)
    ok_f = np.zeros(mask.shape, dtype=bool)
    ok_b = np.zeros(mask.shape, dtype=bool)
    if axis == 1:
        fwd[:, :-1] = pts[:, 1:] - pts[:, :-1]
        ok_f[:, :-1] = mask[:, 1:] & mask[:, :-1]
        bwd[:, 1:] = pts[:, 1:] - pts[:, :-1]
        ok_b[:, 1:] = mask[:, 1:] & mask[:, :-1]
    else:
        fwd[:-1] = pts[1:] - pts[:-1]
        ok_f[:-1] = mask[1:] & mask[:-1]
        bwd[1:] = pts[1:] - pts[:-1]
        ok_b[1:] = mask[1:] & mask[:-1]
    use_f = ok_f & (~ok_b | (np.abs(fwd[..., 2]) <= np.abs(bwd[..., 2])))
    return np.where(use_f[..., None], fwd, bwd), ok_f | ok_b


def oracle_flatness(
    depth: np.ndarray, mask: np.ndarray, cam, band: float = 0.02, max_tilt_deg: float = 10.0, agreement: float = 0.95
) -> float:
    """Flatness from a noise-free labelled top view: the paper's ``|plane points| / |object
    points|``, 0 when fewer than ``agreement`` of the plane points' normals agree.

    The object's points are the labelled pixels (what the top camera sees of the object,
    including a marker lying on it); the plane's points are those within ``band`` metres
    below the highest one (the top level, as the extractor's RANSAC band finds it), every
    one of them counted. Normals are per pixel from one-sided differences on the pixel's
    own surface (see :func:`_one_sided`); pixels without an object neighbour in a direction
    have no normal and are left out of the agreement test only.

    Args:
        depth: noise-free depth, shape (h, w), metres along the optical axis.
        mask: object pixels, shape (h, w), bool.
        cam: the top camera (``CameraModel``).
    """
    if mask.sum() < 10:
        return 0.0
    rows, cols = np.nonzero(mask)
    r0, r1 = max(rows.min() - 1, 0), min(rows.max() + 2, mask.shape[0])
    c0, c1 = max(cols.min() - 1, 0), min(cols.max() + 2, mask.shape[1])
    depth, mask = depth[r0:r1, c0:c1], mask[r0:r1, c0:c1]
    v, u = np.mgrid[r0:r1, c0:c1]
    x = (u - cam.cx) / cam.fx * depth
    y = (v - cam.cy) / cam.fy * depth
    T = cam.world_from_camera
    pts = np.stack([x, y, depth], axis=-1) @ T[:3, :3].T + T[:3, 3]
    du, ok_u = _one_sided(pts, mask, axis=1)
    dv, ok_v = _one_sided(pts, mask, axis=0)
    n = np.cross(du, dv)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    z = pts[..., 2]
    top = z[mask].max()
    region = mask & (z >= top - band)
    tested = region & ok_u & ok_v
    if tested.sum() == 0:
        return 0.0
    level = np.abs(n[tested][:, 2]) >= math.cos(math.radians(max_tilt_deg))
    if level.mean() < agreement:
        return 0.0
    return float(region.sum() / mask.sum())
