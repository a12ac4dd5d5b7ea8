"""The view-dependent 2.5D method (Fukusato & Maejima, section 4): numpy and scipy only.

No glTF, no GL: pure array functions, plus reading the source model format.
"""
from toon25d.file_format.named_views import NAMED_VIEWS

from .errors import FLIPPED_DRAWING, PROBLEM_CODES, ModelError, Problem
from .model import KeyView, Model, Part, Pose
from .read_model import parse_model, read_model, validate_model
from .rotation import euler_to_matrix, matrix_to_euler, rotation_error, snap_rotation, wrap_degrees
from .tol import tol
from .anchors import anchor_depths, anchor_distortions, blend_anchors, estimate_anchors_3d
from .arap_blend import ArapBlend, ArapSystem, arap_blend_precompute, arap_system_precompute
from .comparison_weights import koyama_weights, rademacher_weights, rivers_weights
from .mesh_geometry import (area_centroid, triangle_adjacency, triangle_gradient_operator, triangle_signed_areas,
                            vertex_components)
from .polar_2x2 import polar_2x2, rotation_2x2, sym_exp_2x2, sym_log_2x2
from .solve import ModelSolver, PoseSolver, SolveOptions, ViewSolution, model_precompute
from .unwrap_angles import unwrap_triangle_angles
from .view_weights import view_weights

__all__ = [
    "NAMED_VIEWS",
    "FLIPPED_DRAWING", "PROBLEM_CODES", "ModelError", "Problem",
    "KeyView", "Model", "Part", "Pose",
    "parse_model", "read_model", "validate_model",
    "euler_to_matrix", "matrix_to_euler", "rotation_error", "snap_rotation", "wrap_degrees",
    "tol",
    "anchor_depths", "anchor_distortions", "blend_anchors", "estimate_anchors_3d",
    "ArapBlend", "ArapSystem", "arap_blend_precompute", "arap_system_precompute",
    "koyama_weights", "rademacher_weights", "rivers_weights",
    "area_centroid", "triangle_adjacency", "triangle_gradient_operator", "triangle_signed_areas", "vertex_components",
    "polar_2x2", "rotation_2x2", "sym_exp_2x2", "sym_log_2x2",
    "ModelSolver", "PoseSolver", "SolveOptions", "ViewSolution", "model_precompute",
    "unwrap_triangle_angles",
    "view_weights",
]
