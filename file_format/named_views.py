"""named_views: the paper's six view buttons, by name, as (yaw, pitch, roll) in degrees.

The source format's ``preset`` views, the editor's and the players' view keys, and the contact
sheet all read this one table.
"""
NAMED_VIEWS = {
    "front": (0.0, 0.0, 0.0),
    "right": (90.0, 0.0, 0.0),
    "left": (-90.0, 0.0, 0.0),
    "back": (180.0, 0.0, 0.0),
    "top": (0.0, 90.0, 0.0),
    "bottom": (0.0, -90.0, 0.0),
}
