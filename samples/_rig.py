"""From parts placed in 3D to the key views of a ``*.toon.json`` model.

A sample character is described the way an artist would think of it: every
part is a flat drawing (its base mesh, drawn in the front view) hung at a 3D
point, with a rough 3D bulk (an ellipsoid: the drawing's half extents and a
thickness, facing some direction), or a "billboard" that always faces the
viewer (cartoon mouse ears). For every key view the rig then

* puts the part's 2D anchor where its 3D point projects (eq. 1 will find that
  point again), plus any deliberate 2D distortion the character asks for;
* maps the base drawing with the 2x2 linear map that takes the bulk's outline
  in the base view to its outline in the key view, turned the way the best
  linear fit of the true 3D motion turns (so limbs swing and nothing is
  mirrored or spun when seen from behind); its determinant is positive, so no
  triangle flips;
* applies the character's own smooth warps, before or after that map.

Poses (a walking cycle) move parts rigidly in 3D about a joint. The base view
shows every part's mesh unchanged in every pose (the reader holds it to
that), so poses differ in the other key views.

The result is a plain dict in the source format, checked by the project's own
reader before anything is written.
"""
import json
import math
import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

import _meshkit as mk
from toon25d.core import NAMED_VIEWS, euler_to_matrix, matrix_to_euler, parse_model

# Coordinates are written with this many decimals: 1e-4 model units is far
# below a pixel at any size the samples are drawn, and keeps files small.
DECIMALS = 4


@dataclass
class Part:
    """One layered part.

    Attributes
    ----------
    name : str
    mesh : _meshkit.Mesh
        The drawing in the base (front) view, model units, y up.
    color : str
        ``"#rrggbb"`` or ``"#rrggbbaa"``.
    z : float
        Depth of the part's 3D point; its x and y are the base view's anchor.
    thickness : float or None
        Semi-axis of the part's bulk along its facing direction; None makes a
        billboard, drawn the same from every view (turned only by the roll).
    facing : (2,) floats
        (yaw, pitch) in degrees of the direction the part's face points to
        (0, 0 is toward the front camera).
    radii : (2,) floats or None
        Semi-axes of the bulk across the face; default the mesh's half extents.
    depth_bias : float
    pivot : (2,) floats or None
        A given anchor in the base view (the tail's root, say) instead of the
        area-weighted centroid; it is written as ``"anchor"`` in every view.
    layer : float or None
        A fixed per-view ``"depth"`` written in every view (a flat sprite's
        layering), instead of the depth of the part's 3D point.
    tube : _meshkit.Tube or None
        For limbs and tails (see `limb`): the part is a tube along a 3D curve
        and every view draws it along that curve's projection.
    """

    name: str
    mesh: mk.Mesh
    color: str
    z: float = 0.0
    thickness: float = None
    facing: tuple = (0.0, 0.0)
    radii: tuple = None
    depth_bias: float = 0.0
    pivot: tuple = None
    layer: float = None
    tube: mk.Tube = None

    @property
    def base_anchor(self):
        """(2,) the part's anchor in the base view."""
        if self.pivot is not None:
            return np.asarray(self.pivot, dtype=float)
        return self.mesh.centroid

    @property
    def point(self):
        """(3,) the part's 3D point in model space."""
        x, y = self.base_anchor
        return np.array([x, y, self.z])

    def bulk(self):
        """(3, 3) the bulk ellipsoid: model-space columns are its semi-axes."""
        if self.radii is None:
            extent = 0.5 * np.ptp(self.mesh.vertices, axis=0)
        else:
            extent = np.asarray(self.radii, dtype=float)
        frame = axis_rotation("y", self.facing[0]) @ axis_rotation("x", -self.facing[1])
        return frame @ np.diag([extent[0], extent[1], self.thickness])


