"""The RoCS rig in the simulator: table, markers, cameras, arm with press plate, ramp, scale.

:class:`Rig` builds the rig in a :class:`~acquisition.twin.sim.Simulator` and runs its
hardware: the arm's level-plate kinematics and motors, the ramp's motor, the scale's load
cell, the cameras. What it is built from is :class:`RigParams` (the arm's URDF, the
scale's resolution and filter, motor strengths, the ready height) and the twin's
configuration (:class:`rocs.config.TwinConfig`: image sizes, field of view, time step).
The rig has four stations on one table (world origin on the table top, z up, metres):

* visual station at the origin, seen by the side camera (from -x, 1 m away, looking a
  little down) and the top camera (1 m above, looking straight down); the reference marker
  ``m_r`` lies 0.33 m to the -y side of the object;
* press station at (-2.0, 0), under a KUKA LBR iiwa (``pybullet_data/kuka_iiwa``) whose
  flange carries a planar plate;
* ramp station: a 0.9 m plate hinged at (-2.0, 0.6), tilting about the world x axis, with
  a marker under the object and a small camera fixed to the ramp 0.36 m above it;
* scale station: a kitchen-scale platform at (-2.0, -1.0).

The stations other than the visual one lie behind the side camera and outside the top
camera's view, so they never appear in the visual captures.
"""

from __future__ import annotations

import math
import re
import tempfile
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from acquisition.twin.sensors import quantise_mass
from acquisition.twin.shapes import GROUP_BODY, GROUP_CAP, GROUP_PLATE, GROUP_WORLD
from acquisition.twin.sim import GRAVITY, Simulator, data_path
from rocs.config import Robot, TwinConfig
from rocs.core.errors import RocsError
from rocs.core.observation import CameraModel, MarkerSpec

ARUCO_DICT = "DICT_4X4_50"
REFERENCE_MARKER = MarkerSpec(ARUCO_DICT, 0, 0.14)
CAVITY_MARKER = MarkerSpec(ARUCO_DICT, 1, 0.03)
RAMP_MARKER = MarkerSpec(ARUCO_DICT, 2, 0.05)

REFERENCE_XY = (0.0, -0.33)
# The side camera: 1 m from the object on -x, looking a little down at it (21 deg above the
# table), as flatness's two-view count assumes (rocs.properties.flatness).
SIDE_CAMERA_EYE = (-1.0, 0.0, 0.45)
SIDE_CAMERA_TARGET = (0.0, 0.0, 0.06)
PRESS_XY = (-2.0, 0.0)
ARM_BASE_XY = (-2.55, 0.0)
RAMP_HINGE = (-2.0, 0.6, 0.02)
RAMP_LENGTH = 0.9
RAMP_OBJECT_AT = 0.60  # m from the hinge, along the ramp
RAMP_CAMERA_HEIGHT = 0.36  # m above the ramp surface (clear of the tallest object, 28 cm)
READY_HEIGHT = 0.36  # m: plate face above the press station in the arm's ready pose
SCALE_XY = (-2.0, -1.0)
SCALE_TOP = 0.03
PLATE_OFFSET = 0.071  # m from the iiwa's link-7 frame to the plate's mounting face
PLATE_THICKNESS = 0.012
PLATE_HALF = 0.06
_MARKER_CELLS = 6  # 4x4 bits plus the black border
_QUIET = 1  # white cells around the black square


def _marker_texture(directory: Path, spec: MarkerSpec) -> Path:
    """A PNG of an ArUco marker with a one-cell white quiet zone, from OpenCV's dictionary."""
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, spec.dictionary))
    cell = 16
    square = cv2.aruco.generateImageMarker(dictionary, spec.marker_id, _MARKER_CELLS * cell)
    image = cv2.copyMakeBorder(square, _QUIET * cell, _QUIET * cell, _QUIET * cell, _QUIET * cell, cv2.BORDER_CONSTANT, value=255)
    path = directory / f"aruco_{spec.dictionary}_{spec.marker_id}.png"
    cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_GRAY2BGR))
    return path


