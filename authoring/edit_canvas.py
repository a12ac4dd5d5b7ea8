"""edit_canvas: drawing the editor's frame with moderngl (parts, outlines, onion skin, vertices, pins, anchor).

Parts are drawn back to front with alpha blending (the order the player
uses), from one vertex buffer refilled each frame: the editor's shapes change
with every drag, and a few thousand triangles stream in well under a
millisecond. Colors are the files' sRGB, drawn as they are (an sRGB image
viewer's blend). Overlays (outlines, points) are line strips and points in
the same pixel space, so they work in a window or offscreen alike.
"""
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image

from toon25d.runtime import headless_context

from .editor_controls import EditorControls

if TYPE_CHECKING:  # (for the annotation only: moderngl stays optional, see EditCanvas)
    import moderngl

_VERT = """
#version 330
uniform vec2 size;
in vec2 pixel;
void main() {
    gl_Position = vec4(pixel / size * 2.0 - 1.0, 0.0, 1.0);
    gl_PointSize = 4.0;
}
"""
_FRAG = """
#version 330
uniform vec4 color;
out vec4 fragColor;
void main() { fragColor = color; }
"""

BACKGROUND = (0.96, 0.95, 0.93, 1.0)
SELECTED = (1.0, 0.55, 0.0, 1.0)
ONION = (0.25, 0.45, 0.95, 0.55)
HIDDEN = (0.5, 0.5, 0.5, 0.6)
PIN = (0.85, 0.1, 0.1, 1.0)
VERTEX = (0.1, 0.1, 0.1, 0.7)
ANCHOR = (0.0, 0.6, 0.3, 1.0)


class EditCanvas:
    """Draws `EditorControls` frames into the current framebuffer of a moderngl context."""

    def __init__(self, ctx: "moderngl.Context"):
        import moderngl  # noqa: PLC0415  optional GL (toon25d[runtime]): the package imports without it

        self.ctx = ctx
        self.moderngl = moderngl
        self.program = ctx.program(vertex_shader=_VERT, fragment_shader=_FRAG)
        self.vbo = ctx.buffer(reserve=1 << 16, dynamic=True)
        self.vao = ctx.vertex_array(self.program, [(self.vbo, "2f4", "pixel")])

    def _upload(self, points):
        data = np.ascontiguousarray(points, dtype="f4").tobytes()
        if len(data) > self.vbo.size:
            self.vbo.orphan(max(len(data), 2 * self.vbo.size))
        self.vbo.write(data)

    def _draw(self, points, color, mode):
        if len(points) == 0:
            return
        self._upload(points)
        self.program["color"].value = tuple(float(c) for c in color)
        self.vao.render(mode, vertices=len(points))

    def draw(self, controls: EditorControls, size: Sequence[int]) -> None:
        """Draw everything the editor shows at its camera into a framebuffer of `size` pixels."""
        mgl = self.moderngl
        ctx = self.ctx
        ctx.disable(mgl.DEPTH_TEST | mgl.CULL_FACE)
        ctx.enable(mgl.BLEND | mgl.PROGRAM_POINT_SIZE)
        ctx.blend_func = mgl.SRC_ALPHA, mgl.ONE_MINUS_SRC_ALPHA
        ctx.clear(*BACKGROUND)
        self.program["size"].value = (float(size[0]), float(size[1]))
        frame = controls.frame()
        screen = controls.screen
        parts = controls.session.parts
        onion = controls.onion_shapes()
        if onion is not None:
            for i, shape in enumerate(onion[1]):
                for loop in controls.loops(i):
                    self._draw(_closed(screen.to_pixels(shape[loop])), ONION, mgl.LINE_STRIP)
        for i in frame.order:
            c = frame.colors[i]
            if c[3] <= 0:
                continue
            tri = parts[i].triangles
            self._draw(screen.to_pixels(frame.shapes[i])[tri.ravel()], c, mgl.TRIANGLES)
        if frame.key_view is not None:
            # Parts hidden in this key view still have a drawing: a grey outline shows where.
            for i in np.flatnonzero(frame.colors[:, 3] <= 0):
                for loop in controls.loops(int(i)):
                    self._draw(_closed(screen.to_pixels(frame.shapes[i][loop])), HIDDEN, mgl.LINE_STRIP)
        k = controls.selected
        if k is not None:
            pts = screen.to_pixels(frame.shapes[k])
            for loop in controls.loops(k):
                self._draw(_closed(pts[loop]), SELECTED, mgl.LINE_STRIP)
            if frame.key_view is not None:
                if controls.tool == "vertex":
                    self._draw(pts[controls.handles(k)], VERTEX, mgl.POINTS)  # the outline's: what it grabs
                    pins = controls.pins.get((controls.pose, frame.key_view, k), set())
                    if pins:
                        self._draw(pts[sorted(pins)], PIN, mgl.POINTS)
                a = screen.to_pixels(controls.session.anchor_of(controls.pose, frame.key_view, k)[None])[0]
                r = 8.0
                self._draw(np.array([a - [r, 0], a + [r, 0]]), ANCHOR, mgl.LINES)
                self._draw(np.array([a - [0, r], a + [0, r]]), ANCHOR, mgl.LINES)
        ctx.disable(mgl.PROGRAM_POINT_SIZE)


def _closed(points):
    return np.vstack([points, points[:1]])


def render_image(controls: EditorControls, size: Sequence[int] = (600, 600), samples: int = 4) -> Image.Image:
    """The editor's frame as an RGB PIL image, drawn headless (EGL): for tests, docs and benchmarks.

    Returns
    -------
    image : PIL.Image.Image
    """
    ctx = headless_context()
    w, h = int(size[0]), int(size[1])
    color = ctx.renderbuffer((w, h), 4, samples=samples)
    fbo = ctx.framebuffer(color_attachments=[color])
    resolve = ctx.framebuffer(color_attachments=[ctx.renderbuffer((w, h), 4)]) if samples else fbo
    fbo.use()
    controls.resize(w, h)
    EditCanvas(ctx).draw(controls, (w, h))
    if samples:
        ctx.copy_framebuffer(resolve, fbo)
    data = resolve.read(components=3, alignment=1)
    return Image.frombytes("RGB", (w, h), data).transpose(Image.FLIP_TOP_BOTTOM)