@dataclass
class View:
    """A key view: a name and a rotation (a preset name, or yaw/pitch/roll in degrees)."""

    name: str
    yaw: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    preset: str = None

    @property
    def rotation(self):
        """(3, 3) model to camera."""
        if self.preset is not None:
            return euler_to_matrix(*NAMED_VIEWS[self.preset])
        return euler_to_matrix(self.yaw, self.pitch, self.roll)

    def spec(self):
        """The view's ``"rotation"`` object in the file."""
        if self.preset is not None:
            return {"preset": self.preset}
        return {"yaw": self.yaw, "pitch": self.pitch, "roll": self.roll}


def limb(name, tube, color, depth_bias=0.0, anchor_at_root=False):
    """A part drawn as a tube along a 3D curve (arms, legs, tails).

    Its 3D point is the base anchor with the mean depth of the curve; with
    `anchor_at_root` the anchor is given instead, at the curve's first point
    (written as ``"anchor"`` in every view).
    """
    if anchor_at_root:
        root = tube.curve[0]
        return Part(name=name, mesh=tube.mesh, color=color, z=float(root[2]), depth_bias=depth_bias,
                    tube=tube, pivot=(float(root[0]), float(root[1])))
    z = float(tube.curve[:, 2].mean())
    return Part(name=name, mesh=tube.mesh, color=color, z=z, depth_bias=depth_bias, tube=tube)


def named(name, preset=None):
    """A key view at one of the six named rotations (front, right, left, back, top, bottom)."""
    return View(name=name, preset=preset or name)


@dataclass
class Look:
    """How one part looks in one key view, beyond what its 3D placement gives.

    Attributes
    ----------
    warp : callable or None
        ``(n, 2) -> (n, 2)`` on the base drawing relative to its anchor,
        before the view's linear map (the part's own frame).
    after : callable or None
        ``(n, 2) -> (n, 2)`` relative to the anchor, after the map (screen frame).
    shift : (2,) floats
        A deliberate 2D anchor distortion in this view, screen units.
    at : (2,) floats or None
        Where the anchor goes in this view (screen units), instead of where
        the part's 3D point projects: a deliberate distortion given absolutely.
    linear : (2, 2) array or None
        Replaces the rig's linear map.
    color : str or None
    hidden : bool
    """

    warp: object = None
    after: object = None
    shift: tuple = (0.0, 0.0)
    at: tuple = None
    linear: object = None
    color: str = None
    hidden: bool = False


@dataclass
class Motion:
    """A rigid 3D motion of a part in one pose: rotate about `pivot`, then translate.

    Attributes
    ----------
    pivot : (3,) floats
    rotation : (3, 3) array
    translate : (3,) floats
    """

    pivot: tuple = (0.0, 0.0, 0.0)
    rotation: object = None
    translate: tuple = (0.0, 0.0, 0.0)

    def matrix(self):
        return np.eye(3) if self.rotation is None else np.asarray(self.rotation, dtype=float)

    def apply(self, points):
        """(..., 3) -> (..., 3) moved points."""
        pivot = np.asarray(self.pivot, dtype=float)
        moved = (np.asarray(points, dtype=float) - pivot) @ self.matrix().T
        return pivot + moved + np.asarray(self.translate, dtype=float)


@dataclass
class Pose:
    """One pose of an animation: a time, its key views, and how parts move and look."""

    name: str
    time: float
    views: list
    motions: dict = field(default_factory=dict)
    looks: dict = field(default_factory=dict)


@dataclass
class Character:
    """A whole sample model.

    Attributes
    ----------
    name : str
    parts : list of Part
    poses : list of Pose
        One pose without a name for models with plain ``"views"``.
    loop : bool or None
        Written only for posed models.
    scale : float
        Everything is drawn in the units the script uses, then scaled by this
        when written (so a flat character can still be a few hundred units tall).
    """

    name: str
    parts: list
    poses: list
    loop: bool = None
    posed: bool = False
    scale: float = 1.0

    @property
    def base_view(self):
        return self.poses[0].views[0].name


