"""The exporter's pieces on their own: grid, layering, morph basis, colors, buffer, progress bar."""
import fcntl
import os
import pty
import struct
import termios
import subprocess
import sys
import threading

import numpy as np
import pygltflib
import pytest

from export_models import roll_doc, two_view_doc, write_doc
from toon25d.core import euler_to_matrix, parse_model
from toon25d.exporter import GridOptions, LayeringOptions, MorphBasisOptions, view_grid
from toon25d.file_format.srgb import linear_to_srgb, srgb_to_linear
from toon25d.exporter.gltf_buffer import BufferBuilder, unorm16
from toon25d.exporter.layering import depth_ranks, layer_z
from toon25d.exporter.morph_basis import PartBasisFit


# -- grid ----------------------------------------------------------------------------------------

def test_default_grid_and_cell_order():
    grid = view_grid(parse_model(two_view_doc()))
    assert (grid.yaw.count, grid.pitch.count, grid.roll.count, grid.count) == (36, 19, 1, 684)
    assert grid.roll_mode == "inPlane"
    a = grid.angles()
    # k = (i_yaw * n_pitch + i_pitch) * n_roll + i_roll
    k = grid.index(5, 7, 0)
    assert tuple(a[k]) == (-180 + 50, -90 + 70, 0)
    assert a[0].tolist() == [-180, -90, 0] and a[-1].tolist() == [170, 90, 0]
    np.testing.assert_allclose(grid.rotations()[k], euler_to_matrix(-130, -20, 0))


def test_roll_grid_auto_on_off():
    ghost = parse_model(roll_doc())
    assert view_grid(ghost).roll_mode == "baked" and view_grid(ghost).count == 24624
    assert view_grid(ghost, GridOptions(roll="off")).count == 684
    assert view_grid(parse_model(two_view_doc()), GridOptions(roll="on")).count == 24624
    g = view_grid(ghost)
    a = g.angles()
    assert tuple(a[g.index(1, 2, 3)]) == (-170, -70, -150)


def test_nearest_cell_matches_index():
    g = view_grid(parse_model(roll_doc()))
    rng = np.random.default_rng(0)
    for k in rng.integers(0, g.count, 100):
        yaw, pitch, roll = g.angles()[k]
        if abs(pitch) == 90:
            continue  # gimbal lock: the canonical angles fold roll into yaw (another, equal cell)
        R = euler_to_matrix(yaw + 3, pitch - 3, roll + 4)  # under half a step off
        assert g.nearest_cell(R) == k


@pytest.mark.parametrize("step,message", [(7, "divide 180"), (0, "over 0"), (-10, "over 0"), (120, "at most 90"),
                                          (float("nan"), "number")])
def test_bad_steps(step, message):
    with pytest.raises(ValueError, match=message):
        GridOptions(step=step)


def test_other_steps():
    m = parse_model(two_view_doc())
    assert view_grid(m, GridOptions(step=5)).count == 72 * 37
    assert view_grid(m, GridOptions(step=90)).count == 4 * 3


# -- layering ------------------------------------------------------------------------------------

def test_ranks_order_and_ties():
    depths = np.array([[0.3, -1.0, 2.0], [0.0, 0.0, 0.0], [1.0, 1.0, -5.0]])
    np.testing.assert_array_equal(depth_ranks(depths, 1e-9), [[1, 0, 2], [0, 1, 2], [1, 2, 0]])
    z = layer_z(depths, height=1.0, options=LayeringOptions(mode="rank", spacing=0.01))
    np.testing.assert_allclose(z[0], [0.01, 0.0, 0.02])
    # Depths within the tie quantum are equal: source order decides.
    np.testing.assert_array_equal(depth_ranks(np.array([[1e-12, 0.0]]), 1e-9), [[0, 1]])
    with pytest.raises(ValueError):
        LayeringOptions(spacing=0)
    with pytest.raises(ValueError, match="mode"):
        LayeringOptions(mode="painter")


def test_depth_layering_is_affine_with_a_least_gap():
    """Depth mode: z = (d - lo) / (hi - lo) * (P - 1) * spacing where parts are far apart; in every cell
    the draw order is the depth order (ties by source order) with neighbours at least min_gap apart."""
    rng = np.random.default_rng(4)
    depths = rng.uniform(-1, 1, (200, 6))
    depths[0] = [0.0, 0.0, 0.5, 0.5 + 1e-6, -1.0, 1.0]  # a tie, a near tie, and the range's ends
    opts = LayeringOptions(spacing=0.01, min_gap=0.1)
    z = layer_z(depths, height=1.0, options=opts, domain=(-1.0, 1.0))
    slab, gap = 5 * 0.01, 0.1 * 0.01
    ranks = depth_ranks(depths, 1e-9)
    order = np.argsort(ranks, axis=1)
    z_sorted = np.take_along_axis(z, order, axis=1)
    assert np.all(np.diff(z_sorted, axis=1) >= gap * (1 - 1e-9))  # exact order, never closer than the gap
    affine = (depths + 1.0) / 2.0 * slab
    # The push only ever raises z, and by at most (P - 1) gaps.
    assert np.all(z >= affine - 1e-15) and np.all(z <= affine + 5 * gap + 1e-15)
    # Where neighbours are over a gap apart in the affine map, nothing moves.
    far = np.all(np.diff(np.take_along_axis(affine, order, axis=1), axis=1) > gap, axis=1)
    np.testing.assert_allclose(z[far], affine[far], atol=1e-15)
    assert z[0, 1] > z[0, 0] and z[0, 3] > z[0, 2]  # the tie: source order; the near tie: depth order


