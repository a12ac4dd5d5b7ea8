"""Blender as a real client: every sample (and the SVG sample pebble) imported by Blender's own glTF
importer, with its default options, and played at grid cells (tools/blender/play_cells.py, run by
the Blender virtualenv's Python), against what the file stores (`client_cells.file_cells`) and
what the exact solver gives (`client_cells.solver_cells`).

Each file is exported and played once per session (`played`): the cells of
`client_cells.pick_cells` (seeded, plus the key views' cells) in every pose, each pose through its
own animation (``view_grid`` or ``view_grid:<pose>``, which Blender keeps as NLA tracks of those
names). Blender is z up: glTF (x, y, z) is Blender (x, -z, y) (`client_cells.gltf_to_blender`).
A part hidden in a cell (scale 0) is compared only for its scale.

Blender clamps a shape key's value to its slider range, which the importer sets from the mesh's
default weights and the first key only (io_scene_gltf2/blender/imp/gltf2_blender_animation_weight.py
reads ``coords[1:2]``): a file whose cell weights leave [0, 1] plays wrong weights (and shapes)
where they do. `test_file_weights_in_unit_range` states that bar on the file itself.

Blender is the pip `bpy` wheel in .venv-blender (tools/setup.sh --test installs it): missing, the
tests fail with what to install.
"""
import atexit
import functools
import json
import os
import shutil
import subprocess
import tempfile
import zlib

import numpy as np
import pytest

from client_cells import CLIENT_MODELS, cell_time, client_model, file_cells, gltf_to_blender, pick_cells, visible_parts
from sample_files import REPO, split_glb
from toon25d.file_format.srgb import srgb_to_linear
from toon25d.runtime import load_character

pytestmark = pytest.mark.needs_blender

BLENDER_PYTHON = os.path.join(REPO, ".venv-blender", "bin", "python")
PLAYER = os.path.join(REPO, "tools", "blender", "play_cells.py")
SETUP = "run bash tools/setup.sh --test (it installs the bpy wheel into .venv-blender)"
NAMES = CLIENT_MODELS
CELLS = 12  # seeded cells per file, besides the key views' cells
F32 = 2.0 ** -24  # float32 rounding, relative (half an ulp)

_FOLDER = tempfile.mkdtemp(prefix="toon25d-blender-tests-")
atexit.register(shutil.rmtree, _FOLDER, True)


def blender_python():
    """The Blender virtualenv's Python; fails the test (never skips) naming what to install."""
    if not os.access(BLENDER_PYTHON, os.X_OK):
        pytest.fail(f"Blender (the bpy module) is not installed: no {BLENDER_PYTHON}: {SETUP}")
    return BLENDER_PYTHON


class Played:
    """One file played by Blender: the character (the file read by toon25d.runtime), the source model,
    the cells, the animation of each pose and play_cells.py's arrays (`out`)."""

    def __init__(self, name):
        python = blender_python()
        self.name = name
        self.model, self.path = client_model(name)
        self.character = ch = load_character(self.path)
        self.cells = pick_cells(ch, CELLS, seed=zlib.crc32(name.encode()))
        doc, _ = split_glb(open(self.path, "rb").read())
        ext = doc["extensions"]["TOON25D_view_grid"]
        self.animations = [doc["animations"][p["animation"]]["name"] for p in ext["poses"]]
        duration = float(ext.get("cellDuration", 1.0))
        request = [{"key": name, "glb": self.path,
                    "parts": [[p.name, list(p.target_names)] for p in ch.parts],
                    "plays": [{"animation": a, "times": [cell_time(k, duration) for k in self.cells]}
                              for a in self.animations]}]
        req, out = os.path.join(_FOLDER, f"{name}.json"), os.path.join(_FOLDER, f"{name}.npz")
        with open(req, "w") as f:
            json.dump(request, f)
        run = subprocess.run([python, PLAYER, req, out], capture_output=True, text=True, timeout=300)
        if run.returncode != 0:
            pytest.fail(f"Blender could not play {name} ({run.returncode}):\n{run.stderr[-4000:]}")
        with np.load(out) as data:
            self.out = {k: data[k] for k in data.files}
        self.version = str(self.out["version"])

    def blender(self, pose, key):
        """play_cells.py's (N, P, ...) array `key` at the cells of pose `pose` (Blender's frame)."""
        return self.out[f"{self.name}/{pose}/{key}"]

    def vertices(self, pose, part):
        """Blender's world-space vertices of `part` at the cells of `pose`, (N, n, 3), Blender frame."""
        return self.out[f"{self.name}/{pose}/vertices/{part}"]


