"""The numeric limits of the source model format, and why each is where it is."""

# Coordinates past this (model units) would overflow the areas and 2x2 maps of eq. (5).
MAX_COORDINATE = 1e9
# The farthest a coordinate (a vertex, an anchor) may be from the origin, in model heights (the
# base-view height): a .glb stores positions in float32, which rounds a value by up to 2^-24
# (6e-8) of itself, so at 1e4 heights the rounding is 6e-4 of the height, inside the exporter's
# 0.1% tolerance; at 1.7e4 heights rounding alone would use all of it.
MAX_HEIGHTS = 1e4
# Eq. (3) raises view distances as small as tol.key_view (1e-6) to the power alpha:
# (1e-6)^alpha stays under float64's 1.8e308 only while alpha >= -51.
MIN_ALPHA = -50.0
# Pose times and durations (seconds) are at most this in magnitude, so that spans and default
# loop durations stay finite and readable.
MAX_TIME = 1e9
# A .glb writes pose times with 9 significant digits: two times closer than this fraction of
# their size would be written equal (a file no player accepts), and so would a loop's duration
# and the poses' span.
TIME_SPACING = 1e-7
# A part counts as drawn mirrored when at least this share of its triangles is clockwise.
MIRRORED_SHARE = 0.9


def times_apart(a: float, b: float) -> bool:
    """Whether b is far enough over a to stay over it when both are written with 9 significant digits."""
    return b - a > TIME_SPACING * max(abs(a), abs(b))
