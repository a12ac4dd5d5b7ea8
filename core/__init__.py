"""The view-dependent 2.5D method (Fukusato & Maejima, section 4): numpy and scipy only.

No glTF, no GL: pure array functions, plus reading the source model format.
"""
from .errors import ModelError, Problem
from .model import KeyView, Model, Part, Pose
from .read_model import parse_model, read_model, validate_model
from .rotation import NAMED_VIEWS, euler_to_matrix, matrix_to_euler, rotation_error, snap_rotation, wrap_degrees
from .tol import tol