@functools.lru_cache(maxsize=None)
def played(name):
    return Played(name)


def to_blender_quaternion(q):
    """glTF x, y, z, w (y up) to Blender w, x, y, z (z up): the axis turns as a vector does."""
    q = np.asarray(q, dtype=float)
    return np.stack([q[..., 3], q[..., 0], -q[..., 2], q[..., 1]], axis=-1)


def report(run, **figures):
    print(f"Blender {run.version} {run.name}: " + ", ".join(f"{k} {v:.3g}" for k, v in figures.items()))


# ---- the file as Blender sees it -----------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_blender_imports_the_file_and_its_pose_animations(name):
    run = played(name)  # fails if Blender's importer does
    ch = run.character
    assert len(set(run.animations)) == len(ch.poses)
    for animation, tables in zip(run.animations, ch.poses):
        assert animation in ("view_grid", f"view_grid:{tables.name}")
    assert int(run.out["fps"]) > 0
    for pose in range(len(ch.poses)):
        assert run.blender(pose, "translation").shape == (len(run.cells), ch.part_count, 3)
        for i, part in enumerate(ch.parts):
            # The importer drops no vertex and reorders none (all are used by triangles).
            assert run.vertices(pose, i).shape == (len(run.cells), len(part.rest), 3), part.name


# ---- transforms and weights against the file ---------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_blender_transforms_match_the_file(name):
    run = played(name)
    ch = run.character
    worst = dict(translation=0.0, rotation=0.0, scale=0.0)
    for pose in range(len(ch.poses)):
        ref = file_cells(ch, pose, run.cells)
        vis = ref["visible"]
        t_bl, q_bl, s_bl = (run.blender(pose, k) for k in ("translation", "rotation", "scale"))
        for i, part in enumerate(ch.parts):
            where = f"{name} pose {pose} part {part.name!r}"
            # Scale: 0 or 1 in the file (exact in float32), on every axis; checked in every cell,
            # hidden too: Blender's object scale is the channel's value, nothing computed.
            s = s_bl[:, i]
            np.testing.assert_allclose(s, ref["scale"][:, i], rtol=0, atol=F32, err_msg=where)
            worst["scale"] = max(worst["scale"], np.abs(s - ref["scale"][:, i]).max())
            v = vis[:, i]
            if not v.any():
                continue
            # Translation: Blender keys the file's float32 values (axes swapped, one negated) and its
            # world matrix is float32 (parent: the root, the identity): one float32 rounding at the
            # values' magnitude.
            t, t_ref = t_bl[v, i], gltf_to_blender(ref["translation"][v, i])
            np.testing.assert_allclose(t, t_ref, rtol=0, atol=2 * F32 * max(1.0, np.abs(t_ref).max()),
                                       err_msg=where)
            worst["translation"] = max(worst["translation"], np.abs(t - t_ref).max())
            # Rotation: the world matrix's quaternion (float32 matrix, decomposed) against the unit
            # quaternion of the file's angle: a few float32 ulps of 1. Componentwise, with the sign
            # of the reference (q and -q are one rotation); any axis, any per-part rotation.
            q, q_ref = q_bl[v, i], to_blender_quaternion(ref["rotation"][v, i])
            sign = np.where(np.sum(q * q_ref, axis=-1) < 0, -1.0, 1.0)[:, None]
            np.testing.assert_allclose(q * sign, q_ref, rtol=0, atol=8 * F32, err_msg=where)
            worst["rotation"] = max(worst["rotation"], np.abs(q * sign - q_ref).max())
    report(run, **{f"max {k} diff": x for k, x in worst.items()})


@pytest.mark.parametrize("name", NAMES)
def test_blender_shape_key_values_match_the_file(name):
    run = played(name)
    ch = run.character
    worst, clamped = 0.0, []
    for pose in range(len(ch.poses)):
        ref = file_cells(ch, pose, run.cells)
        w_bl = run.blender(pose, "weights")
        for i, part in enumerate(ch.parts):
            v, T = ref["visible"][:, i], len(part.targets)
            if not v.any() or T == 0:
                continue
            # Blender keys the file's float32 weights and plays a STEP key as it is: exact up to one
            # float32 rounding at the weight's magnitude (the reference is the same float32 in float64).
            w, w_ref = w_bl[v, i, :T], ref["weights"][i][v]
            diff = np.abs(w - w_ref)
            worst = max(worst, float(diff.max()))
            bad = diff > 2 * F32 * np.maximum(1.0, np.abs(w_ref))
            if bad.any():
                lo, hi = run.out[f"{name}/slider"][i, :T].T
                out_of_range = (w_ref < lo) | (w_ref > hi)
                clamped.append(f"pose {pose} part {part.name!r}: {int(bad.sum())} values off by up to "
                               f"{diff.max():.3g} ({int((bad & out_of_range).sum())} of them outside "
                               f"Blender's slider range, which it clamps to)")
    report(run, **{"max weight diff": worst})
    assert not clamped, f"{name}: Blender plays other shape-key values than the file's:\n" + "\n".join(clamped)