def _marker_quad(p, spec: MarkerSpec) -> int:
    """A visual-only textured square lying in its frame's xy plane, facing +z."""
    half = spec.size / 2 * (_MARKER_CELLS + 2 * _QUIET) / _MARKER_CELLS
    vertices = [[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]]
    # Mapped so that the marker reads unmirrored from above (checked by detection in tests).
    uvs = [[0, 0], [1, 0], [1, 1], [0, 1]]
    return p.createVisualShape(
        p.GEOM_MESH, vertices=vertices, indices=[0, 1, 2, 0, 2, 3], uvs=uvs, normals=[[0, 0, 1]] * 4, rgbaColor=[1, 1, 1, 1]
    )


def _top_quad(p, half_x: float, half_y: float, rgba, offset=(0.0, 0.0, 0.0)) -> int:
    """A visual-only rectangle facing +z: two triangles where a box would be twelve.

    TinyRenderer scans every triangle's screen bounding box, so a table-sized box seen from
    close by costs a dozen full-screen passes; the faces nobody sees are left out."""
    ox, oy, oz = offset
    vertices = [[ox - half_x, oy - half_y, oz], [ox + half_x, oy - half_y, oz], [ox + half_x, oy + half_y, oz], [ox - half_x, oy + half_y, oz]]
    return p.createVisualShape(p.GEOM_MESH, vertices=vertices, indices=[0, 1, 2, 0, 2, 3], normals=[[0, 0, 1]] * 4, rgbaColor=list(rgba))


