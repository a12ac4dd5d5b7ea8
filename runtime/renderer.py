"""renderer: a character drawn with moderngl, morphing on the GPU, in two multi-draw calls.

Upload once (`gpu_layout`): one vertex buffer and one index buffer for every
part, the morph deltas in an RG32F texture. Per frame: the blended part values
(`Frame.values`, the `part_table` layout) go into a uniform buffer (one block
of vec4s per part) and the frame's draw order into an indirect-command buffer;
then

1. opaque parts, nearest first, depth test and depth writes on, no blending
   (hidden fragments are rejected early): one ``glMultiDrawElementsIndirect``;
2. translucent parts, farthest first, depth test on (an opaque part in front
   still covers them), depth writes off, blending with premultiplied alpha
   ``(ONE, ONE_MINUS_SRC_ALPHA)``: a second multi-draw.

The order inside each multi-draw is the order of its commands (GL draws them
as if issued one by one), so translucent parts composite back to front. Hidden
parts are left out. The vertex shader does the morph, the roll, the placement
and the color; see ``shaders/part.vert.glsl``. A second vertex buffer holds the
vertex colors (`gpu_layout.pack_vertex_colors`: a gradient's ``COLOR_0``, in
sRGB), which the fragment shader multiplies in; parts without them are drawn
with their color alone, and parts whose vertex colors are translucent go with
the translucent parts.

Color: the color table is sRGB and so is the ordinary 8-bit framebuffer: the
shader passes the blended color through (the material factor of the file is its
linear decoding, which the framebuffer's encoding would undo) and composites in
sRGB, like a 2D drawing program and like the reference rasterizer.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Optional

import numpy as np

from toon25d.file_format import part_table as pt

from .character import Character
from .frame_update import Frame
from .gl_context import RenderError, check_version
from .gpu_layout import DELTA_WIDTH, pack_meshes, pack_vertex_colors, translucent_vertex_colors
from .shaders import source

if TYPE_CHECKING:  # moderngl is imported where it is used (optional: see Renderer)
    import moderngl

# Uniform-block binding point of the part values: not 0, which pyglet's window block uses.
PARTS_BINDING = 7
OPAQUE_ALPHA = 1.0 - 0.5 / 255  # at or over this a part is drawn opaque (no visible difference in 8 bits)


def draw_lists(values: np.ndarray, hidden_alpha: float,
               translucent: Optional[np.ndarray] = None) -> tuple[np.ndarray, np.ndarray]:
    """Which parts a frame draws, in which order: the two multi-draws' part indices.

    Parameters
    ----------
    values : (P, F) array
        `Frame.values` (the `part_table` layout).
    hidden_alpha : float
        At or under this alpha a part is not drawn.
    translucent : (P,) bool array, optional
        Parts drawn with the translucent ones whatever their alpha (vertex colors with an alpha under 1).

    Returns
    -------
    opaque : (n_o,) int array
        Parts at alpha `OPAQUE_ALPHA` or over, nearest first (depth writes reject what they hide).
    translucent : (n_t,) int array
        Visible parts under it, farthest first (composited back to front). Ties in z go by
        part index, a later part nearer: the layered-drawing convention.
    """
    order = np.argsort(values[:, pt.Z], kind="stable")  # farthest first; ties: later part on top
    alpha = values[order, pt.A]
    opaque = alpha >= OPAQUE_ALPHA
    if translucent is not None:
        opaque &= ~np.asarray(translucent, dtype=bool)[order]
    return order[opaque][::-1], order[(alpha > hidden_alpha) & ~opaque]


class Renderer:
    """Draws frames of one character into the current framebuffer.

    Parameters
    ----------
    ctx : moderngl.Context
    character : Character
    """

    RING = 3

    def __init__(self, ctx: moderngl.Context, character: Character) -> None:
        import moderngl  # noqa: PLC0415  moderngl is optional (toon25d[runtime]): the package imports without it

        check_version(ctx)
        self.ctx = ctx
        self.character = character
        self.meshes = pack_meshes(character)
        m = self.meshes
        P, F = character.part_count, pt.row_width(character.max_targets)
        block = P * F * 4
        limit = int(ctx.info.get("GL_MAX_UNIFORM_BLOCK_SIZE", 16384))
        if block > limit:
            raise RenderError(f"{P} parts x {F} values do not fit one uniform block ({block} bytes, this "
                              f"OpenGL allows {limit})")
        defines = {"PART_COUNT": P, "PART_VEC4S": F // 4, "DELTA_WIDTH": DELTA_WIDTH}
        self.program = ctx.program(vertex_shader=source("part.vert.glsl", defines),
                                   fragment_shader=source("part.frag.glsl"))
        self.vbo = ctx.buffer(m.vertices.tobytes())
        self.ibo = ctx.buffer(m.indices.astype(np.uint32).tobytes())
        self.cbo = ctx.buffer(pack_vertex_colors(character).tobytes())
        self.vao = ctx.vertex_array(self.program, [(self.vbo, "2f 4i", "a_rest", "a_info"),
                                                   (self.cbo, "4f 1i", "a_color", "a_plain")],
                                    self.ibo, index_element_size=4)
        self.translucent_parts = translucent_vertex_colors(character)
        h, w, _ = m.deltas.shape
        self.delta_texture = ctx.texture((w, h), 4, m.deltas.tobytes(), dtype="f4")
        self.delta_texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.delta_texture.repeat_x = self.delta_texture.repeat_y = False
        if "u_deltas" in self.program:  # optimized away when no part has a target
            self.program["u_deltas"].value = 0
        self.program["Parts"].binding = PARTS_BINDING
        # Per-frame data rotates through a few buffers, so that writing this frame's values
        # never waits for the GPU to finish reading last frame's.
        self.part_buffers = [ctx.buffer(reserve=block, dynamic=True) for _ in range(self.RING)]
        self.indirects = [ctx.buffer(reserve=max(1, P) * 20, dynamic=True) for _ in range(self.RING)]
        self.slot = 0
        self.commands = m.commands
        self._cmd = np.zeros((P, 5), dtype=np.uint32)
        self.mvp = self.program["u_mvp"]
        self.last_counts = (0, 0)

    def draw(self, frame: Frame, mvp_bytes: bytes) -> tuple[int, int]:
        """Draw one frame into the bound framebuffer (which must have a depth buffer).

        Parameters
        ----------
        frame : Frame
        mvp_bytes : bytes
            `ViewCamera.mvp_bytes` for the frame's root roll.

        Returns
        -------
        counts : (int, int)
            Opaque and translucent parts drawn.
        """
        import moderngl  # noqa: PLC0415  moderngl is optional (toon25d[runtime]): the package imports without it

        ctx = self.ctx
        v = frame.values
        self.slot = (self.slot + 1) % self.RING
        part_buffer, indirect = self.part_buffers[self.slot], self.indirects[self.slot]
        part_buffer.write(v)
        opaque, translucent = draw_lists(v, self.character.hidden_alpha, self.translucent_parts)
        n_o, n_t = len(opaque), len(translucent)
        cmd = self._cmd
        cmd[:n_o] = self.commands[opaque]
        cmd[n_o:n_o + n_t] = self.commands[translucent]
        if n_o + n_t:
            indirect.write(cmd[:n_o + n_t])
        self.mvp.write(mvp_bytes)
        part_buffer.bind_to_uniform_block(PARTS_BINDING)
        self.delta_texture.use(0)
        ctx.enable(moderngl.DEPTH_TEST)
        fbo = ctx.fbo
        if n_o:
            ctx.disable(moderngl.BLEND)
            ctx.depth_func = "<"
            fbo.depth_mask = True
            self.vao.render_indirect(indirect, moderngl.TRIANGLES, count=n_o, first=0)
        if n_t:
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
            ctx.depth_func = "<="
            fbo.depth_mask = False
            self.vao.render_indirect(indirect, moderngl.TRIANGLES, count=n_t, first=n_o)
            fbo.depth_mask = True
        self.last_counts = (n_o, n_t)
        return self.last_counts

    def release(self) -> None:
        for obj in [self.vao, self.vbo, self.cbo, self.ibo, self.delta_texture, self.program] + self.part_buffers + \
                self.indirects:
            obj.release()