@pytest.mark.parametrize("name", NAMES)
def test_file_weights_in_unit_range(name):
    """The bar for Blender (and any client that clamps morph weights): every morph weight of every
    cell of every pose, and each mesh's default weights, in [0, 1]."""
    _, path = client_model(name)
    ch = load_character(path)
    doc, _ = split_glb(open(path, "rb").read())
    problems = []
    for pose in ch.poses:
        for i, part in enumerate(ch.parts):
            w = pose.weights[:, i, :len(part.targets)]
            if w.size and (w.min() < 0.0 or w.max() > 1.0):
                problems.append(f"pose {pose.name!r} part {part.name!r}: cell weights in "
                                f"[{w.min():.6g}, {w.max():.6g}]")
    for mesh in doc["meshes"]:
        w = np.array(mesh.get("weights", []), dtype=float)
        if w.size and (w.min() < 0.0 or w.max() > 1.0):
            problems.append(f"mesh {mesh.get('name')!r}: default weights in [{w.min():.6g}, {w.max():.6g}]")
    assert not problems, f"{name}: morph weights outside [0, 1]:\n" + "\n".join(problems)


# ---- shapes: against the file and against the exact solver --------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_blender_shapes_match_the_file_and_the_solver(name):
    run = played(name)
    ch = run.character
    # The file's own promise, scene units; its maxError has 4 significant digits (rounded to nearest).
    bound = ch.fidelity["maxError"] * (1.0 + 5e-4) * ch.height
    worst_file = worst_solver = 0.0
    for pose, i, v, ref, exact, where in visible_parts(ch, run.model, run.cells, name):
        mine = run.vertices(pose, i)[v]
        # Against the file: Blender stores each shape key as absolute float32 coordinates
        # (rest + target, rounded), so a target comes back off by up to a float32 rounding at the
        # coordinates' size, scaled by its weight; the sum, the world matrix and the reference's
        # own float32 values add a few roundings more.
        r = ref["vertices"][i][v]
        w = np.abs(ref["weights"][i][v]).sum(axis=-1) if len(ch.parts[i].targets) else np.zeros(v.sum())
        size = max(1.0, float(np.abs(r).max()))
        tol = 4 * F32 * size * (1.0 + w)[:, None, None]
        diff = np.abs(mine - gltf_to_blender(r))
        assert np.all(diff <= tol), f"{where}: {diff.max():.3g} from the file's vertices (tolerance {tol.max():.3g})"
        worst_file = max(worst_file, float(diff.max()))
        # Against the solver: within the file's own maxError (of the height) plus that rounding.
        back = np.stack([mine[..., 0], mine[..., 2]], axis=-1)  # Blender (x, -z, y): glTF x, y
        err = np.linalg.norm(back - exact[i][v], axis=-1)
        limit = bound + 4 * F32 * size * (1.0 + w)[:, None]
        assert np.all(err <= limit), (f"{where}: {err.max():.3g} from the exact solver, over the "
                                      f"file's maxError {bound:.3g}")
        worst_solver = max(worst_solver, float(err.max()))
    report(run, **{"max vertex diff to file": worst_file, "max vertex error to solver": worst_solver,
                   "bound (maxError x height)": bound})


# ---- colors ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_blender_colors_match_the_color_table(name):
    """Blender plays the KHR_animation_pointer color channels (and keeps the base color elsewhere)."""
    run = played(name)
    ch = run.character
    worst = 0.0
    for pose, tables in enumerate(ch.poses):
        c = run.blender(pose, "color")
        ref = srgb_to_linear(tables.colors[run.cells])  # the table's sRGB (unorm16) to linear, alpha kept
        for i, part in enumerate(ch.parts):
            v = tables.visible[run.cells, i]
            if not v.any():
                continue
            # The channels hold the exact color in float32; the table is sRGB in 16 bits: half a
            # 16-bit step (1/131070) times the sRGB curve's steepest slope (2.3) in linear.
            d = np.abs(c[v, i] - ref[v, i])
            assert d.max() <= 2.5e-5, f"{name} pose {pose} part {part.name!r}: color off by {d.max():.3g}"
            worst = max(worst, float(d.max()))
    report(run, **{"max color diff": worst})
