"""reference_reader: a toon25d `.glb` read back through its file format only (docs/file-format.md).

A test oracle, for trusted files only: the round-trip tests read the exporter's
own output with it, through standard glTF (pygltflib) and the root extension
`TOON25D_view_grid`, never the solver, as an independent second reader of the
format. It checks little (a missing field is a KeyError, sizes are not bounded,
every buffer view is read from the BIN chunk whatever its buffer), so nothing
that reads a user's file uses it: `toon25d inspect`, the viewers and the player
read through the one hardened loader, `toon25d.runtime.load_character`.
"""
import re
from dataclasses import dataclass

import numpy as np
import pygltflib

from toon25d.file_format.srgb import linear_to_srgb
from toon25d.exporter.grid_extension import NAME as EXTENSION, VERSION

_DTYPES = {
    pygltflib.BYTE: np.int8, pygltflib.UNSIGNED_BYTE: np.uint8, pygltflib.SHORT: np.int16,
    pygltflib.UNSIGNED_SHORT: np.uint16, pygltflib.UNSIGNED_INT: np.uint32, pygltflib.FLOAT: np.float32,
}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_POINTER = re.compile(r"^/materials/(\d+)/pbrMetallicRoughness/baseColorFactor$")


class GlbFormatError(ValueError):
    """A file that is not a toon25d view-grid GLB, or is inconsistent; the message says where."""


@dataclass
class PartData:
    """One part as the file has it (scene units)."""

    name: str
    node: int
    mesh: int
    material: int
    rest: np.ndarray  # (n, 2)
    triangles: np.ndarray  # (F, 3)
    targets: np.ndarray  # (T, n, 2)
    target_names: list
    base_weights: np.ndarray
    base_color: np.ndarray  # linear RGBA
    alpha_mode: str
    info: dict  # the extension's entry


@dataclass
class PoseData:
    """One pose's cells as the file has them. N = cellCount, P = parts.

    Attributes
    ----------
    translation : (N, P, 3)
    rotation : (N, P, 4)
    scale : (N, P, 3)
    weights : list of P (N, T_i) arrays
    pointer_colors : dict
        Part index -> (N, 4) linear RGBA from KHR_animation_pointer channels.
    view_weights : (N, K_pose)
    colors : (N, P, 4)
        sRGB straight alpha, the extension's table.
    """

    name: str
    time: float
    animation: int
    translation: np.ndarray
    rotation: np.ndarray
    scale: np.ndarray
    weights: list
    pointer_colors: dict
    view_weights: np.ndarray
    colors: np.ndarray


@dataclass
class GridFile:
    """A whole file: the glTF document, the extension, the parts and the poses."""

    gltf: object
    extension: dict
    parts: list
    poses: list
    size: int

    @property
    def cell_count(self):
        return int(self.extension["cellCount"])

    def axis(self, name):
        return self.extension["axes"][name]

    def axis_values(self, name):
        """The cells' angles on an axis: its "values" on a refined axis, else start + i * step."""
        ax = self.axis(name)
        if "values" in ax:
            return np.array(ax["values"], dtype=float)
        return ax["start"] + ax["step"] * np.arange(ax["count"])

    def coarse_cells(self, name):
        """Index of each coarse node start + m * step among the axis's cells (format page: limited mode)."""
        ax = self.axis(name)
        if "values" not in ax:
            return np.arange(ax["count"])
        values = self.axis_values(name)
        n = round(360.0 / ax["step"]) if ax["wrap"] else round((values[-1] - ax["start"]) / ax["step"]) + 1
        nodes = ax["start"] + ax["step"] * np.arange(n)
        i = np.abs(values[None, :] - nodes[:, None]).argmin(axis=1)
        if np.abs(values[i] - nodes).max() > 1e-6:
            raise GlbFormatError(f"axes.{name}.values: a coarse node is missing")
        return i

    def cell_angles(self, k):
        """(yaw, pitch, roll) of cell k, from the axes and the cell order."""
        a = self.extension["axes"]
        n_pitch, n_roll = a["pitch"]["count"], a["roll"]["count"]
        i_roll = k % n_roll
        i_pitch = (k // n_roll) % n_pitch
        i_yaw = k // (n_roll * n_pitch)
        return tuple(float(self.axis_values(name)[i]) for name, i in (("yaw", i_yaw), ("pitch", i_pitch), ("roll", i_roll)))

    def cell_index(self, yaw, pitch, roll=0.0):
        """Limited mode (format page 2.2): the nearest coarse cell to canonical angles."""
        a = self.extension["axes"]

        def nearest(name, angle):
            ax = a[name]
            coarse = self.coarse_cells(name)
            m = int(np.round((angle - ax["start"]) / ax["step"]))
            return int(coarse[m % len(coarse) if ax["wrap"] else min(max(m, 0), len(coarse) - 1)])

        i_roll = nearest("roll", roll) if self.extension["rollMode"] == "baked" else 0
        return (nearest("yaw", yaw) * a["pitch"]["count"] + nearest("pitch", pitch)) * a["roll"]["count"] + i_roll

    def neighbours(self, name, angle):
        """Smooth mode on one axis (format page 2.3): [(i0, 1 - t), (i1, t)], from the cells' angles."""
        ax = self.axis(name)
        values = self.axis_values(name)
        n = len(values)
        if ax["wrap"]:
            a = ax["start"] + np.mod(angle - ax["start"], 360.0)
            ends = np.append(values, ax["start"] + 360.0)  # the last interval wraps to cell 0
            i0 = min(int(np.searchsorted(ends, a, side="right")) - 1, n - 1)
            t = (a - ends[i0]) / (ends[i0 + 1] - ends[i0])
            return [(i0, 1.0 - t), ((i0 + 1) % n, t)]
        if angle <= values[0]:
            return [(0, 1.0), (0, 0.0)]
        if angle >= values[-1]:
            return [(n - 1, 1.0), (n - 1, 0.0)]
        i0 = int(np.searchsorted(values, angle, side="right")) - 1
        t = (angle - values[i0]) / (values[i0 + 1] - values[i0])
        return [(i0, 1.0 - t), (i0 + 1, t)]

    def local_vertices(self, pose, cell, part):
        """A part's vertices at a cell in its node frame: rest + sum_t w_t target_t, (n, 2)."""
        p = self.parts[part]
        w = self.poses[pose].weights[part][cell].astype(float)
        return p.rest.astype(float) + np.tensordot(w, p.targets.astype(float), axes=1)

    def placed_vertices(self, pose, cell, part):
        """A part's vertices at a cell in the root frame: translation + Rz(roll) local, (n, 2)."""
        data = self.poses[pose]
        q = data.rotation[cell, part].astype(float)
        x, y, z, w = q
        # The full quaternion rotation restricted to the plane (x = y = 0 for a roll).
        rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w)], [2 * (x * y + z * w), 1 - 2 * (x * x + z * z)]])
        return data.translation[cell, part, :2].astype(float) + self.local_vertices(pose, cell, part) @ rot.T

    def roll_degrees(self, pose, cell, part=0):
        q = self.poses[pose].rotation[cell, part].astype(float)
        return float(np.degrees(2.0 * np.arctan2(q[2], q[3])))


