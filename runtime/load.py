"""load: a toon25d `.glb` into a `Character` (numpy arrays), trusting nothing.

Reads the GLB container (`glb_container`), the glTF JSON through located,
typed reads (`json_at`), the binary data through bounds-checked accessors
(`gltf_data`), and the root extension ``TOON25D_view_grid`` as
docs/file-format.md describes it: every field of the extension against its
schema (exporter/TOON25D_view_grid.schema.json: type, range, required) and
against the rest of the file (cellCount and the axes, one distortion per key
view and one anchor per pose, the fidelity record's cell count, the parts'
color channels, ...). Fields the schema does not know are ignored, as glTF
readers do. The work is bounded before it starts: the file, the JSON and every
list the loader walks are capped. Any problem is one `LoadError` naming where
it is; no other exception escapes `load_character` (a last-resort guard turns
an unexpected one into a `LoadError` too, so a hostile file never shows a
traceback).
"""
import math
import os
import re
from typing import Optional, Union

import numpy as np

from toon25d.file_format.grid_axis import ScalarAxis
from toon25d.file_format.key_view import KeyViewRecord
from toon25d.file_format.srgb import linear_to_srgb

from .character import Camera, Character, PartMesh, PoseTables
from .errors import LoadError
from .glb_container import MAX_FILE_BYTES, NotARegularFile, parse_glb, read_regular
from .gltf_data import FLOAT, INDEX_TYPES, GltfData
from .json_at import At
from .view_cells import GridAxes

EXTENSION = "TOON25D_view_grid"
FORMAT_MAJOR = 1
FRACTIONS = (FLOAT, 5121, 5123)  # float, or normalized unsigned byte / short (the color table is 16-bit)
SUPPORTED_REQUIRED = {"KHR_materials_unlit"}  # extensions we can honour if a file requires them

# Caps on what one file may ask the player to hold.
MAX_PARTS = 4096
MAX_TARGETS = 256
MAX_VERTICES = 2**21
MAX_TRIANGLES = 2**22
MAX_CELLS = 2**20
MAX_AXIS_VALUES = 65536  # cells of one refined axis (the cell limit still bounds the whole grid)
MAX_TABLE_FLOATS = 2**26  # all poses' per-cell tables together (256 MiB as float32)
MAX_POSES = 256
# Entries of any top-level glTF list (and of an animation's channels or samplers): far over what a
# toon25d file of MAX_PARTS parts needs in practice, and small enough to walk at once.
MAX_ENTRIES = 2**18
TOP_LEVEL_LISTS = ("accessors", "animations", "buffers", "bufferViews", "cameras", "extensionsRequired",
                   "extensionsUsed", "images", "materials", "meshes", "nodes", "samplers", "scenes", "skins",
                   "textures")
COLOR_POINTER = re.compile(r"/materials/([0-9]{1,9})/pbrMetallicRoughness/baseColorFactor")  # (fullmatch)


def load_character(path: Union[str, os.PathLike]) -> Character:
    """Load a `.glb` file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    character : Character

    Raises
    ------
    LoadError
        The file cannot be read or is not a valid toon25d file; the message
        names the file and the place (``accessors[12]: ...``).
    """
    path = os.fspath(path)
    try:
        # Stat'ed before it is opened, opened non-blocking: a FIFO or a device never hangs the loader.
        data = read_regular(path, MAX_FILE_BYTES)
    except NotARegularFile as e:
        raise LoadError("", str(e), path, "unreadable-file") from None
    except OSError as e:
        raise LoadError("", f"cannot read the file: {e.strerror or e}", path, "unreadable-file") from None
    try:
        return load_bytes(data, base_dir=os.path.dirname(os.path.abspath(path)))
    except LoadError as e:
        raise e.located(path) from None


def load_bytes(data: Union[bytes, memoryview], base_dir: Optional[str] = None) -> Character:
    """Load a `.glb` from bytes (external buffers only if `base_dir` is given).

    Returns
    -------
    character : Character

    Raises
    ------
    LoadError
    """
    try:
        doc_json, bin_chunk = parse_glb(data)
        return _Reader(At(doc_json), GltfData(At(doc_json), bin_chunk, base_dir), len(data)).character()
    except LoadError:
        raise
    except (MemoryError, RecursionError) as e:
        raise LoadError("glTF", f"the file asks for more than the player can hold ({type(e).__name__})",
                        code="over-limit") from None
    except Exception as e:  # noqa: BLE001  the guard the module docstring promises
        raise LoadError("glTF", f"unreadable file ({type(e).__name__}: {e})", code="unexpected") from None


