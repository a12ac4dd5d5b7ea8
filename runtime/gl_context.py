"""gl_context: the headless OpenGL context (EGL), with one clear error when there is none."""
from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import moderngl


class RenderError(RuntimeError):
    """OpenGL is missing or too old for the player; the message says what to install."""


REQUIRED = 430  # glMultiDrawElementsIndirect is core in 4.3


def headless_context() -> moderngl.Context:
    """A standalone moderngl context through EGL (Mesa llvmpipe works).

    Raises
    ------
    RenderError
        No EGL, no moderngl, or OpenGL older than 4.3.
    """
    try:
        import moderngl  # noqa: PLC0415  optional (toon25d[runtime]): its absence is the RenderError below
    except ImportError as e:
        raise RenderError(f"moderngl is not installed ({e}); pip install 'toon25d[runtime]'") from None
    try:
        ctx = moderngl.create_context(standalone=True, backend="egl", require=330)
    except Exception as e:  # noqa: BLE001  moderngl raises plain Exception for a missing EGL
        raise RenderError(f"cannot create a headless OpenGL context through EGL ({e}); on Debian install "
                          f"libegl1 and libgl1-mesa-dri (tools/setup.sh does)") from None
    check_version(ctx)
    return ctx


def check_version(ctx: moderngl.Context) -> None:
    if ctx.version_code < REQUIRED and "GL_ARB_multi_draw_indirect" not in ctx.extensions:
        raise RenderError(f"OpenGL {ctx.version_code / 100:.1f} ({ctx.info.get('GL_RENDERER')}) is too old: "
                          f"the player needs 4.3 or GL_ARB_multi_draw_indirect")