def read_accessor(gltf, blob, index):
    """An accessor's elements as a float or integer array of shape (count, width); normalized ints become floats."""
    acc = gltf.accessors[index]
    width = _WIDTH[acc.type]
    dtype = np.dtype(_DTYPES[acc.componentType]).newbyteorder("<")
    if acc.sparse is not None:
        raise GlbFormatError(f"accessors[{index}]: sparse accessors are not used by toon25d files")
    if acc.bufferView is None:
        out = np.zeros((acc.count, width), dtype=dtype)
    else:
        view = gltf.bufferViews[acc.bufferView]
        start = (view.byteOffset or 0) + (acc.byteOffset or 0)
        elem = dtype.itemsize * width
        stride = view.byteStride or elem
        end = start + stride * (acc.count - 1) + elem if acc.count else start
        if end > (view.byteOffset or 0) + view.byteLength or end > len(blob):
            raise GlbFormatError(f"accessors[{index}]: runs past its bufferView")
        raw = np.frombuffer(blob, dtype=np.uint8, count=end - start, offset=start)
        if stride == elem:
            out = raw.view(dtype).reshape(acc.count, width)
        else:
            rows = np.lib.stride_tricks.as_strided(raw, shape=(acc.count, elem), strides=(stride, 1))
            out = np.ascontiguousarray(rows).view(dtype).reshape(acc.count, width)
    if acc.normalized:
        info = np.iinfo(dtype)
        out = out.astype(float) / info.max
        if info.min < 0:
            out = np.maximum(out, -1.0)
    return out