def test_blended_poses_swap_where_depths_cross():
    """Two poses of one cell blended linearly (what an engine's animation mixer does with node z): in
    depth mode two parts swap where their blended depths cross (within the least gap); rank mode swaps
    them where the ranks cross, here at a twelfth of the way instead of half."""
    # Part 0 goes from behind part 1 to in front of it; ten parts sit between depths 0.25 and 0.3.
    pose0 = np.array([[0.1, 0.2] + list(np.linspace(0.25, 0.29, 10))])
    pose1 = pose0.copy()
    pose1[0, 0] = 0.3
    u = np.linspace(0, 1, 1001)
    crossing = {}
    for mode in ("depth", "rank"):
        opts = LayeringOptions(mode=mode, spacing=0.01)
        z0, z1 = (layer_z(d, 1.0, opts, domain=(0.1, 0.3))[0] for d in (pose0, pose1))
        blended = (1 - u)[:, None] * z0 + u[:, None] * z1
        crossing[mode] = u[np.argmax(blended[:, 0] > blended[:, 1])]
    assert crossing["depth"] == pytest.approx(0.5, abs=0.01)  # the depths cross at u = 0.5
    assert crossing["rank"] == pytest.approx(1 / 12, abs=0.01)


# -- morph basis ---------------------------------------------------------------------------------

def _random_part(rng, n=30, K=4):
    rest = rng.normal(size=(n, 2))
    keys = rng.normal(scale=0.2, size=(K, n, 2))
    keys[0] = 0.0  # the base view: a zero target
    return rest, keys


def _reconstruct(basis, rest):
    """What an engine draws from the basis: mesh POSITION (rest + offset) plus the weighted targets."""
    return (rest + basis.rest_offset)[None] + np.einsum("nt,tvd->nvd", basis.weights, basis.targets)


def test_linear_shapes_need_no_correctives():
    rng = np.random.default_rng(0)
    rest, keys = _random_part(rng)
    w = rng.dirichlet(np.ones(4), size=200)
    shapes = rest[None] + np.einsum("nk,kvd->nvd", w, keys)
    fit = PartBasisFit(rest, keys, 200, 1e-6, MorphBasisOptions())
    fit.add(0, shapes[:120], w[:120])
    fit.add(120, shapes[120:], w[120:])
    basis = fit.finish()
    assert len(basis.correctives) == 0 and basis.met and basis.max_error < 1e-9
    np.testing.assert_allclose(_reconstruct(basis, rest), shapes, atol=1e-9)
    # The key weights are the given view weights themselves (eq. 3's: in [0, 1]).
    np.testing.assert_array_equal(basis.weights, w)
    assert not np.any(basis.rest_offset)