def still(name, parts, views, looks=None, scale=1.0):
    """A character with one set of key views (no animation)."""
    return Character(name=name, parts=parts, poses=[Pose(name="default", time=0.0, views=views, looks=looks or {})],
                     scale=scale)


def animated(name, parts, poses, loop=True, scale=1.0):
    """A character with poses over time."""
    return Character(name=name, parts=parts, poses=poses, loop=loop, posed=True, scale=scale)


# ---------------------------------------------------------------------------
# Geometry of one part in one view
# ---------------------------------------------------------------------------

def axis_rotation(axis, degrees):
    """(3, 3) rotation about a model axis ("x", "y" or "z"), right-handed.

    About x, a positive angle turns +y toward +z (a nod down toward the viewer,
    seen from the front); about y, it turns +z toward +x.
    """
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    if axis == "z":
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    raise ValueError(f"axis must be x, y or z, got {axis!r}")


def _spd_sqrt(C):
    """Square root of a symmetric positive-definite 2x2 matrix."""
    w, V = np.linalg.eigh(C)
    return (V * np.sqrt(np.maximum(w, 1e-12))) @ V.T


def _spd_inv_sqrt(C):
    w, V = np.linalg.eigh(C)
    return (V / np.sqrt(np.maximum(w, 1e-12))) @ V.T


def bulk_map(bulk_base, R_base, bulk_view, R_view, roll_degrees):
    """The 2x2 map from a bulk's base-view outline to its outline in another view.

    With ``G = Pi R M`` the projected semi-axes, ``C = G G^T`` is the outline
    ellipse. The map is ``L = U S`` with U the rotation of the best linear fit
    ``H = G1 G0^+`` (or the view's roll where that fit has no clear rotation,
    as when a face is seen from behind) and S symmetric positive-definite,
    chosen so that ``L C0 L^T = C1``: the base outline lands exactly on the
    view's outline, and ``det L > 0``.

    Parameters
    ----------
    bulk_base, bulk_view : (3, 3) arrays
        Semi-axes (columns) in model space, in the base pose and this pose.
    R_base, R_view : (3, 3) arrays
    roll_degrees : float

    Returns
    -------
    L : (2, 2) array
    """
    G0 = R_base[:2] @ bulk_base
    G1 = R_view[:2] @ bulk_view
    C0 = G0 @ G0.T
    C1 = G1 @ G1.T
    H = G1 @ G0.T @ np.linalg.inv(C0)
    cos_part, sin_part = H[0, 0] + H[1, 1], H[1, 0] - H[0, 1]
    if math.hypot(cos_part, sin_part) > 0.3:
        phi = math.atan2(sin_part, cos_part)
    else:
        phi = math.radians(roll_degrees)
    U = mk.rotation_2d(math.degrees(phi))
    Cu = U.T @ C1 @ U
    root0, inv_root0 = _spd_sqrt(C0), _spd_inv_sqrt(C0)
    S = inv_root0 @ _spd_sqrt(root0 @ Cu @ root0) @ inv_root0
    return U @ S


def _base_index(pose, base_view):
    return [v.name for v in pose.views].index(base_view)