def read_glb(path):
    """Read a toon25d `.glb` through its format.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    grid_file : GridFile

    Raises
    ------
    GlbFormatError
        Not a GLB, no `TOON25D_view_grid`, an unknown version, or tables that
        do not match the grid.
    """
    path = str(path)
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"glTF":
        raise GlbFormatError(f"{path}: not a GLB file (no 'glTF' magic)")
    try:
        gltf = pygltflib.GLTF2.load_from_bytes(data)
    except Exception as e:  # noqa: BLE001  pygltflib raises assorted exceptions on corrupt input
        raise GlbFormatError(f"{path}: cannot parse the GLB: {e}") from None
    ext = (gltf.extensions or {}).get(EXTENSION)
    if ext is None:
        raise GlbFormatError(f"{path}: no {EXTENSION} extension (not a toon25d export)")
    if int(ext.get("version", 0)) != VERSION:
        raise GlbFormatError(f"{path}: {EXTENSION} version {ext.get('version')!r}; this reader knows version {VERSION}")
    blob = gltf.binary_blob() or b""

    def read(i):
        return read_accessor(gltf, blob, i)

    N = int(ext["cellCount"])

    parts = []
    node_part, material_part = {}, {}
    for i, info in enumerate(ext["parts"]):
        mesh = gltf.meshes[info["mesh"]]
        prim = mesh.primitives[0]
        rest = read(prim.attributes.POSITION)[:, :2]
        tris = read(prim.indices).reshape(-1, 3).astype(np.int64)
        targets = []
        for t in prim.targets:
            acc = t["POSITION"] if isinstance(t, dict) else t.POSITION
            targets.append(read(acc)[:, :2])
        material = gltf.materials[info["material"]]
        parts.append(PartData(
            name=info["name"], node=info["node"], mesh=info["mesh"], material=info["material"], rest=rest,
            triangles=tris, targets=np.array(targets).reshape(len(targets), len(rest), 2),
            target_names=list((mesh.extras or {}).get("targetNames", [])),
            base_weights=np.array(mesh.weights or [], dtype=float),
            base_color=np.array(material.pbrMetallicRoughness.baseColorFactor, dtype=float),
            alpha_mode=material.alphaMode or "OPAQUE", info=info))
        node_part[info["node"]] = i
        material_part[info["material"]] = i

    P = len(parts)
    poses = []
    for p, pinfo in enumerate(ext["poses"]):
        anim = gltf.animations[pinfo["animation"]]
        translation = np.full((N, P, 3), np.nan)
        rotation = np.full((N, P, 4), np.nan)
        scale = np.full((N, P, 3), np.nan)
        weights = [None] * P
        pointer_colors = {}
        for c, ch in enumerate(anim.channels):
            sampler = anim.samplers[ch.sampler]
            if sampler.interpolation != pygltflib.ANIM_STEP:
                raise GlbFormatError(f"animations[{pinfo['animation']}].samplers[{ch.sampler}]: expected STEP")
            times = read(sampler.input)[:, 0]
            if len(times) != N + 1:
                raise GlbFormatError(f"animations[{pinfo['animation']}].samplers[{ch.sampler}]: {len(times)} keys, "
                                     f"expected cellCount + 1 = {N + 1}")
            out = read(sampler.output)
            target = ch.target
            if target.path == "pointer":
                pointer = (target.extensions or {}).get("KHR_animation_pointer", {}).get("pointer", "")
                m = _POINTER.match(pointer)
                if m is None or int(m.group(1)) not in material_part:
                    raise GlbFormatError(f"animations[{pinfo['animation']}].channels[{c}]: unexpected pointer {pointer!r}")
                pointer_colors[material_part[int(m.group(1))]] = out[:N]
                continue
            i = node_part.get(target.node)
            if i is None:
                raise GlbFormatError(f"animations[{pinfo['animation']}].channels[{c}]: node {target.node} is not a part")
            if target.path == "translation":
                translation[:, i] = out[:N]
            elif target.path == "rotation":
                rotation[:, i] = out[:N]
            elif target.path == "scale":
                scale[:, i] = out[:N]
            elif target.path == "weights":
                T = len(parts[i].targets)
                weights[i] = out.reshape(N + 1, T)[:N]
        missing = [parts[i].name for i in range(P) if weights[i] is None or np.isnan(translation[:, i]).any()
                   or np.isnan(rotation[:, i]).any() or np.isnan(scale[:, i]).any()]
        if missing:
            raise GlbFormatError(f"animations[{pinfo['animation']}]: parts without all four channels: {', '.join(missing)}")
        K = sum(1 for k in ext["keyViews"] if k["pose"] == p)
        view_weights = read(pinfo["viewWeights"]).reshape(N, K)
        colors = read(pinfo["colors"]).reshape(N, P, 4)
        poses.append(PoseData(name=pinfo["name"], time=float(pinfo["time"]), animation=pinfo["animation"],
                              translation=translation, rotation=rotation, scale=scale, weights=weights,
                              pointer_colors=pointer_colors, view_weights=view_weights, colors=colors))
    return GridFile(gltf=gltf, extension=ext, parts=parts, poses=poses, size=len(data))


def pose_shares(grid_file, time):
    """Which poses a time blends, and how much (format page section 5): list of (pose, share)."""
    ext = grid_file.extension
    times = [p["time"] for p in ext["poses"]]
    n = len(times)
    if n == 1:
        return [(0, 1.0)]
    t = float(time)
    if ext["loop"]:
        t = times[0] + np.mod(t - times[0], ext["duration"])
        if t >= times[-1]:
            u = (t - times[-1]) / (times[0] + ext["duration"] - times[-1])
            return [(n - 1, 1.0 - u), (0, u)]
    if t <= times[0]:
        return [(0, 1.0)]
    if t >= times[-1]:
        return [(n - 1, 1.0)]
    k = int(np.searchsorted(times, t, side="right")) - 1
    u = (t - times[k]) / (times[k + 1] - times[k])
    return [(k, 1.0 - u), (k + 1, u)]


def srgb_from_pointer(linear_rgba):
    """A KHR_animation_pointer (linear) color back in sRGB, to compare with the table."""
    return linear_to_srgb(linear_rgba)
