"""Object perception (paper section IV-B): masks, points, a 6-DoF pose and a box per
object, and the Eq. 11 alignment between a demo and a capture.

Typical use::

    demo_est = perceive(load_capture(demo_dir / "observation"), specs)
    cap_est = perceive(load_capture(capture_dir), specs, reference=demo_est)
    T = align(demo_est["bottle"], cap_est["bottle"])   # T_demo_capture (4, 4)
"""

from ..align.transform import align, align_all
from .categories import CATEGORIES, CategoryPrior, category_prior
from .cloud import Plane, SceneCloud, backproject, fit_plane, pixels_to_world, scene_cloud
from .perceive import build_segmenter, object_points, perceive
from .pose import PoseResult, estimate_pose
from .segment import Segmenter, make_segmenter, segmenter_names
from .spec import ObjectEstimate, ObjectSpec

__all__ = [
    "CATEGORIES", "CategoryPrior", "ObjectEstimate", "ObjectSpec", "Plane", "PoseResult", "SceneCloud",
    "Segmenter", "align", "align_all", "backproject", "build_segmenter", "category_prior", "estimate_pose",
    "fit_plane", "make_segmenter", "object_points", "perceive", "pixels_to_world", "scene_cloud",
    "segmenter_names",
]