def part_in_view(part, view, is_base, motion, look):
    """A part's shape and anchor in one key view.

    Returns
    -------
    shape : (n, 2) array
        Placed vertices, model units.
    anchor : (2,) array
        Where the shape's anchor is (the pivot for parts with one, else the
        area-weighted centroid of `shape`).
    """
    R = view.rotation
    _, _, roll = matrix_to_euler(R)
    point = part.point if motion is None else motion.apply(part.point)
    anchor = R[:2] @ point if look.at is None else np.asarray(look.at, dtype=float)
    anchor = anchor + np.asarray(look.shift, dtype=float)
    local = part.mesh.vertices - part.base_anchor
    if is_base:
        # The reader holds the base view of every pose to the mesh itself.
        if any(x is not None for x in (look.warp, look.after, look.linear, look.at)) or any(look.shift):
            raise ValueError(f"{part.name}: the base view's drawing is the mesh; it cannot be moved or reshaped")
        return part.mesh.vertices.copy(), part.base_anchor
    if part.tube is not None:
        shape = part.tube.shape(R, None if motion is None else motion.apply)
        if look.after is not None:
            center = mk.area_centroid(shape, part.mesh.triangles)
            shape = center + look.after(shape - center)
        shape = shape + np.asarray(look.shift, dtype=float)
        if part.pivot is not None:
            return shape, anchor
        return shape, mk.area_centroid(shape, part.mesh.triangles)
    if look.warp is not None:
        local = look.warp(local)
    if look.linear is not None:
        L = np.asarray(look.linear, dtype=float)
    elif part.thickness is None:
        L = mk.rotation_2d(roll)
    else:
        bulk = part.bulk()
        bulk_view = bulk if motion is None else motion.matrix() @ bulk
        L = bulk_map(bulk, np.eye(3), bulk_view, R, roll)
    local = local @ L.T
    if look.after is not None:
        local = look.after(local)
    if part.pivot is None:
        local = local - mk.area_centroid(local, part.mesh.triangles)
    return anchor + local, anchor


# ---------------------------------------------------------------------------
# The source-format document
# ---------------------------------------------------------------------------

def _similarity(base, shape, pivot):
    """If `shape` is `base` scaled, rotated and moved about `pivot`, its transform; else None.

    Returns
    -------
    transform : dict or None
        ``{"translate": [x, y], "rotate": degrees, "scale": s}`` (identity
        fields left out), matching the file format's definition.
    """
    zb = (base[:, 0] - pivot[0]) + 1j * (base[:, 1] - pivot[1])
    zs = (shape[:, 0] - pivot[0]) + 1j * (shape[:, 1] - pivot[1])
    zb_mean, zs_mean = zb.mean(), zs.mean()
    a = np.vdot(zb - zb_mean, zs - zs_mean) / np.vdot(zb - zb_mean, zb - zb_mean)
    t = zs_mean - a * zb_mean
    size = float(np.abs(zb).max())
    if np.abs(a * zb + t - zs).max() > 1e-7 * max(size, 1.0):
        return None
    out = {}
    if abs(t) > 1e-9:
        out["translate"] = [float(t.real), float(t.imag)]
    angle = math.degrees(math.atan2(a.imag, a.real))
    if abs(angle) > 1e-9:
        out["rotate"] = angle
    if abs(abs(a) - 1.0) > 1e-9:
        out["scale"] = float(abs(a))
    return out


def _entry(part, shape, anchor, is_base, look, scale):
    entry = {}
    base = part.mesh.vertices * scale
    shape = shape * scale
    anchor = anchor * scale
    transform = _similarity(base, shape, part.base_anchor * scale)
    if is_base:
        pass  # the mesh itself
    elif transform is not None:
        if transform:
            entry["transform"] = transform
    else:
        entry["vertices"] = shape
    if part.pivot is not None:
        entry["anchor"] = anchor
    if part.layer is not None:
        entry["depth"] = float(part.layer) * scale
    if look.color is not None and look.color != part.color:
        entry["color"] = look.color
    if look.hidden:
        entry["hidden"] = True
    return entry


