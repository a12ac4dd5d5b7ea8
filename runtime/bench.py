"""bench: how fast the player is (runtime only; the solver comparison lives in `toon25d.cli.cmd_bench`).

- `player_step`: one frame offscreen, each frame a new view (a turning
  camera): the per-frame update, the upload, the two multi-draws.
- `StaticDrawer`: the same triangles, placed once on the CPU, drawn with the same
  state and passes, nothing updated per frame: the limit the player can reach.
- `update_cost`: microseconds of `Player.update` alone.

Timing is readback-free: N frames are issued, then ``ctx.finish()`` waits for
the GPU; the clock covers both. `interleaved_rates` alternates short bursts of
the contenders, so that a shared machine's changing load hits all of them.
"""
import time
from typing import Callable, Sequence

import numpy as np

from toon25d.file_format import part_table as pt

from .frame_update import Frame, Player
from .gpu_layout import static_vertices
from .offscreen import Offscreen
from .renderer import OPAQUE_ALPHA
from .shaders import source


def turntable_views(n: int = 72, pitch: float = 15.0) -> list[tuple[float, float, float]]:
    """n views of a turntable: yaw over a full turn, a little pitch (between grid cells: smooth
    mode blends 4 of them)."""
    return [(-177.5 + 360.0 * k / n, pitch, 0.0) for k in range(n)]


def _burst(step, finish, frames, start):
    """Seconds for `frames` calls of step, then finish."""
    finish()
    t0 = time.perf_counter()
    for k in range(start, start + frames):
        step(k)
    finish()
    return time.perf_counter() - t0


def interleaved_rates(steps: dict[str, Callable[[int], object]], finish: Callable[[], object], frames: int = 60,
                      bursts: int = 12, warmup: int = 10) -> dict[str, dict]:
    """Frames per second of several frame functions, measured in alternating bursts.

    On a shared machine the load changes from second to second; alternating
    short bursts exposes every contender to the same conditions, and the
    best burst of each is its rate with the least interference.

    Parameters
    ----------
    steps : dict of str -> callable(k)
        One frame each (k counts frames).
    finish : callable
        Waits for the GPU (``ctx.finish``).
    frames, bursts : int

    Returns
    -------
    rates : dict of str -> dict
        ``best`` and ``median`` frames per second, and every burst's ``rates``.
    """
    names = list(steps)
    for name in names:
        _burst(steps[name], finish, warmup, 0)
    rates = {name: [] for name in names}
    k = 0
    for b in range(bursts):
        for name in (names if b % 2 == 0 else names[::-1]):
            rates[name].append(frames / _burst(steps[name], finish, frames, k))
            k += frames
    return {name: {"best": max(r), "median": float(np.median(r)), "rates": r} for name, r in rates.items()}


def paired_ratio(rates: dict[str, dict], a: str, b: str) -> float:
    """Median over bursts of rate a / rate b, each pair measured back to back (robust to load drift)."""
    return float(np.median(np.array(rates[a]["rates"]) / np.array(rates[b]["rates"])))


def player_step(offscreen: Offscreen, player: Player, views: Sequence[tuple[float, float, float]],
                mode: str = "smooth") -> Callable[[int], None]:
    """A frame function: update to view ``k % len(views)`` and draw (no readback)."""
    bg = (1.0, 1.0, 1.0, 1.0)

    def step(k):
        y, p, r = views[k % len(views)]
        offscreen.draw(player.update(y, p, r, 0.0, mode), bg)

    return step