def look_at(eye, target, up) -> np.ndarray:
    """4x4 world-from-camera transform (OpenCV axes: x right, y down, z forward)."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye
    return T


PRESS_LINE_STEP = 0.001  # m between the solved heights of the press line


def interp_rows(x: float, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """``np.interp(x, xp, fp[:, j])`` for every column ``j`` at once, to the bit.

    The arm's targets are interpolated at every control step (7 joints, 10^4 times per
    rigidity observation); this takes NumPy's C loop's steps once for the whole row, with
    the same operations on the same operands: the last ``j`` with ``xp[j] <= x``, ``fp[j]``
    when ``x`` is on it, else ``slope (x - xp[j]) + fp[j]`` with ``slope = (fp[j + 1] -
    fp[j]) / (xp[j + 1] - xp[j])``; ``fp[0]`` below the table and ``fp[-1]`` above it.

    Args:
        x: where, a finite number.
        xp: increasing sample positions, shape (n,).
        fp: the samples, shape (n, m), finite.

    Returns:
        Shape (m,).
    """
    if x < xp[0]:
        return fp[0].copy()
    if x > xp[-1]:
        return fp[-1].copy()
    j = int(np.searchsorted(xp, x, side="right")) - 1
    if j == len(xp) - 1 or xp[j] == x:
        return fp[j].copy()
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    return slope * (x - xp[j]) + fp[j]


# The iiwa's joint limits, radians, and a rest pose with the elbow up and the wrist over
# the press station, for the null-space solve that picks the arm's branch.
_IK_REST = [0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]
_IK_LOWER = [-2.96, -2.09, -2.96, -2.09, -2.96, -2.09, -3.05]
_IK_UPPER = [2.96, 2.09, 2.96, 2.09, 2.96, 2.09, 3.05]


@dataclass(frozen=True)
class RigParams:
    """What a rig is built from, besides the twin's configuration.

    Attributes:
        arm_urdf: the arm's URDF (a 7-joint arm whose last link carries the plate); None:
            the KUKA LBR iiwa of ``pybullet_data``.
        flange_link: the name of the arm link the press plate is mounted on.
        plate_offset: from the flange link's frame to the plate's mounting face, metres.
        ik_rest, ik_lower, ik_upper: the null-space IK's rest pose and joint limits, radians.
        ready_height: plate face above the press station in the arm's ready pose, metres.
        arm_force: the arm motors' maximum torque, N m.
        arm_position_gain, arm_velocity_gain: the arm's position control gains.
        ramp_force: the ramp motor's maximum torque, N m.
        scale_resolution: the scale's display step, kilograms.
        scale_range: the largest load the scale shows, kilograms (more reads as this).
        scale_filter_steps: physics steps a scale reading averages.
    """

    arm_urdf: Path | None = None
    flange_link: str = "lbr_iiwa_link_7"
    plate_offset: float = PLATE_OFFSET
    ik_rest: tuple[float, ...] = tuple(_IK_REST)
    ik_lower: tuple[float, ...] = tuple(_IK_LOWER)
    ik_upper: tuple[float, ...] = tuple(_IK_UPPER)
    ready_height: float = READY_HEIGHT
    arm_force: float = 300.0
    arm_position_gain: float = 0.3
    arm_velocity_gain: float = 1.0
    ramp_force: float = 500.0
    scale_resolution: float = 0.001  # a kitchen scale showing whole grams
    scale_range: float = 5.0
    scale_filter_steps: int = 12  # 0.05 s at 240 Hz

    @classmethod
    def from_robot(cls, robot: Robot) -> "RigParams":
        """The rig of a robot profile (:func:`rocs.config.load_robot`): its arm and scale."""
        arm, scale = robot.profile.arm, robot.profile.scale
        return cls(
            arm_urdf=robot.urdf_path(), flange_link=arm.flange_link, plate_offset=arm.plate_offset,
            ik_rest=tuple(arm.ik_rest), ik_lower=tuple(arm.ik_lower), ik_upper=tuple(arm.ik_upper),
            arm_force=arm.motor_force, scale_resolution=scale.resolution, scale_range=scale.range,
        )


_HIDDEN_VISUAL = '<visual><geometry><box size="0.001 0.001 0.001"/></geometry></visual>'


class Rig:
    """The RoCS rig in one simulator, rebuilt by :meth:`build` for every object.

    After :meth:`build`, the body ids are attributes: ``table``, ``reference_marker``,
    ``cavity_marker``, ``arm`` (with ``arm_joints`` and ``plate_link``), ``ramp``,
    ``scale``; ``side`` and ``top`` are the fixed cameras.

    Args:
        sim: the simulator to build in.
        cfg: twin parameters (time step, solver, cameras).
        params: the rig's hardware.
        with_arm: build the arm; without it ``arm`` and ``plate_link`` are None and
            ``arm_joints`` empty (a rig for the stations that do not press, see
            :class:`acquisition.twin.backend.TwinBackend`).
    """

    def __init__(self, sim: Simulator, cfg: TwinConfig, params: RigParams = RigParams(), *, with_arm: bool = True):
        self.sim, self.p, self.cfg, self.params = sim, sim.p, cfg, params
        self.with_arm = with_arm
        self._tmp = tempfile.TemporaryDirectory(prefix="rocs-twin-")
        self._textures = {}
        self._arm_urdf = self._write_arm_urdf(Path(self._tmp.name))
        for spec in (REFERENCE_MARKER, CAVITY_MARKER, RAMP_MARKER):
            self._textures[spec.marker_id] = str(_marker_texture(Path(self._tmp.name), spec))
        self.arm_joint_names: tuple[str, ...] = ()
        self._press_line: tuple[np.ndarray, np.ndarray] | None = None
        self._scale_forces: deque[float] = deque(maxlen=params.scale_filter_steps)

    # -- building -------------------------------------------------------------------------

    def build(self) -> None:
        """Empty the world and build the rig, the same way every time (determinism)."""
        p = self.p
        self.sim.reset(self.cfg.timestep, self.cfg.solver_iterations)
        table = p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=p.createCollisionShape(p.GEOM_BOX, halfExtents=[2.0, 1.8, 0.02]),
            # Only the visual station's end of the table is drawn: the ramp camera would
            # otherwise rasterise the table under the ramp in every frame for nothing.
            baseVisualShapeIndex=_top_quad(p, 1.0, 1.8, [0.72, 0.62, 0.5, 1], offset=(1.0, 0.0, 0.02)),
            basePosition=[-1.2, 0, -0.02],
        )
        p.changeDynamics(table, -1, lateralFriction=1.0)
        p.setCollisionFilterGroupMask(table, -1, GROUP_WORLD, GROUP_BODY)
        tex = {k: p.loadTexture(v) for k, v in self._textures.items()}
        ref = p.createMultiBody(baseMass=0, baseVisualShapeIndex=_marker_quad(p, REFERENCE_MARKER), basePosition=[*REFERENCE_XY, 0.0005])
        p.changeVisualShape(ref, -1, textureUniqueId=tex[REFERENCE_MARKER.marker_id])
        cav = p.createMultiBody(baseMass=0, baseVisualShapeIndex=_marker_quad(p, CAVITY_MARKER), basePosition=[0, 0, -3])
        p.changeVisualShape(cav, -1, textureUniqueId=tex[CAVITY_MARKER.marker_id])
        arm, joints, plate = self._build_arm() if self.with_arm else (None, [], None)
        ramp = self._build_ramp(tex[RAMP_MARKER.marker_id])
        scale_half = [0.12, 0.12, SCALE_TOP / 2]
        scale = p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=p.createCollisionShape(p.GEOM_BOX, halfExtents=scale_half),
            baseVisualShapeIndex=p.createVisualShape(p.GEOM_BOX, halfExtents=scale_half, rgbaColor=[0.9, 0.9, 0.92, 1]),
            basePosition=[*SCALE_XY, SCALE_TOP / 2],
        )
        p.changeDynamics(scale, -1, lateralFriction=1.0)
        p.setCollisionFilterGroupMask(scale, -1, GROUP_WORLD, GROUP_BODY)
        self.table, self.reference_marker, self.cavity_marker = table, ref, cav
        self.arm, self.arm_joints, self.plate_link = arm, joints, plate
        self.ramp, self.scale = ramp, scale
        self.side, self.top = self._camera("side"), self._camera("top")
        self.arm_joint_names = self.sim.joint_names(arm, joints) if self.with_arm else ()

    def _write_arm_urdf(self, directory: Path) -> Path:
        """The iiwa URDF from pybullet_data with absolute mesh paths and a press plate on
        its flange (a fixed link, so the plate's reaction reaches the joint efforts)."""
        src = Path(self.params.arm_urdf) if self.params.arm_urdf is not None else data_path() / "kuka_iiwa" / "model.urdf"
        text = src.read_text()
        text = text.replace('filename="meshes/', f'filename="{src.parent / "meshes"}/')
        text = text.replace('filename="package://', f'filename="{src.parent}/')
        if f'<link name="{self.params.flange_link}"' not in text:
            raise RocsError(f"{src}: the arm has no link {self.params.flange_link!r} to mount the press plate on (flange_link)")
        # The arm stands outside every camera's view, so TinyRenderer need not transform its
        # 10^4 mesh triangles per frame. Each link keeps a 1 mm box as its visual: a link
        # with no visual at all is drawn with its collision meshes instead, which cost half
        # of every ramp frame (7.0 ms of 160x120 with them, 3.7 ms without).
        text = re.sub(r"<visual>.*?</visual>", _HIDDEN_VISUAL, text, flags=re.DOTALL)
        # A gripper's finger joints are locked: the plate does the work, and the IK solves
        # for the seven arm joints only (PyBullet's solver covers every movable joint).
        text = text.replace('type="prismatic"', 'type="fixed"')
        h = PLATE_THICKNESS / 2
        plate = f"""
  <joint name="plate_mount" type="fixed">
    <parent link="{self.params.flange_link}"/>
    <child link="press_plate"/>
    <origin rpy="0 0 0" xyz="0 0 {self.params.plate_offset}"/>
  </joint>
  <link name="press_plate">
    <inertial><origin xyz="0 0 {h}"/><mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0004"/></inertial>
    <visual><origin xyz="0 0 {h}"/><geometry><box size="{2 * PLATE_HALF} {2 * PLATE_HALF} {PLATE_THICKNESS}"/></geometry></visual>
    <collision><origin xyz="0 0 {h}"/><geometry><box size="{2 * PLATE_HALF} {2 * PLATE_HALF} {PLATE_THICKNESS}"/></geometry></collision>
  </link>
</robot>"""
        text = text[: text.rindex("</robot>")] + plate
        out = directory / "iiwa_press.urdf"
        out.write_text(text)
        return out

    def _build_arm(self) -> tuple[int, list[int], int]:
        p = self.p
        arm = p.loadURDF(str(self._arm_urdf), basePosition=[*ARM_BASE_XY, 0.0], useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
        joints = self.sim.revolute_joints(arm)
        plate = self.sim.link_index(arm, "press_plate")
        for link in range(-1, p.getNumJoints(arm)):
            p.setCollisionFilterGroupMask(arm, link, 0, 0)
        p.setCollisionFilterGroupMask(arm, plate, GROUP_PLATE, GROUP_CAP)
        return arm, joints, plate

    def _build_ramp(self, texture: int) -> int:
        p = self.p
        half = [0.15, RAMP_LENGTH / 2, 0.005]
        stand = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.15, 0.02, 0.01])
        plate_col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, collisionFramePosition=[0, RAMP_LENGTH / 2, -0.005])
        plate_vis = _top_quad(p, half[0], half[1], [0.55, 0.55, 0.6, 1], offset=(0.0, RAMP_LENGTH / 2, 0.0))
        ramp = p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=stand,
            basePosition=[RAMP_HINGE[0], RAMP_HINGE[1], RAMP_HINGE[2] - 0.01],
            linkMasses=[2.0, 0.0],
            linkCollisionShapeIndices=[plate_col, -1],
            linkVisualShapeIndices=[plate_vis, _marker_quad(p, RAMP_MARKER)],
            linkPositions=[[0, 0, 0.01], [0, RAMP_OBJECT_AT, 0.0004]],
            linkOrientations=[[0, 0, 0, 1], [0, 0, 0, 1]],
            linkInertialFramePositions=[[0, RAMP_LENGTH / 2, -0.005], [0, 0, 0]],
            linkInertialFrameOrientations=[[0, 0, 0, 1], [0, 0, 0, 1]],
            linkParentIndices=[0, 1],
            linkJointTypes=[p.JOINT_REVOLUTE, p.JOINT_FIXED],
            linkJointAxis=[[1, 0, 0], [0, 0, 1]],
        )
        p.changeVisualShape(ramp, 1, textureUniqueId=texture)
        p.changeDynamics(ramp, 0, lateralFriction=1.0)
        for link in (-1, 0, 1):
            p.setCollisionFilterGroupMask(ramp, link, GROUP_WORLD, GROUP_BODY)
        return ramp

    # -- cameras --------------------------------------------------------------------------

    def _intrinsics(self, width: int, height: int) -> tuple[float, float, float, float]:
        f = (height / 2) / math.tan(math.radians(self.cfg.fov_vertical) / 2)
        return f, f, width / 2, height / 2

    def _camera(self, name: str) -> CameraModel:
        if name == "side":
            pose = look_at(list(SIDE_CAMERA_EYE), list(SIDE_CAMERA_TARGET), [0, 0, 1])
        elif name == "top":
            pose = look_at([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [1, 0, 0])
        else:
            raise ValueError(name)
        fx, fy, cx, cy = self._intrinsics(self.cfg.width, self.cfg.height)
        return CameraModel(name, self.cfg.width, self.cfg.height, fx, fy, cx, cy, pose)

    def ramp_camera(self) -> CameraModel:
        """The camera fixed to the ramp, looking perpendicularly down at the marker."""
        link = self.sim.link_state(self.ramp, 1)
        R = self.sim.rotation(link.orientation)
        marker = np.asarray(link.position)
        eye = marker + R[:, 2] * RAMP_CAMERA_HEIGHT
        pose = look_at(eye, marker, R[:, 1])
        fx, fy, cx, cy = self._intrinsics(self.cfg.ramp_width, self.cfg.ramp_height)
        return CameraModel("ramp", self.cfg.ramp_width, self.cfg.ramp_height, fx, fy, cx, cy, pose)

    def camera(self, name: str) -> CameraModel:
        """The named camera's model now: ``"side"``, ``"top"`` (fixed) or ``"ramp"`` (moves with the ramp)."""
        if name == "side":
            return self.side
        if name == "top":
            return self.top
        if name == "ramp":
            return self.ramp_camera()
        raise RocsError(f"the twin has no camera {name!r}; it has side, top and ramp")

    def render(self, cam: CameraModel, segmentation: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """A perfect image from ``cam`` (:meth:`acquisition.twin.sim.Simulator.render`)."""
        return self.sim.render(cam, segmentation)

    # -- the arm ----------------------------------------------------------------------------

    def ik(self, face: np.ndarray, reset_iterations: int = 0) -> np.ndarray:
        """Joint angles that put the plate's face centre at ``face`` with the plate level.

        With ``reset_iterations``, the arm is moved there kinematically and the solution
        refined from each new pose (used only to set up, never during a measurement)."""
        p = self.p
        target = face + np.array([0.0, 0.0, PLATE_THICKNESS])
        down = p.getQuaternionFromEuler([math.pi, 0.0, 0.0])
        par = self.params
        lower, upper, rest = list(par.ik_lower), list(par.ik_upper), list(par.ik_rest)
        ranges = [u - l for l, u in zip(lower, upper)]
        precise = dict(maxNumIterations=200, residualThreshold=1e-8)
        if reset_iterations:
            # The null-space solve picks an elbow-up pose; plain solves then make it exact
            # (the null-space solver trades accuracy for the rest pose).
            kwargs = dict(lowerLimits=lower, upperLimits=upper, jointRanges=ranges, restPoses=rest, maxNumIterations=100)
            q = np.array(p.calculateInverseKinematics(self.arm, self.plate_link, target.tolist(), down, **kwargs))
            for _ in range(reset_iterations):
                self.set_arm(q)
                q = np.array(p.calculateInverseKinematics(self.arm, self.plate_link, target.tolist(), down, **precise))
            return q
        return np.array(p.calculateInverseKinematics(self.arm, self.plate_link, target.tolist(), down, **precise))

    def set_arm(self, q: np.ndarray) -> None:
        """Put the arm's joints at ``q`` (radians) at rest, kinematically."""
        for j, qj in zip(self.arm_joints, q):
            self.p.resetJointState(self.arm, j, qj, 0.0)

    def solve_press_line(self) -> None:
        """Solve, once per rig, the joint angles that hold the plate level at heights
        along the vertical line over the press station, every ``PRESS_LINE_STEP`` from
        the ready height down to the station (see :meth:`press_joints`).

        The arm and the line are the same in every world, so they are solved once rather
        than at every control step (that was 0.07 s of every rigidity observation). Each
        height starts from the solution above it, so the table follows one smooth branch
        of the redundant arm; linear interpolation between 1 mm steps puts the plate
        within 1e-6 m of the line (``tests/twin``). Leaves the joints at 0, as the URDF
        loads them.
        """
        if self._press_line is not None:
            return
        x, y = PRESS_XY
        ready = self.params.ready_height
        n = int(round(ready / PRESS_LINE_STEP))
        heights = np.linspace(0.0, ready, n + 1)
        q = self.ik(np.array([x, y, ready]), reset_iterations=30)
        if not self._within_limits(q):
            # From the URDF's zero pose the solver can land on a branch outside the joint
            # limits (the Panda's, whose elbow joint is at its limit at zero): start at rest.
            self.set_arm(np.array(self.params.ik_rest))
            q = self.ik(np.array([x, y, ready]), reset_iterations=30)
        solutions = []
        for z in heights[::-1]:
            for _ in range(2):  # from the arm at the previous solution: the solver's start
                self.set_arm(q)
                q = self.ik(np.array([x, y, z]))
            if not self._within_limits(q):
                raise RocsError(f"the arm ({self.params.flange_link}) cannot hold the plate level {z:.3f} m over the press station within its joint limits")
            solutions.append(q)
        self.set_arm(np.zeros(len(self.arm_joints)))
        self._press_line = (heights, np.array(solutions[::-1]))

    def _within_limits(self, q: np.ndarray) -> bool:
        return bool(np.all(q >= np.array(self.params.ik_lower) - 1e-6) and np.all(q <= np.array(self.params.ik_upper) + 1e-6))

    def press_joints(self, z: float) -> np.ndarray:
        """Joint angles that put the plate's face level at height ``z`` over the press
        station (interpolated on the solved press line)."""
        heights, angles = self._press_line
        if not heights[0] - 1e-9 <= z <= heights[-1] + 1e-9:
            raise RocsError(f"the press reaches heights 0 to {heights[-1]:.3f} m over its station, not {z:.4f} m")
        return interp_rows(z, heights, angles)

    def hold(self, q: np.ndarray) -> None:
        """Set the arm's position targets to ``q`` (radians)."""
        p, n, par = self.p, len(self.arm_joints), self.params
        p.setJointMotorControlArray(
            self.arm, self.arm_joints, p.POSITION_CONTROL, targetPositions=q.tolist(),
            forces=[par.arm_force] * n, positionGains=[par.arm_position_gain] * n, velocityGains=[par.arm_velocity_gain] * n,
        )

    def arm_efforts(self) -> tuple[np.ndarray, np.ndarray]:
        """Arm joint positions (rad) and external efforts (N m) without sensor noise.

        The external effort of each joint is the motor torque applied in the last step
        minus the torque the arm's own model needs at its current state (gravity,
        Coriolis, no acceleration): what an LBR iiwa's driver estimates."""
        states = self.sim.joint_states(self.arm, self.arm_joints)
        q = [s.position for s in states]
        qd = [s.velocity for s in states]
        applied = np.array([s.applied_effort for s in states])
        model = np.array(self.p.calculateInverseDynamics(self.arm, q, qd, [0.0] * len(q)))
        return np.array(q), applied - model

    def tool_height(self) -> float:
        """Height of the plate's face by forward kinematics of the measured joints, metres."""
        link = self.sim.link_state(self.arm, self.plate_link)
        R = self.sim.rotation(link.orientation)
        return float((np.asarray(link.position) + R[:, 2] * PLATE_THICKNESS)[2])

    # -- the ramp and the scale -------------------------------------------------------------

    def drive_ramp(self, rate: float) -> None:
        """Turn the ramp's motor at ``rate`` rad/s (0 holds it)."""
        p = self.p
        p.setJointMotorControl2(self.ramp, 0, p.VELOCITY_CONTROL, targetVelocity=rate, force=self.params.ramp_force)

    def ramp_angle(self) -> float:
        """The ramp joint's angle, radians."""
        return float(self.sim.joint_state(self.ramp, 0).position)

    def sample_scale(self, body: int) -> None:
        """Let the scale's load cell take the force of ``body`` on it after a step."""
        self._scale_forces.append(self.sim.normal_force(self.scale, body))

    def clear_scale(self) -> None:
        self._scale_forces.clear()

    def read_scale(self) -> float:
        """One scale reading, kg, at the scale's resolution: like a kitchen scale's load
        cell filter, it averages the force over the last ``scale_filter_steps`` physics
        steps (the solver's contact force jitters from step to step by a few grams' worth)."""
        recent = list(self._scale_forces)
        force = float(np.mean(recent)) if recent else 0.0
        return quantise_mass(min(force / GRAVITY, self.params.scale_range), self.params.scale_resolution)

    def close(self) -> None:
        self._tmp.cleanup()