def _node_matrix(node):
    """(4, 4) local matrix of a node (``matrix`` or TRS)."""
    if node.has("matrix"):
        m = np.array(node.key("matrix").as_numbers(16)).reshape(4, 4).T  # glTF matrices are column-major
        return m
    t = node.key("translation", [0.0, 0.0, 0.0]).as_numbers(3)
    q = node.key("rotation", [0.0, 0.0, 0.0, 1.0]).as_numbers(4)
    s = node.key("scale", [1.0, 1.0, 1.0]).as_numbers(3)
    return _trs(t, q, s, node)


def _quat_matrix(q, at=None):
    x, y, z, w = q
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not 0.99 < n < 1.01:
        if at is not None:
            raise at.error(f"rotation quaternion is not unit length (norm {n:.6g})", "out-of-range")
        n = n or 1.0
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def _trs(t, q, s, at=None):
    m = np.eye(4)
    m[:3, :3] = _quat_matrix(q, at) * np.asarray(s, dtype=float)[None, :]
    m[:3, 3] = t
    return m


class _Reader:
    """One pass over a document; every method returns checked values or raises LoadError."""

    def __init__(self, doc, data, file_size=0):
        self.doc = doc
        self.data = data
        self.file_size = file_size

    # ---- top level --------------------------------------------------------
    def character(self):
        doc = self.doc
        self.sizes(doc)
        asset = doc.key("asset")
        version = asset.key("version").as_str()
        if version.split(".")[0] != "2":
            raise asset.key("version").error(f"glTF version {version!r}, only 2.x is supported", "unsupported")
        required = [a.as_str() for a in doc.key("extensionsRequired", []).items()]
        unknown = [r for r in required if r not in SUPPORTED_REQUIRED]
        if unknown:
            raise doc.key("extensionsRequired").error(f"requires {', '.join(unknown)}, which the player does not support",
                                                      "unsupported")
        exts = doc.key("extensions", {})
        if not exts.has(EXTENSION):
            raise exts.error(f"no {EXTENSION} extension: not a toon25d view-grid file (export it with toon25d export)",
                             "not-toon25d")
        used_at = doc.key("extensionsUsed", [])
        used = [a.as_str() for a in used_at.items()]
        for name in [EXTENSION] + required:
            if name not in used:
                raise used_at.error(f"does not list {name}, which the file uses")
        ext = exts.key(EXTENSION)
        self.ext = ext
        major = ext.key("version").as_number()
        if major != FORMAT_MAJOR:
            raise ext.key("version").error(f"format version {major:g}, this player reads version {FORMAT_MAJOR}",
                                           "unsupported")
        self.fields(ext)

        grid = self.grid(ext)
        self.cells = grid.count
        parts_at = ext.key("parts").items(1, MAX_PARTS)
        self.part_count = len(parts_at)
        root = ext.key("root").as_index("nodes", doc)
        n_nodes = len(doc.key("nodes").as_list())
        self.parent = self.node_parents()  # (before anything walks the hierarchy)
        root_node = doc.key("nodes").item(root, "node")
        children = [c.as_int() for c in root_node.key("children", []).items(0, n_nodes)]
        key_views = self.key_views(ext)
        n_poses = len(ext.key("poses").as_list(1))

        parts, meta = [], []
        total_vertices = 0
        for p in parts_at:
            info = self.part_info(p, children)
            mesh = self.part_mesh(info, p)
            total_vertices += len(mesh.rest)
            if total_vertices > MAX_VERTICES:
                raise p.error(f"the parts' meshes add up to over {MAX_VERTICES} vertices", "over-limit")
            parts.append(mesh)
            meta.append(info)
        nodes = [m["node"] for m in meta]
        if len(set(nodes)) != len(nodes):
            raise ext.key("parts").error("two parts share a node")
        max_targets = max(len(m.targets) for m in parts)
        per_cell = self.part_count * (10 + max_targets)
        if per_cell * self.cells * n_poses > MAX_TABLE_FLOATS:
            raise ext.error(f"{n_poses} poses x {self.cells} cells x {self.part_count} parts is more table than "
                            f"the player will hold", "over-limit")
        poses = self.poses(ext, meta, parts, key_views, max_targets)
        loop = ext.key("loop").as_bool()
        duration = ext.key("duration").as_number(lo=0.0)
        if loop and len(poses) > 1 and not duration > poses[-1].time - poses[0].time:
            raise ext.key("duration").error(f"{duration:g} must be longer than the poses' span "
                                            f"({poses[-1].time - poses[0].time:g}) for a loop")

        root_t = np.array(root_node.key("translation", [0.0, 0.0, 0.0]).as_numbers(3))
        root_s = np.array(root_node.key("scale", [1.0, 1.0, 1.0]).as_numbers(3))
        if root_node.has("matrix"):
            m = _node_matrix(root_node)
            if not np.allclose(m[:3, :3], np.diag(np.diag(m[:3, :3]))):
                raise root_node.error("the root node's matrix must be a translation and scale (the player sets its rotation)",
                                      "unsupported")
            root_t, root_s = m[:3, 3].copy(), np.diag(m[:3, :3]).copy()
        camera = self.camera(ext)
        height = ext.key("height").as_number(over=0.0)
        fidelity = ext.key("fidelity")
        return Character(
            name=ext.key("model").as_str(),
            height=height, model_scale=ext.key("modelScale").as_number(over=0.0),
            grid=grid, cell_count=self.cells,
            hidden_alpha=ext.key("hiddenAlpha").as_number(lo=0.0, hi=1.0),
            layer_spacing=ext.key("layering").key("spacing").as_number(over=0.0),
            parts=parts, key_views=key_views, poses=poses, loop=loop, duration=duration,
            root_translation=root_t, root_scale=root_s, camera=camera, max_targets=max_targets,
            fidelity=dict(fidelity.as_dict()), extension={k: v for k, v in ext.value.items() if k != "parts"},
            file_size=self.file_size, extensions_used=used, extensions_required=required)

    def sizes(self, doc):
        """Bound the work before it starts: no top-level list longer than MAX_ENTRIES."""
        for name in TOP_LEVEL_LISTS:
            if doc.has(name) and isinstance(doc.value[name], list) and len(doc.value[name]) > MAX_ENTRIES:
                raise doc.key(name).error(f"{len(doc.value[name])} entries, over the player's limit of {MAX_ENTRIES}",
                                          "over-limit")

    # ---- the extension against its schema and the rest of the file ---------
    def fields(self, ext):
        """Every field of the extension: its type and range (the schema), then how the fields agree."""
        ext.key("generator").as_str()
        ext.key("model").as_str()
        ext.key("modelScale").as_number(over=0.0)
        ext.key("height").as_number(over=0.0)  # the schema allows 0; a drawing 0 high cannot be shown
        ext.key("eulerOrder").as_str(("Rz*Rx*Ry",))
        axes = ext.key("axes")
        for name in ("yaw", "pitch", "roll"):
            a = axes.key(name)
            a.key("start").as_number()
            a.key("step").as_number(over=0.0)
            a.key("count").as_int(lo=1)
            a.key("wrap").as_bool()
        order = [a.as_str() for a in ext.key("cellOrder").items(3, 3)]
        if order != ["yaw", "pitch", "roll"]:
            raise ext.key("cellOrder").error(f"expected [\"yaw\", \"pitch\", \"roll\"], got {order}")
        made = math.prod(axes.key(name).key("count").value for name in ("yaw", "pitch", "roll"))
        if made > MAX_CELLS:
            raise axes.error(f"{made} cells is over the {MAX_CELLS}-cell limit", "over-limit")
        count = ext.key("cellCount").as_int(lo=1)
        if count != made:
            raise ext.key("cellCount").error(f"{count}, but the axes make {made} cells")
        ext.key("cellDuration").as_number(over=0.0)
        ext.key("sampleOffset").as_number(lo=0.0, hi=1.0)
        ext.key("rollMode").as_str(("baked", "inPlane"))
        ext.key("alpha").as_number(under=0.0)
        ext.key("weighting").as_str(("frobenius",))
        ext.key("hiddenAlpha").as_number(lo=0.0, hi=1.0)
        layering = ext.key("layering")
        layering.key("mode").as_str(("depth", "rank"))
        layering.key("spacing").as_number(over=0.0)
        if layering.has("minGap"):
            layering.key("minGap").as_number(over=0.0)
        ext.key("colorSpace").as_str(("sRGB",))
        ext.key("root").as_int(lo=0)
        ext.key("camera").as_int(lo=0)
        base_view = ext.key("baseView").as_str()
        key_views = ext.key("keyViews").items(1, MAX_TARGETS)
        for kv in key_views:
            kv.key("name").as_str()
            kv.key("pose").as_int(lo=0)
            kv.key("yaw").as_number()
            kv.key("pitch").as_number(lo=-90.0, hi=90.0)
            kv.key("roll").as_number()
            kv.key("target").as_int(lo=0)
        poses = ext.key("poses").items(1, MAX_POSES)
        for pose in poses:
            pose.key("name").as_str()
            pose.key("time").as_number()
            pose.key("animation").as_int(lo=0)
            pose.key("viewWeights").as_int(lo=0)
            pose.key("colors").as_int(lo=0)
        ext.key("loop").as_bool()
        ext.key("duration").as_number(lo=0.0)
        K, n_poses = len(key_views), len(poses)
        last_pose = 0
        for j, kv in enumerate(key_views):
            target, pose = kv.key("target").value, kv.key("pose").as_int()
            if target != j:
                raise kv.key("target").error(f"must be {j}: the key views are listed in morph-target order, got {target}")
            if pose >= n_poses:
                raise kv.key("pose").error(f"poses index {pose} out of range (the file has {n_poses} poses)",
                                           "out-of-range")
            if pose < last_pose:
                raise kv.key("pose").error(f"the key views must be listed pose by pose (pose {pose} after pose {last_pose})")
            last_pose = pose
        names = [kv.key("name").value for kv in key_views]
        if not any(n == base_view or n.endswith("/" + base_view) for n in names):
            raise ext.key("baseView").error(f"{base_view!r} is not one of the key views")
        parts = ext.key("parts").items(1, MAX_PARTS)
        for p in parts:
            p.key("name").as_str()
            p.key("node").as_int(lo=0)
            p.key("mesh").as_int(lo=0)
            p.key("material").as_int(lo=0)
            anchors = p.key("anchors3d")
            if len(anchors.as_list()) != n_poses:
                raise anchors.error(f"one anchor per pose: expected {n_poses}, got {len(anchors.value)}", "wrong-count")
            for a in anchors.items():
                a.as_numbers(3)
            distortions = p.key("distortions")
            if len(distortions.as_list()) != K:
                raise distortions.error(f"one distortion per key view: expected {K}, got {len(distortions.value)}",
                                        "wrong-count")
            for d in distortions.items():
                d.as_numbers(2)
            p.key("depthBias").as_number()
            key_targets = p.key("keyTargets").as_int(lo=1)
            if key_targets != K:
                raise p.key("keyTargets").error(f"must be {K}, one per key view, got {key_targets}")
            p.key("correctives").as_int(lo=0)
            p.key("colorAnimated").as_bool()
            self.errors(p.key("fidelity"), ("maxError", "meanError", "keyOnlyMaxError"))
        fidelity = ext.key("fidelity")
        fidelity.key("tolerance").as_number(over=0.0)
        self.errors(fidelity, ("maxError", "meanError"))
        cells = fidelity.key("cells").as_int(lo=1)
        if cells != count * n_poses:
            raise fidelity.key("cells").error(f"{cells}, but {count} cells x {n_poses} poses make {count * n_poses}")
        if fidelity.has("betweenCells"):
            between = fidelity.key("betweenCells")
            between.key("views").as_int(lo=1)
            self.errors(between, ("maxError", "p95Error"))
            between.key("worstView").as_numbers(3)
            worst = between.key("worstPart").as_str()
            if worst not in [p.key("name").value for p in parts]:
                raise between.key("worstPart").error(f"{worst!r} is not one of the parts")

    @staticmethod
    def errors(at, names):
        """An error record: each of `names` a number >= 0, and no mean or percentile over the max."""
        values = {name: at.key(name).as_number(lo=0.0) for name in names}
        for name in ("meanError", "p95Error"):
            if name in values and values[name] > values["maxError"]:
                raise at.key(name).error(f"{values[name]:g} is over maxError {values['maxError']:g}")

    # ---- the grid ---------------------------------------------------------
    def grid(self, ext):
        mode = ext.key("rollMode").as_str(("baked", "inPlane"))
        axes = ext.key("axes")
        out = {}
        for name, wrap_needed in (("yaw", True), ("pitch", False), ("roll", None)):
            a = axes.key(name)
            step = a.key("step").as_number()
            if not 0.1 <= step <= 360:
                raise a.key("step").error(f"step {step:g} degrees is out of range (0.1 to 360)", "out-of-range")
            refined = a.has("values")
            # A refined axis may hold more cells than 360 / step: its extra nodes (the format's cap).
            count = a.key("count").as_int(lo=1, hi=MAX_AXIS_VALUES if refined else 3601)
            start = a.key("start").as_number(-360, 360)
            wrap = a.key("wrap").as_bool()
            if wrap_needed is not None and wrap != wrap_needed:
                raise a.key("wrap").error(f"the {name} axis must {'' if wrap_needed else 'not '}wrap")
            if not refined:
                if wrap and abs(count * step - 360.0) > 1e-6:
                    raise a.error(f"a wrapping axis must cover 360 degrees, {count} x {step:g} does not")
                out[name] = ScalarAxis(start, step, count, wrap)
                continue
            coarse = round(360.0 / step)  # a refined axis: its coarse steps cover the circle
            if wrap and abs(coarse * step - 360.0) > 1e-6:
                raise a.error(f"a wrapping axis must cover 360 degrees, {coarse} coarse steps x {step:g} do not")
            out[name] = self.refined_axis(a, start, step, count, wrap)
        if mode == "inPlane" and (out["roll"].count != 1 or out["roll"].start != 0.0):
            raise axes.key("roll").error("in inPlane roll mode the roll axis must be the single value 0")
        if mode == "baked" and not out["roll"].wrap:
            raise axes.key("roll").error("in baked roll mode the roll axis must wrap")
        # (The cell limit and cellCount are checked once, in `fields`, which runs first: grid.count is
        # the same product of the axes' counts.)
        grid = GridAxes(out["yaw"], out["pitch"], out["roll"], mode)
        self.cell_duration = ext.key("cellDuration").as_number(over=0.0)
        return grid

    @staticmethod
    def refined_axis(a, start, step, count, wrap):
        """A refined axis: its "values", each a number, and the format's rules (`coarse_nodes`)."""
        values_at = a.key("values")
        n = len(values_at.as_list())
        if n != count:  # (before the walk: count is capped, so the list is too)
            raise values_at.error(f"{n} values, but count is {count} (one value per cell)", "wrong-count")
        values = [v.as_number() for v in values_at.items()]
        try:
            return ScalarAxis(start, step, count, wrap, tuple(values))
        except ValueError as e:
            raise values_at.error(str(e)) from None

    def key_views(self, ext):
        out = []
        for kv in ext.key("keyViews").items(1, MAX_TARGETS):
            out.append(KeyViewRecord(kv.key("name").as_str(), kv.key("pose").as_int(lo=0),
                                     kv.key("yaw").as_number(), kv.key("pitch").as_number(),
                                     kv.key("roll").as_number(), kv.key("target").as_int(lo=0, hi=MAX_TARGETS - 1)))
        return out

    # ---- parts ------------------------------------------------------------
    def part_info(self, p, root_children):
        doc = self.doc
        info = {"name": p.key("name").as_str(), "node": p.key("node").as_index("nodes", doc),
                "mesh": p.key("mesh").as_index("meshes", doc)}
        if info["node"] not in root_children:
            raise p.key("node").error(f"node {info['node']} is not a child of the root node")
        node = doc.key("nodes").item(info["node"], "node")
        mesh_of = node.key("mesh", None).value
        if isinstance(mesh_of, bool) or mesh_of != info["mesh"]:
            raise p.key("mesh").error(f"node {info['node']} does not have mesh {info['mesh']}")
        info["material"] = p.key("material").as_index("materials", doc)
        info["colorAnimated"] = p.key("colorAnimated").as_bool()
        info["at"] = p
        return info

    def part_mesh(self, info, p):
        mesh = self.doc.key("meshes").item(info["mesh"], "mesh")
        prim = mesh.key("primitives").items(1, 1)[0]
        mode = prim.key("mode", 4).as_int()
        if mode != 4:
            raise prim.key("mode").error(f"only TRIANGLES (4) are supported, got {mode}", "unsupported")
        if prim.has("material") and prim.key("material").as_int(lo=0) != info["material"]:
            raise prim.key("material").error(f"material {prim.key('material').value}, but the part says "
                                             f"{info['material']}")
        attrs = prim.key("attributes")
        where = f"{mesh.where}.primitives[0]"
        pos = self.data.accessor(attrs.key("POSITION").as_int(lo=0), ("VEC3",), used_as=f"{where}.attributes.POSITION",
                                 max_count=MAX_VERTICES)
        n = len(pos)
        if prim.has("indices"):
            idx = self.data.accessor(prim.key("indices").as_int(lo=0), ("SCALAR",), INDEX_TYPES,
                                     used_as=f"{where}.indices", dtype=np.int64, max_count=3 * MAX_TRIANGLES)[:, 0]
        else:
            idx = np.arange(n, dtype=np.int64)
        if len(idx) % 3 or len(idx) == 0:
            raise prim.error(f"{len(idx)} indices is not a positive multiple of 3 (triangles)", "bad-data")
        if idx.max() >= n:
            raise prim.key("indices", None).error(f"index {int(idx.max())} is out of range for {n} vertices",
                                                  "bad-data")
        vertex_colors = None
        if attrs.has("COLOR_0"):
            # glTF 3.7.2.1: float, or normalized unsigned byte or short; linear. Kept as sRGB straight alpha,
            # the space of the player's colors.
            color_at = attrs.key("COLOR_0")
            lin = self.data.accessor(color_at.as_int(lo=0), ("VEC3", "VEC4"), FRACTIONS, count=n,
                                     used_as=f"{where}.attributes.COLOR_0", allow_normalized=True)
            acc = self.data.accessor_at(color_at.as_int(lo=0))
            if acc.key("componentType").as_int() != FLOAT and not acc.key("normalized", False).as_bool():
                raise color_at.error("COLOR_0 of integer components must be normalized (glTF 3.7.2.1)", "bad-data")
            if lin.min() < -1e-6 or lin.max() > 1 + 1e-6:
                raise color_at.error("COLOR_0 must lie in 0..1", "bad-data")
            rgba = np.ones((n, 4))
            rgba[:, :lin.shape[1]] = np.clip(lin, 0.0, 1.0)
            vertex_colors = linear_to_srgb(rgba)
        targets_at = prim.key("targets", []).items(0, MAX_TARGETS)
        # Before the targets' table is allocated (T x n x 2 floats): each target is n VEC3s to read.
        self.data.check_room(len(targets_at) * n * 3, prim.key("targets", []),
                             f"{len(targets_at)} morph targets x {n} vertices x 3")
        targets = np.zeros((len(targets_at), n, 2))
        for t, tg in enumerate(targets_at):
            a = tg.key("POSITION").as_int(lo=0)
            targets[t] = self.data.accessor(a, ("VEC3",), count=n, used_as=f"{tg.where}.POSITION")[:, :2]
        want = p.key("keyTargets").as_int(lo=0) + p.key("correctives").as_int(lo=0)
        if want != len(targets_at):
            raise p.error(f"keyTargets + correctives = {want}, but mesh {info['mesh']} has {len(targets_at)} targets")
        base_weights = np.zeros(0)
        if mesh.has("weights"):
            w = mesh.key("weights")
            if len(w.as_list()) != len(targets_at):
                raise w.error(f"{len(w.value)} weights for {len(targets_at)} morph targets", "wrong-count")
            base_weights = np.array([a.as_number() for a in w.items()], dtype=float)
        names = mesh.key("extras", {}).key("targetNames", None)
        target_names = [f"target.{t}" for t in range(len(targets_at))]
        if isinstance(names.value, list) and len(names.value) == len(targets_at):
            target_names = [a.as_str() for a in names.items()]
        mat = self.doc.key("materials").item(info["material"], "material")
        alpha_mode = mat.key("alphaMode", "OPAQUE").as_str(("OPAQUE", "BLEND", "MASK"))
        return PartMesh(info["name"], pos[:, :2].copy(), idx.reshape(-1, 3), targets, target_names,
                        alpha_mode == "BLEND", alpha_mode=alpha_mode, base_weights=base_weights,
                        info=dict(p.as_dict()), vertex_colors=vertex_colors)

    # ---- poses and their tables ---------------------------------------------
    def poses(self, ext, meta, parts, key_views, max_targets):
        out = []
        last_time = -math.inf
        for p, pose in enumerate(ext.key("poses").items(1)):
            time = pose.key("time").as_number()
            if time <= last_time:
                raise pose.key("time").error(f"pose times must increase ({time:g} after {last_time:g})")
            last_time = time
            mine = [j for j, k in enumerate(key_views) if k.pose == p]
            anim_index = pose.key("animation").as_index("animations", self.doc)
            tables = self.animation(anim_index, meta, parts, max_targets)
            C, P = self.cells, self.part_count
            vw = self.data.accessor(pose.key("viewWeights").as_int(lo=0), ("SCALAR",), FRACTIONS, count=C * len(mine),
                                    used_as=f"{pose.where}.viewWeights", allow_normalized=True) if mine else np.zeros((0, 1))
            colors = self.data.accessor(pose.key("colors").as_int(lo=0), ("VEC4",), FRACTIONS, count=C * P,
                                        used_as=f"{pose.where}.colors", allow_normalized=True).reshape(C, P, 4)
            if colors.min() < -1e-6 or colors.max() > 1 + 1e-6:
                raise pose.key("colors").error("colors must lie in 0..1", "bad-data")
            name = self.doc.key("animations").item(anim_index).key("name", None).value
            out.append(PoseTables(
                name=pose.key("name").as_str(), time=time, translation=tables["translation"],
                roll=tables["roll"], visible=tables["visible"], weights=tables["weights"],
                colors=np.clip(colors, 0.0, 1.0), view_weights=vw.reshape(C, len(mine)), key_views=mine,
                animation=anim_index, animation_name=name if isinstance(name, str) else None))
        return out

    def animation(self, index, meta, parts, max_targets):
        anim = self.doc.key("animations").item(index, "animation")
        anim.key("samplers").items(1, MAX_ENTRIES)  # checked: a list of 1 to MAX_ENTRIES samplers
        C, P = self.cells, self.part_count
        by_node = {m["node"]: i for i, m in enumerate(meta)}
        found = {}
        colored = {}  # material: its color channel
        for ch in anim.key("channels").items(1, MAX_ENTRIES):
            target = ch.key("target")
            if not target.has("node"):
                # KHR_animation_pointer channels: the material colors (the color table has the values).
                if target.key("path", None).value == "pointer":
                    pointer = target.key("extensions", {}).key("KHR_animation_pointer", {}).key("pointer", None).value
                    m = COLOR_POINTER.fullmatch(pointer) if isinstance(pointer, str) else None
                    if m:
                        material = int(m.group(1))
                        if material in colored:
                            raise ch.error(f"a second color channel for material {material}")
                        colored[material] = ch
                continue
            node = target.key("node").as_int(lo=0)
            path = target.key("path").as_str()
            if node not in by_node or path not in ("translation", "rotation", "scale", "weights"):
                continue
            i = by_node[node]
            if (i, path) in found:
                raise ch.error(f"a second {path} channel for part {meta[i]['name']!r}")
            found[(i, path)] = (ch, anim.key("samplers").item(ch.key("sampler").as_int(lo=0), "sampler"))
        for m in meta:  # (an animated color may have no channel: toon25d export --no-color-channels)
            if not m["colorAnimated"] and m["material"] in colored:
                raise m["at"].key("colorAnimated").error(
                    f"false, but animations[{index}] animates the color of material {m['material']}")
        translation = np.zeros((C, P, 3))
        roll = np.zeros((C, P))
        visible = np.ones((C, P), dtype=bool)
        weights = np.zeros((C, P, max_targets))
        times_checked = set()
        for i, m in enumerate(meta):
            for path in ("translation", "rotation", "scale", "weights"):
                if (i, path) not in found:
                    raise anim.key("channels").error(f"no {path} channel for part {m['name']!r} (node {m['node']})",
                                                     "missing-field")
                ch, sampler = found[(i, path)]
                self.check_sampler(sampler, times_checked)
                out = sampler.key("output").as_int(lo=0)
                used = f"{sampler.where}.output ({path} of part {m['name']!r})"
                if path == "translation":
                    translation[:, i] = self.data.accessor(out, ("VEC3",), count=C + 1, used_as=used)[:C]
                elif path == "rotation":
                    q = self.data.accessor(out, ("VEC4",), (FLOAT, 5120, 5122), count=C + 1, used_as=used,
                                           allow_normalized=True)[:C]
                    if np.abs(q[:, :2]).max() > 1e-4:
                        raise sampler.key("output").error(f"rotations of part {m['name']!r} must be about +Z only",
                                                          "bad-data")
                    norm = np.hypot(q[:, 2], q[:, 3])
                    if norm.min() < 0.9 or norm.max() > 1.1:
                        raise sampler.key("output").error(f"rotations of part {m['name']!r} are not unit quaternions",
                                                          "bad-data")
                    roll[:, i] = 2.0 * np.arctan2(q[:, 2], q[:, 3])
                elif path == "scale":
                    s = self.data.accessor(out, ("VEC3",), count=C + 1, used_as=used)[:C]
                    visible[:, i] = s.max(axis=1) > 0.5
                else:
                    T = len(parts[i].targets)
                    if T:
                        w = self.data.accessor(out, ("SCALAR",), count=(C + 1) * T, used_as=used)
                        weights[:, i, :T] = w[:C * T, 0].reshape(C, T)
        for m in meta:
            if m["material"] in colored:  # what three.js and Blender play: the table's colors, linear
                ch = colored[m["material"]]
                sampler = anim.key("samplers").item(ch.key("sampler").as_int(lo=0), "sampler")
                self.check_sampler(sampler, times_checked)
                c = self.data.accessor(sampler.key("output").as_int(lo=0), ("VEC4",), count=C + 1,
                                       used_as=f"{sampler.where}.output (color of part {m['name']!r})")
                if c.min() < -1e-6 or c.max() > 1 + 1e-6:
                    raise sampler.key("output").error(f"colors of part {m['name']!r} must lie in 0..1", "bad-data")
        if np.abs(translation).max() > 1e6 or np.abs(weights).max() > 1e6:
            raise anim.error("translations or weights of absurd size (over 1e6)", "bad-data")
        return {"translation": translation, "roll": roll, "visible": visible, "weights": weights}

    def check_sampler(self, sampler, times_checked):
        """A view-grid sampler: STEP, and key times of the grid (each input accessor checked once)."""
        interp = sampler.key("interpolation", "LINEAR").as_str()
        if interp != "STEP":
            raise sampler.key("interpolation").error(f"view-grid samplers must be STEP, got {interp}", "unsupported")
        inp = sampler.key("input").as_int(lo=0)
        if inp not in times_checked:
            self.check_times(inp, sampler.key("input"))
            times_checked.add(inp)

    def check_times(self, index, at):
        t = self.data.accessor(index, ("SCALAR",), count=self.cells + 1, used_as=f"{at.where} (key times)")[:, 0]
        expect = np.arange(self.cells + 1) * self.cell_duration
        if np.abs(t - expect).max() > 1e-3 * self.cell_duration:
            k = int(np.argmax(np.abs(t - expect)))
            raise at.error(f"key {k} is at time {t[k]:g}, expected {expect[k]:g} (k * cellDuration)", "bad-data")

    # ---- camera -------------------------------------------------------------
    def camera(self, ext):
        doc = self.doc
        node_index = ext.key("camera").as_index("nodes", doc)
        node = doc.key("nodes").item(node_index, "node")
        cam = doc.key("cameras").item(node.key("camera").as_int(lo=0), "camera")
        if cam.key("type").as_str() != "orthographic":
            raise cam.key("type").error("the player needs an orthographic camera", "unsupported")
        o = cam.key("orthographic")
        xmag, ymag = o.key("xmag").as_number(), o.key("ymag").as_number()
        znear, zfar = o.key("znear").as_number(lo=0.0), o.key("zfar").as_number()
        if not (xmag > 0 and ymag > 0 and zfar > znear):
            raise o.error(f"need xmag, ymag > 0 and zfar > znear, got {xmag:g}, {ymag:g}, {znear:g}, {zfar:g}",
                          "out-of-range")
        world = self.world_matrix(node_index)
        if np.abs(world[:3, :3] - np.eye(3) * np.cbrt(np.linalg.det(world[:3, :3]))).max() > 1e-4:
            raise node.error("the camera must look straight down -Z (no rotation)", "unsupported")
        return Camera(xmag, ymag, znear, zfar, world)

    def node_parents(self):
        """Each node's parent (child index -> parent index), the hierarchy checked to be what glTF
        requires, a forest: every child in range, no node with two parents or listed twice, and no
        cycle (a player that walks the nodes from a scene, as every glTF reader does, would never stop).

        Returns
        -------
        parent : dict of int to int
        """
        nodes = self.doc.key("nodes").items()
        parent = {}
        for i, n in enumerate(nodes):
            for c in n.key("children", []).items(0, len(nodes)):
                ci = c.as_int(lo=0)
                if ci >= len(nodes):
                    raise c.error(f"child {ci} out of range (the file has {len(nodes)} nodes)", "bad-node-tree")
                if ci == i:
                    raise n.key("children").error(f"node {i} is its own child: the node hierarchy has a cycle",
                                                  "bad-node-tree")
                if ci in parent:  # (so the children of all nodes together are at most the nodes)
                    raise c.error(f"node {ci} has two parents" if parent[ci] != i else f"node {ci} is listed twice",
                                  "bad-node-tree")
                parent[ci] = i
        # With at most one parent each, a cycle is a walk up the parents that comes back to a node
        # of the same walk; each node is walked through once (the walk stops at a node seen before).
        walk_of = {}
        for start in range(len(nodes)):
            path, i = [], start
            while i is not None and i not in walk_of:
                walk_of[i] = start
                path.append(i)
                i = parent.get(i)
            if i is not None and walk_of[i] == start:
                ring = path[path.index(i):][::-1]  # each node the parent of the next
                chain = " -> ".join(str(k) for k in ring + ring[:1])
                raise nodes[ring[0]].key("children").error(
                    f"node {chain} (each a child of the one before): the node hierarchy has a cycle", "bad-node-tree")
        return parent

    def world_matrix(self, node_index):
        nodes = self.doc.key("nodes").items()
        m = np.eye(4)
        i = node_index
        while i is not None:  # (node_parents has refused every cycle)
            m = _node_matrix(nodes[i]) @ m
            i = self.parent.get(i)
        return m
