"""Feature data: what the experiments' raw sensor data show, before any property.

One module per kind of feature: marker poses (:mod:`.markers`), point clouds
(:mod:`.clouds`), the table and the object's points (:mod:`.segmentation`), the bounding
box (:mod:`.bbox`), the top-level plane (:mod:`.planes`), the cavity markers
(:mod:`.cavity`), the press's contact (:mod:`.contact`), the ramp's sliding onset
(:mod:`.ramp`) and the scale reading (:mod:`.scale`).
"""

from rocs.features.bbox import BoundingBox, bounding_box
from rocs.features.cavity import CavityFeatures, cavity_features
from rocs.features.clouds import Cloud, VoxelGrid, depth_to_cloud, voxel_grid
from rocs.features.contact import PressEvent, press_event
from rocs.core.errors import MeasurementError
from rocs.features.markers import MarkerPose, detect_corners, find_marker, find_markers, marker_depth_centre, marker_pose
from rocs.features.planes import TopPlane, surface_normals, top_level_plane
from rocs.features.ramp import SlidingOnset, sliding_onset
from rocs.features.scale import ScaleReading, scale_reading
from rocs.features.segmentation import Plane, Table, find_table, object_points, ransac_plane, refine_plane, view_axes

__all__ = [
    "BoundingBox",
    "CavityFeatures",
    "Cloud",
    "MarkerPose",
    "MeasurementError",
    "Plane",
    "PressEvent",
    "ScaleReading",
    "SlidingOnset",
    "Table",
    "TopPlane",
    "VoxelGrid",
    "bounding_box",
    "cavity_features",
    "depth_to_cloud",
    "detect_corners",
    "find_marker",
    "find_markers",
    "find_table",
    "marker_depth_centre",
    "marker_pose",
    "object_points",
    "press_event",
    "ransac_plane",
    "refine_plane",
    "scale_reading",
    "sliding_onset",
    "surface_normals",
    "top_level_plane",
    "view_axes",
    "voxel_grid",
]