def build_document(character):
    """The character as a source-format dict (numbers not yet rounded).

    Returns
    -------
    document : dict
    stats : dict
        ``"min_area_ratio"``: the smallest ratio of a triangle's area in any
        view to its base area (how close a key view comes to collapsing a
        triangle); ``"worst"``: which part and view that is.
    """
    base_view = character.base_view
    min_ratio = math.inf
    pose_docs = []
    for pose in character.poses:
        views = []
        base_index = _base_index(pose, base_view)
        for j, view in enumerate(pose.views):
            entries = {}
            for part in character.parts:
                look = pose.looks.get((part.name, view.name), Look())
                motion = pose.motions.get(part.name)
                shape, anchor = part_in_view(part, view, j == base_index, motion, look)
                ratio = mk.signed_areas(shape, part.mesh.triangles) / mk.signed_areas(part.mesh.vertices, part.mesh.triangles)
                if ratio.min() < min_ratio:
                    min_ratio, worst = float(ratio.min()), f"{part.name} in {pose.name}/{view.name}"
                entries[part.name] = _entry(part, shape, anchor, j == base_index, look, character.scale)
            views.append({"name": view.name, "rotation": view.spec(), "parts": entries})
        pose_docs.append(views)
    doc = {
        "format": "toon25d/model",
        "version": 1,
        "name": character.name,
        "base_view": base_view,
        "alpha": -4,
        "parts": [{"name": p.name, "color": p.color, "depth_bias": float(p.depth_bias) * character.scale,
                   "mesh": {"vertices": p.mesh.vertices * character.scale, "triangles": p.mesh.triangles}}
                  for p in character.parts],
    }
    if character.posed:
        doc["poses"] = [{"name": pose.name, "time": pose.time, "views": views}
                        for pose, views in zip(character.poses, pose_docs)]
        doc["loop"] = bool(character.loop)
    else:
        doc["views"] = pose_docs[0]
    return doc, {"min_area_ratio": min_ratio, "worst": worst}


def _plain(value):
    """Numbers rounded to `DECIMALS`, arrays to lists, -0.0 to 0.0."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = round(float(value), DECIMALS)
        return 0.0 if x == 0 else x
    return value


def _is_flat(value):
    """A list of numbers, or of lists of numbers: written on one line."""
    return isinstance(value, list) and all(
        isinstance(v, (int, float)) or (isinstance(v, list) and all(isinstance(u, (int, float)) for u in v))
        for v in value)


def dumps(document):
    """The document as text: keys sorted, objects indented, number lists on one line.

    Returns
    -------
    text : str
        Ends with a newline; the same document always gives the same text.
    """
    def write(value, indent):
        pad = "  " * indent
        if isinstance(value, dict):
            if not value:
                return "{}"
            items = [f'{pad}  {json.dumps(k)}: {write(value[k], indent + 1)}' for k in sorted(value)]
            return "{\n" + ",\n".join(items) + "\n" + pad + "}"
        if isinstance(value, list) and not _is_flat(value):
            items = [f"{pad}  {write(v, indent + 1)}" for v in value]
            return "[\n" + ",\n".join(items) + "\n" + pad + "]"
        return json.dumps(value, separators=(",", ":"), allow_nan=False)
    return write(document, 0) + "\n"


def render(character):
    """The character's file contents, after checking it with the project's reader.

    Returns
    -------
    text : str
    stats : dict
        From `build_document`.

    Raises
    ------
    toon25d.core.ModelError
        If the reader finds any problem (nothing is written then).
    ValueError
        If a key view comes within 3% of collapsing a triangle.
    """
    doc, stats = build_document(character)
    if stats["min_area_ratio"] < 0.03:
        raise ValueError(f"{character.name}: a triangle of {stats['worst']} shrinks to "
                         f"{stats['min_area_ratio']:.3f} of its base area")
    text = dumps(_plain(doc))
    parse_model(json.loads(text), source=character.name)
    return text, stats


def save(character, folder):
    """Write ``<folder>/<name>.toon.json`` atomically.

    Returns
    -------
    path : str
    """
    text, _ = render(character)
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f"{character.name}.toon.json")
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{character.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; a sample is for everyone to read
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


def main(build, argv=None):
    """Command-line entry of a ``make_<name>.py`` script: write the model into a folder.

    Parameters
    ----------
    build : callable
        ``() -> Character``.
    argv : list of str, optional
        ``[--out FOLDER]``; the default folder is the script's own.
    """
    import argparse
    parser = argparse.ArgumentParser(description="write a sample model")
    parser.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)),
                        help="folder to write <name>.toon.json into (default: samples/)")
    args = parser.parse_args(argv)
    print(save(build(), args.out))