def test_nonlinear_shapes_get_correctives_to_tolerance_with_weights_in_0_1():
    rng = np.random.default_rng(1)
    rest, keys = _random_part(rng)
    w = rng.dirichlet(np.ones(4), size=300)
    w[:4] = np.eye(4)  # the key views themselves are cells: their remainder is zero
    t = np.linspace(0, 1, 300)
    bend = np.stack([np.sin(3 * t), np.cos(5 * t) - 1, t ** 3], axis=1)  # three nonlinear modes
    bend[:4] = 0.0
    modes = rng.normal(scale=0.05, size=(3, len(rest), 2))
    shapes = rest[None] + np.einsum("nk,kvd->nvd", w, keys) + np.einsum("nm,mvd->nvd", bend, modes)
    tol = 1e-4
    fit = PartBasisFit(rest, keys, 300, tol, MorphBasisOptions(max_correctives=8))
    fit.add(0, shapes, w)
    basis = fit.finish()
    assert basis.key_only_max > tol and basis.met
    assert 1 <= len(basis.correctives) <= 3  # at most the number of modes
    # float32 remainder: 1e-7 relative rounding of shapes of size ~1 stays far under tol.
    assert np.linalg.norm(_reconstruct(basis, rest) - shapes, axis=-1).max() <= tol
    # Every weight in [0, 1] (Blender clamps to its slider range), and each corrective spans it.
    assert basis.weights.min() >= 0.0 and basis.weights.max() <= 1.0
    corrective_weights = basis.weights[:, len(keys):]
    np.testing.assert_allclose(corrective_weights.min(axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose(corrective_weights.max(axis=0), 1.0, atol=1e-12)
    # A key view comes back exactly as its own key shape (up to the float32 remainder).
    for j in range(4):
        np.testing.assert_allclose(_reconstruct(basis, rest)[j], rest + keys[j], atol=1e-6)
    # coefficients() reproduces the stored weights for the same shapes.
    np.testing.assert_allclose(basis.coefficients(shapes[:5] - rest[None], w[:5]), basis.weights[:5], atol=1e-6)


def test_cap_limits_correctives():
    rng = np.random.default_rng(2)
    rest, keys = _random_part(rng)
    shapes = rest[None] + rng.normal(scale=0.1, size=(100, len(rest), 2))  # full-rank noise
    fit = PartBasisFit(rest, keys, 100, 1e-6, MorphBasisOptions(max_correctives=2))
    fit.add(0, shapes, rng.dirichlet(np.ones(4), size=100))
    basis = fit.finish()
    assert len(basis.correctives) == 2 and not basis.met
    assert basis.weights.min() >= 0.0 and basis.weights.max() <= 1.0
    with pytest.raises(ValueError):
        MorphBasisOptions(tolerance=0)
    with pytest.raises(ValueError):
        MorphBasisOptions(max_correctives=-1)


def test_randomized_pca_path_agrees(monkeypatch):
    """Big parts on big grids take the randomized range finder; it finds the same subspace."""
    import toon25d.exporter.morph_basis as mb
    rng = np.random.default_rng(3)
    rest, keys = _random_part(rng, n=40)
    modes = rng.normal(size=(2, 40, 2))
    c = rng.normal(size=(500, 2)) * [1.0, 0.3]
    shapes = rest[None] + np.einsum("nm,mvd->nvd", c, modes) * 0.01
    results = []
    for side in (10 ** 6, 0):  # the exact Gram path for any size, then the randomized one always
        monkeypatch.setattr(mb, "EXACT_SIDE", side)
        monkeypatch.setattr(mb, "GRAM_LIMIT", 1e12)
        fit = PartBasisFit(rest, keys, 500, 1e-7, MorphBasisOptions())
        fit.add(0, shapes, np.zeros((500, len(keys))))
        results.append(fit.finish())
    a, b = results
    assert len(a.correctives) == len(b.correctives) and a.met and b.met
    A = a.correctives.reshape(len(a.correctives), -1)
    B = b.correctives.reshape(len(b.correctives), -1)
    # Same span: projecting one basis on the other loses nothing (float32 residuals: 1e-4).
    q, _ = np.linalg.qr(A.T)
    assert np.linalg.norm(B.T - q @ (q.T @ B.T)) <= 1e-4 * np.linalg.norm(B)


# -- colors and buffers --------------------------------------------------------------------------

def test_srgb_linear():
    c = np.array([[0.0, 0.04045, 0.5, 0.7], [1.0, 0.2, 0.9, 1.0]])
    lin = srgb_to_linear(c)
    assert lin[0, 2] == pytest.approx(0.21404, abs=1e-5) and lin[0, 3] == 0.7  # alpha passes through
    assert lin[0, 1] == pytest.approx(0.04045 / 12.92)
    np.testing.assert_allclose(linear_to_srgb(lin), c, atol=1e-7)  # the two pieces meet within 1e-8


def test_buffer_alignment_and_unorm():
    g = pygltflib.GLTF2()
    b = BufferBuilder(g)
    b.accessor(np.arange(3, dtype=np.uint16), "SCALAR")  # 6 bytes
    i = b.accessor(np.ones((2, 3), dtype=np.float32), "VEC3", bounds=True)
    assert g.bufferViews[1].byteOffset == 8 and len(b.blob()) % 4 == 0
    assert g.accessors[i].min == [1.0, 1.0, 1.0]
    z = b.zeros(5, "VEC3")
    assert g.accessors[z].bufferView is None and g.accessors[z].byteOffset is None
    np.testing.assert_array_equal(unorm16([0.0, 0.5, 1.0, 2.0]), [0, 32768, 65535, 65535])


def test_progress_bar_on_a_terminal(tmp_path):
    """With stderr a terminal, tqdm draws a bar over the cells; the summary still goes to stdout."""
    src = write_doc(tmp_path, two_view_doc())
    master, slave = pty.openpty()
    # A real terminal has a size; a fresh pty is 0 x 0, where tqdm draws nothing.
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    chunks = []

    def drain():
        try:
            while True:
                chunk = os.read(master, 65536)
                if not chunk:
                    break
                chunks.append(chunk)
        except OSError:  # EIO: the terminal's other side is closed
            pass

    reader = threading.Thread(target=drain)
    reader.start()
    done = subprocess.run([sys.executable, "-m", "toon25d", "export", str(src), "-o", str(tmp_path / "x.glb")],
                          stdout=subprocess.PIPE, stderr=slave, timeout=120, text=True)
    os.close(slave)
    reader.join(timeout=10)
    os.close(master)
    seen = b"".join(chunks)
    assert done.returncode == 0
    assert b"cell" in seen and b"684" in seen
    assert " cells" in done.stdout and b"Traceback" not in seen
