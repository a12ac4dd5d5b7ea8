"""offscreen: render frames into an image without a window (EGL), multisampled where available."""
from __future__ import annotations

from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np
from PIL import Image

from .character import Character
from .frame_update import Frame
from .gl_context import headless_context
from .renderer import Renderer
from .view_camera import ViewCamera

if TYPE_CHECKING:  # moderngl is imported where a context is made (see gl_context)
    import moderngl


class Offscreen:
    """A headless context, a renderer and a framebuffer of one size.

    Parameters
    ----------
    character : Character
    size : (int, int)
    samples : int
        Multisampling (clamped to what the context offers; 0 or 1 for none).
    ctx : moderngl.Context, optional
        Reuse a context (default: a new headless EGL one).
    renderer : Renderer, optional
        Reuse a renderer of `ctx` (the viewer's screenshots); it is not
        released with this object.
    """

    def __init__(self, character: Character, size: Sequence[int] = (512, 512), samples: int = 4,
                 ctx: Optional[moderngl.Context] = None, renderer: Optional[Renderer] = None) -> None:
        self.ctx = ctx or (renderer.ctx if renderer else headless_context())
        self.character = character
        self.size = (int(size[0]), int(size[1]))
        self.samples = max(0, min(int(samples), self.ctx.max_samples)) if samples and samples > 1 else 0
        self.own_renderer = renderer is None
        self.renderer = Renderer(self.ctx, character) if renderer is None else renderer
        ctx = self.ctx
        self.fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer(self.size, 4, samples=self.samples)],
                                   depth_attachment=ctx.depth_renderbuffer(self.size, samples=self.samples))
        if self.samples:
            self.resolved = ctx.framebuffer(color_attachments=[ctx.renderbuffer(self.size, 4)])
        else:
            self.resolved = self.fbo
        self.camera = ViewCamera(character, self.size)

    def set_camera(self, camera: ViewCamera) -> None:
        self.camera = camera

    def draw(self, frame: Frame, background: Sequence[float] = (0.0, 0.0, 0.0, 0.0)) -> None:
        """Clear to `background` (straight RGBA, sRGB 0..1) and draw one frame (not read back)."""
        self.fbo.use()
        r, g, b, a = background
        self.fbo.clear(r * a, g * a, b * a, a, depth=1.0)
        self.renderer.draw(frame, self.camera.mvp_bytes(frame.root_roll))

    def read(self) -> np.ndarray:
        """(h, w, 4) uint8: the last frame, premultiplied RGBA, top row first."""
        if self.samples:
            self.ctx.copy_framebuffer(self.resolved, self.fbo)
        w, h = self.size
        data = self.resolved.read(components=4, alignment=1)
        return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 4)[::-1]

    def image(self, frame: Frame, background: Sequence[float] = (0.0, 0.0, 0.0, 0.0)) -> Image.Image:
        """The frame as a PIL image: RGB over an opaque background, else RGBA with straight alpha."""
        self.draw(frame, background)
        return to_image(self.read(), opaque=background[3] >= 1.0)

    def release(self) -> None:
        if self.own_renderer:
            self.renderer.release()
        for f in {self.fbo, self.resolved}:
            for a in f.color_attachments:
                a.release()
            if f.depth_attachment is not None:
                f.depth_attachment.release()
            f.release()


def to_image(premultiplied: np.ndarray, opaque: bool) -> Image.Image:
    """(h, w, 4) uint8 premultiplied RGBA -> PIL image (RGB, or RGBA with straight alpha)."""
    if opaque:
        return Image.fromarray(np.ascontiguousarray(premultiplied[..., :3]), "RGB")
    p = premultiplied.astype(np.float32)
    a = p[..., 3:4]
    rgb = np.where(a > 0, np.clip(p[..., :3] * 255.0 / np.maximum(a, 1.0), 0, 255), 0.0)
    out = np.concatenate([np.round(rgb), p[..., 3:4]], axis=-1).astype(np.uint8)
    return Image.fromarray(out, "RGBA")
