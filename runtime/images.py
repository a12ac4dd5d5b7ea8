"""images: still renders and turntables of a character, offscreen (what `toon25d render` calls)."""
from dataclasses import dataclass
from typing import Optional

from PIL import Image

from .character import Character
from .frame_update import MODES, Frame, Player
from .offscreen import Offscreen
from .view_camera import ViewCamera, fit_frame


@dataclass(frozen=True)
class RenderOptions:
    """How to draw.

    Attributes
    ----------
    size : (int, int)
        Pixels.
    mode : {"smooth", "limited"}
    samples : int
        Multisampling (0: none; clamped to what OpenGL offers).
    background : (4,) floats
        sRGB straight RGBA 0..1; alpha 0 gives a transparent PNG.
    fit : bool
        Frame the visible parts of this view tightly instead of through the
        file's camera.
    zoom : float
        Magnification of the file's camera.
    """

    size: tuple = (512, 512)
    mode: str = "smooth"
    samples: int = 4
    background: tuple = (0.0, 0.0, 0.0, 0.0)
    fit: bool = False
    zoom: float = 1.0

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")


class ImageRenderer:
    """A character, a player and an offscreen target, reused for many images.

    Parameters
    ----------
    character : Character
    options : RenderOptions
    """

    def __init__(self, character: Character, options: RenderOptions = RenderOptions()) -> None:
        self.character = character
        self.options = options
        self.player = Player(character)
        self.offscreen = Offscreen(character, options.size, options.samples)
        self.camera = ViewCamera(character, options.size, zoom=options.zoom)

    def frame(self, yaw: float, pitch: float, roll: float, time: float = 0.0) -> Frame:
        return self.player.update(yaw, pitch, roll, time, self.options.mode)

    def render(self, yaw: float, pitch: float, roll: float, time: float = 0.0) -> Image.Image:
        """One view as a PIL image (RGB over an opaque background, else RGBA)."""
        f = self.frame(yaw, pitch, roll, time)
        o = self.options
        camera = self.camera
        if o.fit:
            camera = ViewCamera(self.character, o.size, zoom=o.zoom, frame=fit_frame(f, self.character))
        self.offscreen.set_camera(camera)
        return self.offscreen.image(f, o.background)

    def turntable(self, frames: int = 36, pitch: float = 0.0, roll: float = 0.0, start_yaw: float = 0.0,
                  time: float = 0.0, fps: Optional[float] = None) -> list[Image.Image]:
        """A full yaw turn: `frames` images at yaw ``start_yaw + 360 k / frames``.

        With `fps`, time advances by 1 / fps a frame from `time` (poses play
        during the turn); otherwise every frame is at `time`.
        """
        out = []
        for k in range(frames):
            t = time + (k / fps if fps else 0.0)
            out.append(self.render(start_yaw + 360.0 * k / frames, pitch, roll, t))
        return out

    def release(self) -> None:
        self.offscreen.release()
