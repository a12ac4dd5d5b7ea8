"""pyglet_window: an OpenGL 3.3 core window and pyglet's event loop, for the viewer and the editor.

Both windows ask for the same context: multisampled where the display offers
it, else without; the first configuration the display accepts wins. pyglet is
imported inside the functions (it needs a display, and the package must import
without one, e.g. for headless rendering and the tests).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Optional, Sequence

from .gl_context import RenderError

if TYPE_CHECKING:
    import pyglet

NO_CONTEXT = "the display offers no OpenGL 3.3 core context"


def create_window(size: Sequence[int], caption: str, samples: int, depth_size: Optional[int] = None,
                  no_context: str = NO_CONTEXT) -> pyglet.window.Window:
    """A resizable pyglet window without vsync, multisampled where the display offers it.

    Parameters
    ----------
    size : (int, int)
        Width and height, pixels.
    caption : str
        The window's title.
    samples : int
        Multisampling; 0 or 1 asks for none. Without a multisampled configuration
        the window opens without multisampling.
    depth_size : int, optional
        Bits of the depth buffer to ask for (default: pyglet's choice).
    no_context : str
        The error's message when the display offers no configuration at all.

    Returns
    -------
    window : pyglet.window.Window

    Raises
    ------
    RenderError
        The display offers no OpenGL 3.3 core context.
    """
    import pyglet  # noqa: PLC0415  needs a display: the package imports without one

    # No glGetError after every call; set before pyglet.gl is first imported (the Config below imports it).
    pyglet.options["debug_gl"] = False
    base = dict(double_buffer=True, major_version=3, minor_version=3, forward_compatible=True)
    if depth_size is not None:
        base["depth_size"] = depth_size
    configs = [pyglet.gl.Config(sample_buffers=1, samples=samples, **base)] if samples > 1 else []
    configs.append(pyglet.gl.Config(**base))
    for config in configs:
        try:
            return pyglet.window.Window(int(size[0]), int(size[1]), caption=caption, resizable=True, config=config,
                                        vsync=False)
        except (pyglet.window.NoSuchConfigException, pyglet.gl.ContextException):
            continue
    raise RenderError(no_context)


def run_app(max_fps: float) -> None:
    """Run pyglet's event loop until its last window closes, redrawing at most `max_fps` times a second.

    Parameters
    ----------
    max_fps : float
        Redraw rate cap; 0 (or None) redraws as fast as possible.
    """
    import pyglet  # noqa: PLC0415  needs a display: see create_window

    pyglet.app.run(1.0 / max_fps if max_fps and max_fps > 0 else 0)
