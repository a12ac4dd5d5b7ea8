"""write_glb: a bake laid out as glTF 2.0 (docs/file-format.md is the reader's side).

Layout: one scene; a root node named after the model with one child node per
part (source order), each with its own mesh (rest shape + morph targets) and
unlit material; an orthographic camera node; one animation per pose with STEP
channels translation / rotation / scale / weights per part and
KHR_animation_pointer color channels where a part's color varies; the root
extension `TOON25D_view_grid`. Samplers have ``cellCount + 1`` keys: the last
repeats the last cell so the animation is ``cellCount`` seconds long (see the
format page, section 3.2).

Shared accessors (the same bytes once): the key times (every sampler), byte-equal
rotation and weight tracks (parts that never turn on their own share the roll's
track; parts without correctives share the view weights' track), and an all-ones
scale (every part that is never hidden).
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np
import pygltflib

import toon25d
from toon25d.file_format.srgb import srgb_to_linear

from .bake import Bake
from .gltf_buffer import BufferBuilder, unorm16
from .grid_extension import CELL_DURATION, NAME as EXTENSION, grid_extension

UNLIT = "KHR_materials_unlit"
POINTER = "KHR_animation_pointer"


@dataclass(frozen=True)
class GlbOptions:
    """How to lay a bake out as glTF.

    Attributes
    ----------
    color_channels : bool
        Write KHR_animation_pointer channels for colors that vary (the color
        table in the extension is written in every case).
    camera_margin : float
        Extra room around the character in the camera's view, as a fraction.
    """

    color_channels: bool = True
    camera_margin: float = 0.05


def _hold_last(a):
    """Rows plus a copy of the last row: the extra key at t = cellCount."""
    return np.concatenate([a, a[-1:]], axis=0)


def _alpha_mode(part, options):
    """A part material's ``alphaMode``: BLEND if translucent, MASK if opaque with an animated color.

    Blender's glTF importer (4.2 and 5.0) fails on an unlit OPAQUE material whose
    ``baseColorFactor`` a KHR_animation_pointer channel animates: its unlit node tree has no alpha
    socket for the channel's alpha keys (``UnboundLocalError: alpha_socket``). MASK gets one. The
    part's alpha is 1 in every cell, over the 0.5 cutoff, so MASK draws exactly as OPAQUE would.
    """
    if part.translucent:
        return pygltflib.BLEND
    if part.color_varies and options.color_channels:
        return pygltflib.MASK
    return pygltflib.OPAQUE


def _vertex_colors(buf, colors):
    """A part's ``COLOR_0`` accessor: linear RGB(A) floats, VEC3 where every alpha is 1, VEC4 otherwise.

    glTF 3.7.2.1 allows float or normalized unsigned byte or short. Not 8 bits: the colors are
    linear, where 8 bits would band the dark end of a gradient (the sRGB step near black is 1/3295
    linear). Not 16 bits: a VEC3 of them is 6 bytes, and glTF aligns every vertex attribute's
    elements to 4 bytes (a stride of 8 would pad it to the size of a VEC4).
    """
    lin = srgb_to_linear(np.asarray(colors, dtype=float))
    opaque = bool(np.all(lin[:, 3] >= 1.0))
    values = (lin[:, :3] if opaque else lin).astype(np.float32)
    return buf.accessor(values, "VEC3" if opaque else "VEC4", target=pygltflib.ARRAY_BUFFER)


def build_gltf(bake: Bake, options: Optional[GlbOptions] = None) -> pygltflib.GLTF2:
    """The glTF document of a bake (pygltflib, with its binary blob set).

    Parameters
    ----------
    bake : toon25d.exporter.bake.Bake
    options : GlbOptions, optional

    Returns
    -------
    gltf : pygltflib.GLTF2
    """
    options = GlbOptions() if options is None else options
    gltf = pygltflib.GLTF2()
    gltf.asset = pygltflib.Asset(generator=f"toon25d {toon25d.__version__}", version="2.0")
    buf = BufferBuilder(gltf)
    N = bake.grid.count
    P = len(bake.parts)

    # Meshes and materials, one per part.
    meshes, materials = [], []
    for i, part in enumerate(bake.parts):
        n = len(part.rest)
        pos = np.zeros((n, 3), dtype=np.float32)
        pos[:, :2] = part.rest
        position = buf.accessor(pos, "VEC3", target=pygltflib.ARRAY_BUFFER, bounds=True)
        index_type = np.uint16 if n <= 65535 else np.uint32
        indices = buf.accessor(part.triangles.astype(index_type).ravel(), "SCALAR", target=pygltflib.ELEMENT_ARRAY_BUFFER)
        targets = []
        for t in part.targets:
            if not np.any(t):
                targets.append(pygltflib.Attributes(POSITION=buf.zeros(n, "VEC3")))
                continue
            d = np.zeros((n, 3), dtype=np.float32)
            d[:, :2] = t
            targets.append(pygltflib.Attributes(POSITION=buf.accessor(d, "VEC3", target=pygltflib.ARRAY_BUFFER, bounds=True)))
        material = pygltflib.Material(
            name=part.name,
            pbrMetallicRoughness=pygltflib.PbrMetallicRoughness(
                baseColorFactor=[float(c) for c in srgb_to_linear(bake.base["colors"][i]).astype(np.float32)],
                metallicFactor=0.0, roughnessFactor=1.0),
            alphaMode=_alpha_mode(part, options),
            doubleSided=True, extensions={UNLIT: {}})
        gltf.materials.append(material)
        materials.append(len(gltf.materials) - 1)
        attributes = pygltflib.Attributes(POSITION=position)
        if part.vertex_colors is not None:
            attributes.COLOR_0 = _vertex_colors(buf, part.vertex_colors)
        prim = pygltflib.Primitive(attributes=attributes, indices=indices,
                                   material=materials[-1], mode=pygltflib.TRIANGLES, targets=targets)
        gltf.meshes.append(pygltflib.Mesh(name=part.name, primitives=[prim],
                                          weights=[float(w) for w in part.base_weights],
                                          extras={"targetNames": list(part.target_names)}))
        meshes.append(len(gltf.meshes) - 1)

    # Nodes: root, parts (base view), camera.
    root = 0
    gltf.nodes.append(pygltflib.Node(name=bake.model.name, children=list(range(1, P + 1))))
    nodes = []
    for i, part in enumerate(bake.parts):
        visible = bool(bake.base["visible"][i])
        gltf.nodes.append(pygltflib.Node(
            name=part.name, mesh=meshes[i],
            translation=[float(x) for x in bake.base["translation"][i]],
            rotation=[float(x) for x in bake.base["rotation"][i]],
            scale=[1.0, 1.0, 1.0] if visible else [0.0, 0.0, 0.0]))
        nodes.append(len(gltf.nodes) - 1)
    camera = _camera(gltf, bake, options)
    gltf.scenes.append(pygltflib.Scene(name=bake.model.name, nodes=[root, camera]))
    gltf.scene = 0

    # Animations: one per pose.
    times = buf.accessor(np.arange(N + 1, dtype=np.float32) * np.float32(CELL_DURATION), "SCALAR", bounds=True)
    shared = {}  # (type, bytes) -> accessor: byte-equal tracks are written once

    def track_accessor(values, kind):
        key = (kind, values.tobytes())
        if key not in shared:
            shared[key] = buf.accessor(values, kind)
        return shared[key]

    animations, view_weights, colors = [], [], []
    any_pointer = False
    for p, pose in enumerate(bake.poses):
        samplers, channels = [], []

        # This pose's lists bound as defaults: `channel` is called only in this iteration.
        def channel(output, node=None, path=None, pointer=None, samplers=samplers, channels=channels):
            samplers.append(pygltflib.AnimationSampler(input=times, output=output, interpolation=pygltflib.ANIM_STEP))
            if pointer is None:
                target = pygltflib.AnimationChannelTarget(node=node, path=path)
            else:
                target = pygltflib.AnimationChannelTarget(path="pointer", extensions={POINTER: {"pointer": pointer}})
            channels.append(pygltflib.AnimationChannel(sampler=len(samplers) - 1, target=target))

        for i, part in enumerate(bake.parts):
            channel(buf.accessor(_hold_last(pose.translation[:, i]), "VEC3"), nodes[i], pygltflib.TRANSLATION)
            channel(track_accessor(_hold_last(pose.rotation[:, i]), "VEC4"), nodes[i], pygltflib.ROTATION)
            s = np.repeat(pose.visible[:, i, None].astype(np.float32), 3, axis=1)
            channel(track_accessor(_hold_last(s), "VEC3"), nodes[i], pygltflib.SCALE)
            # Parts without correctives all carry the view weights: one track for them all.
            channel(track_accessor(_hold_last(part.weights[p]).ravel(), "SCALAR"), nodes[i], pygltflib.WEIGHTS)
        if options.color_channels:
            for i, part in enumerate(bake.parts):
                if part.color_varies:
                    lin = srgb_to_linear(pose.colors[:, i]).astype(np.float32)
                    channel(buf.accessor(_hold_last(lin), "VEC4"),
                            pointer=f"/materials/{materials[i]}/pbrMetallicRoughness/baseColorFactor")
                    any_pointer = True
        name = "view_grid" if not bake.model.posed else f"view_grid:{pose.name}"
        gltf.animations.append(pygltflib.Animation(name=name, samplers=samplers, channels=channels))
        animations.append(len(gltf.animations) - 1)
        view_weights.append(buf.accessor(pose.view_weights.ravel(), "SCALAR", name=f"{EXTENSION}.viewWeights.{p}"))
        # The color table: sRGB straight alpha as normalized 16-bit (half the bytes of float; the
        # error, 1/131070, is under a hundredth of an 8-bit step).
        colors.append(buf.accessor(unorm16(pose.colors.reshape(-1, 4)), "VEC4", name=f"{EXTENSION}.colors.{p}",
                                   normalized=True))

    indices = {"root": root, "camera": camera, "animations": animations, "view_weights": view_weights,
               "colors": colors, "nodes": nodes, "meshes": meshes, "materials": materials}
    gltf.extensions = {EXTENSION: grid_extension(bake, indices)}
    gltf.extensionsUsed = [UNLIT] + ([POINTER] if any_pointer else []) + [EXTENSION]
    blob = buf.blob()
    gltf.buffers = [pygltflib.Buffer(byteLength=len(blob))]
    gltf.set_binary_blob(blob)
    return gltf


def _camera(gltf, bake, options):
    """An orthographic camera looking down -Z that frames every cell (and any in-plane roll)."""
    lo = np.full(2, np.inf)
    hi = np.full(2, -np.inf)
    reach = 0.0
    for i, part in enumerate(bake.parts):
        r = part.radius
        for pose in bake.poses:
            t = pose.translation[:, i, :2].astype(float)
            lo = np.minimum(lo, t.min(axis=0) - r)
            hi = np.maximum(hi, t.max(axis=0) + r)
            reach = max(reach, float(np.linalg.norm(t, axis=1).max()) + r)
    if bake.grid.roll_mode == "inPlane":
        # The runtime rotates the root about its origin: frame the circle it sweeps.
        center, half = np.zeros(2), reach
    else:
        center, half = (lo + hi) / 2.0, float(np.max(hi - lo)) / 2.0
    half = max(half, 1e-6) * (1.0 + options.camera_margin)
    top = max(float(pose.translation[..., 2].max()) for pose in bake.poses)
    distance = max(bake.height, 2.0 * half)
    cam = pygltflib.Camera(name="camera", type="orthographic", orthographic=pygltflib.Orthographic(
        xmag=float(np.float32(half)), ymag=float(np.float32(half)),
        znear=float(np.float32(0.01 * distance)), zfar=float(np.float32(2.0 * distance + top))))
    gltf.cameras.append(cam)
    gltf.nodes.append(pygltflib.Node(name="camera", camera=len(gltf.cameras) - 1,
                                     translation=[float(np.float32(x)) for x in (center[0], center[1], top + distance)]))
    return len(gltf.nodes) - 1


def glb_bytes(gltf: pygltflib.GLTF2) -> bytes:
    """The GLB file of a document: bytes, deterministic."""
    return b"".join(gltf.save_to_bytes())
