"""One tolerance object for the whole method, used by the code and by the tests.

Each value says what it guards and why it has the size it has.
"""
from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerance:
    # ||R - R_j||_F under this is "at key view j": eq. (3) is singular there
    # (phi_j = 0 ** alpha), so the weights become one-hot on that key view.
    key_view: float = 1e-6
    # A 3x3 matrix is accepted as a rotation when ||R^T R - I||_F and
    # |det R - 1| are under this: source files carry ~6-9 printed digits.
    rotation: float = 1e-5
    # Two key views are "the same rotation" when ||R_i - R_j||_F is under this:
    # eq. (3) cannot tell them apart and eq. (1) double-counts them.
    same_rotation: float = 1e-4
    # A triangle is degenerate when its area is under this fraction of the
    # square of the part's bounding-box diagonal: below it the 2x2 maps of
    # eq. (5) have condition numbers past ~1e8.
    degenerate_area: float = 1e-10
    # Singular values of eq. (1)'s stacked projection under this (relative to
    # the largest) are directions no key view observes: they get 0 (min-norm).
    anchor_rank: float = 1e-9
    # Pitch this close to +-90 degrees (in sin) is gimbal lock: roll is folded
    # into yaw (gimbal lock).
    gimbal: float = 1e-9


tol = Tolerance()
