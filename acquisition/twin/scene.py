"""The RoCS rig in PyBullet: table, markers, cameras, arm with press plate, ramp, scale.

This module and :mod:`acquisition.twin.shapes` are the only importers of ``pybullet``.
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

import contextlib
import math
import os
import re
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np


@contextlib.contextmanager
def _quiet_stdout():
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


with _quiet_stdout():  # pybullet prints its build time when first imported
    import pybullet
import pybullet_data
from pybullet_utils.bullet_client import BulletClient

from rocs.core.observation import CameraModel, MarkerSpec
from acquisition.twin.shapes import GROUP_CAP, GROUP_PLATE, GROUP_WORLD, GROUP_BODY
from rocs.config import TwinConfig

ARUCO_DICT = "DICT_4X4_50"
REFERENCE_MARKER = MarkerSpec(ARUCO_DICT, 0, 0.14)
CAVITY_MARKER = MarkerSpec(ARUCO_DICT, 1, 0.03)
RAMP_MARKER = MarkerSpec(ARUCO_DICT, 2, 0.05)

REFERENCE_XY = (0.0, -0.33)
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
NEAR, FAR = 0.02, 4.0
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


def _marker_quad(p: BulletClient, spec: MarkerSpec) -> int:
    """A visual-only textured square lying in its frame's xy plane, facing +z."""
    half = spec.size / 2 * (_MARKER_CELLS + 2 * _QUIET) / _MARKER_CELLS
    vertices = [[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]]
    # Mapped so that the marker reads unmirrored from above (checked by detection in tests).
    uvs = [[0, 0], [1, 0], [1, 1], [0, 1]]
    return p.createVisualShape(
        p.GEOM_MESH, vertices=vertices, indices=[0, 1, 2, 0, 2, 3], uvs=uvs, normals=[[0, 0, 1]] * 4, rgbaColor=[1, 1, 1, 1]
    )


def _top_quad(p: BulletClient, half_x: float, half_y: float, rgba, offset=(0.0, 0.0, 0.0)) -> int:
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


@dataclass
class Rig:
    """Body ids and constants of the built rig."""

    table: int
    reference_marker: int
    cavity_marker: int
    arm: int
    arm_joints: list[int]
    plate_link: int
    ramp: int
    scale: int
    side: CameraModel
    top: CameraModel


_HIDDEN_VISUAL = '<visual><geometry><box size="0.001 0.001 0.001"/></geometry></visual>'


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


class Scene:
    """A PyBullet client with the RoCS rig built in it.

    Args:
        cfg: twin parameters.
    """

    def __init__(self, cfg: TwinConfig):
        self.cfg = cfg
        with _quiet_stdout():
            self.p = _Client(connection_mode=pybullet.DIRECT)
        self._tmp = tempfile.TemporaryDirectory(prefix="rocs-twin-")
        self._textures = {}
        self._arm_urdf = self._write_arm_urdf(Path(self._tmp.name))
        for spec in (REFERENCE_MARKER, CAVITY_MARKER, RAMP_MARKER):
            self._textures[spec.marker_id] = str(_marker_texture(Path(self._tmp.name), spec))
        self.rig: Rig | None = None

    # -- building -------------------------------------------------------------------------

    def reset(self) -> Rig:
        """Empty the world and build the rig, the same way every time (determinism)."""
        p = self.p
        p.resetSimulation()
        p.setGravity(0, 0, -9.81)
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.cfg.timestep, numSolverIterations=self.cfg.solver_iterations, deterministicOverlappingPairs=1, numSubSteps=0
        )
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
        arm, joints, plate = self._build_arm()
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
        self.rig = Rig(table, ref, cav, arm, joints, plate, ramp, scale, self._camera("side"), self._camera("top"))
        return self.rig

    def _write_arm_urdf(self, directory: Path) -> Path:
        """The iiwa URDF from pybullet_data with absolute mesh paths and a press plate on
        its flange (a fixed link, so the plate's reaction reaches the joint efforts)."""
        src = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"
        text = src.read_text()
        text = text.replace('filename="meshes/', f'filename="{src.parent / "meshes"}/')
        # The arm stands outside every camera's view, so TinyRenderer need not transform its
        # 10^4 mesh triangles per frame. Each link keeps a 1 mm box as its visual: a link
        # with no visual at all is drawn with its collision meshes instead, which cost half
        # of every ramp frame (7.0 ms of 160x120 with them, 3.7 ms without).
        text = re.sub(r"<visual>.*?</visual>", _HIDDEN_VISUAL, text, flags=re.DOTALL)
        h = PLATE_THICKNESS / 2
        plate = f"""
  <joint name="plate_mount" type="fixed">
    <parent link="lbr_iiwa_link_7"/>
    <child link="press_plate"/>
    <origin rpy="0 0 0" xyz="0 0 {PLATE_OFFSET}"/>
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
        joints = [j for j in range(p.getNumJoints(arm)) if p.getJointInfo(arm, j)[2] == p.JOINT_REVOLUTE]
        plate = p.getNumJoints(arm) - 1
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
            pose = look_at([-1.0, 0.0, 0.45], [0.0, 0.0, 0.06], [0, 0, 1])
        elif name == "top":
            pose = look_at([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [1, 0, 0])
        else:
            raise ValueError(name)
        fx, fy, cx, cy = self._intrinsics(self.cfg.width, self.cfg.height)
        return CameraModel(name, self.cfg.width, self.cfg.height, fx, fy, cx, cy, pose)

    def ramp_camera(self) -> CameraModel:
        """The camera fixed to the ramp, looking perpendicularly down at the marker."""
        p = self.p
        pos, orn = p.getLinkState(self.rig.ramp, 1, computeForwardKinematics=True)[4:6]
        R = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        marker = np.asarray(pos)
        eye = marker + R[:, 2] * RAMP_CAMERA_HEIGHT
        pose = look_at(eye, marker, R[:, 1])
        fx, fy, cx, cy = self._intrinsics(self.cfg.ramp_width, self.cfg.ramp_height)
        return CameraModel("ramp", self.cfg.ramp_width, self.cfg.ramp_height, fx, fy, cx, cy, pose)

    def render(self, cam: CameraModel, segmentation: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Render a perfect image.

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
        zbuf = np.asarray(zbuf, dtype=np.float64).reshape(cam.height, cam.width)
        depth = FAR * NEAR / (FAR - (FAR - NEAR) * zbuf)
        depth[zbuf >= 1.0] = 0.0
        segm = np.asarray(seg, dtype=np.int32).reshape(cam.height, cam.width) if segmentation else None
        return np.ascontiguousarray(rgba[..., :3]), depth, segm

    def close(self) -> None:
        try:
            self.p.disconnect()
        except pybullet.error:
            pass
        self._tmp.cleanup()