class StaticDrawer:
    """The static baseline: the player's frames, placed once on the CPU, drawn with the player's passes.

    For each of the given frames the placed vertices and colors go into their
    own vertex buffer, with an index buffer already in that frame's draw order;
    `draw(k)` then draws frame ``k % n`` with plain ``glDrawElements`` calls and
    the same state as `Renderer.draw`. Same triangles, same pixels, nothing
    computed or uploaded per frame.
    """

    def __init__(self, offscreen: Offscreen, frames: Sequence[Frame]) -> None:
        import moderngl  # noqa: PLC0415  moderngl is optional (toon25d[runtime]): the package imports without it

        self.moderngl = moderngl
        ctx = offscreen.ctx
        self.ctx, self.offscreen = ctx, offscreen
        self.program = ctx.program(vertex_shader=source("static.vert.glsl"), fragment_shader=source("part.frag.glsl"))
        self.items = [self._prepare(f) for f in frames]

    def _prepare(self, frame):
        ctx, off = self.ctx, self.offscreen
        ch = off.character
        meshes = off.renderer.meshes
        pos = static_vertices(frame, ch)
        color = frame.color_srgb  # straight sRGB; premultiplied like the shader's output
        pre = np.column_stack([color[:, :3] * color[:, 3:4], color[:, 3]]).astype(np.float32)
        per_vertex = np.repeat(pre, [len(p.rest) for p in ch.parts], axis=0)
        data = np.concatenate([pos, per_vertex], axis=1).astype(np.float32)
        order = np.argsort(frame.values[:, pt.Z], kind="stable")
        alpha = frame.values[order, pt.A]
        opaque = order[alpha >= OPAQUE_ALPHA][::-1]
        translucent = order[(alpha > ch.hidden_alpha) & (alpha < OPAQUE_ALPHA)]

        def ranges(parts):
            return np.concatenate([meshes.indices[meshes.first_index[i]:meshes.first_index[i] + meshes.index_count[i]]
                                   for i in parts] or [np.zeros(0, np.uint32)])

        idx_o, idx_t = ranges(opaque), ranges(translucent)
        vbo = ctx.buffer(data.tobytes())
        ibo = ctx.buffer(np.concatenate([idx_o, idx_t]).astype(np.uint32).tobytes())
        vao = ctx.vertex_array(self.program, [(vbo, "3f 4f", "a_position", "a_color")], ibo, index_element_size=4)
        return vao, vbo, ibo, len(idx_o), len(idx_t), off.camera.mvp_bytes(frame.root_roll)

    def draw(self, k: int = 0, background: Sequence[float] = (1.0, 1.0, 1.0, 1.0)) -> None:
        mgl, ctx, fbo = self.moderngl, self.ctx, self.offscreen.fbo
        vao, _, _, n_o, n_t, mvp = self.items[k % len(self.items)]
        fbo.use()
        fbo.clear(*background, depth=1.0)
        self.program["u_mvp"].write(mvp)
        ctx.enable(mgl.DEPTH_TEST)
        if n_o:
            ctx.disable(mgl.BLEND)
            ctx.depth_func = "<"
            fbo.depth_mask = True
            vao.render(mgl.TRIANGLES, vertices=n_o, first=0)
        if n_t:
            ctx.enable(mgl.BLEND)
            ctx.blend_func = mgl.ONE, mgl.ONE_MINUS_SRC_ALPHA
            ctx.depth_func = "<="
            fbo.depth_mask = False
            vao.render(mgl.TRIANGLES, vertices=n_t, first=n_o)
            fbo.depth_mask = True

    def release(self) -> None:
        for vao, vbo, ibo, *_ in self.items:
            for obj in (vao, vbo, ibo):
                obj.release()
        self.program.release()


def update_cost(player: Player, n: int = 20000, mode: str = "smooth") -> float:
    """Microseconds per `Player.update` (views spread over the sphere, a pose time moving)."""
    rng = np.random.default_rng(0)
    views = [tuple(v) for v in rng.uniform([-180, -90, -180], [180, 90, 180], (256, 3))]
    times = rng.uniform(0.0, max(player.character.duration, 1.0), 256).tolist()
    update = player.update
    for k in range(256):
        update(*views[k], times[k], mode)
    t0 = time.perf_counter()
    for k in range(n):
        update(*views[k & 255], times[k & 255], mode)
    return (time.perf_counter() - t0) / n * 1e6
