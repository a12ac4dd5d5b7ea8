"""`toon25d view FILE`: the interactive viewer (a pyglet window).

FILE is a `.glb` from ``toon25d export``, a source model (``*.toon.json``) or an SVG drawing,
which is exported to a temporary file first (the player itself only ever reads
the `.glb`). Drag to turn, shift-drag to roll, 1-6 for the six named views,
K for the key views, L for limited / smooth, space to play poses, T for a
turntable, R to reset, S for a screenshot, H for the HUD; see docs/player.md.
"""
import contextlib
import os
import sys
import tempfile

from toon25d.errors import UserError
from toon25d.inputs import is_source, read_source


def is_source_model(path):
    """Whether a path names a source model or a drawing (exported before playing) rather than a `.glb`."""
    return is_source(path)


@contextlib.contextmanager
def open_glb(path, quiet=False):
    """Yield the path of a `.glb` for FILE: FILE itself, or a temporary export of a source model or drawing."""
    if not os.path.exists(path):
        raise UserError(f"{path}: no such file")
    if not is_source(path):
        yield path
        return
    from toon25d.exporter import WriteError, export_model

    model = read_source(path)
    with tempfile.TemporaryDirectory(prefix="toon25d-view-") as folder:
        out = os.path.join(folder, os.path.basename(path).rsplit(".", 2)[0] + ".glb")
        if not quiet:
            print(f"exporting {path} ...", file=sys.stderr, flush=True)
        try:
            export_model(model, out)
        except WriteError as e:
            raise UserError(str(e)) from None
        yield out


@contextlib.contextmanager
def open_character(path, quiet=False):
    """Yield the loaded `Character` of FILE (a `.glb`, a source model or a drawing); errors become UserError."""
    from toon25d.runtime import LoadError, load_character

    with open_glb(path, quiet) as glb:
        try:
            character = load_character(glb)
        except LoadError as e:
            raise UserError(str(e)) from None
        yield character


def add_parser(sub):
    from toon25d.cmd_render import add_common, parse_size, parse_view

    p = sub.add_parser("view", help="open a .glb (or a source model) in the interactive viewer",
                       description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("file", metavar="FILE", help="a .glb from toon25d export, or a source model (*.toon.json)")
    p.add_argument("--view", type=parse_view, default=(0.0, 0.0, 0.0), metavar="Y,P,R",
                   help="starting yaw,pitch,roll in degrees (default 0,0,0)")
    add_common(p)
    p.add_argument("--size", type=parse_size, default=(800, 800), metavar="WxH", help="window size (default 800x800)")
    p.add_argument("--samples", type=int, default=4, metavar="N", help="multisampling where available (default 4)")
    p.add_argument("--max-fps", type=float, default=60.0, metavar="N",
                   help="redraw rate cap, 0 for as fast as possible (default 60)")
    p.add_argument("--screenshot-dir", default=".", metavar="DIR", help="where S saves PNGs (default .)")
    p.add_argument("--trace", metavar="FILE", help="append the view state as JSON lines (for tests and scripts)")
    p.add_argument("--frames", type=int, default=None, metavar="N", help="close after N frames")
    p.set_defaults(run=run)


def run(args):
    if not os.path.isdir(args.screenshot_dir):
        raise UserError(f"--screenshot-dir {args.screenshot_dir}: no such folder")
    with open_character(args.file) as character:
        try:
            import pyglet  # noqa: F401
        except ImportError as e:
            raise UserError(f"the viewer needs pyglet ({e}); pip install 'toon25d[runtime]'") from None
        from toon25d.runtime import RenderError
        from toon25d.runtime.viewer_window import open_window

        try:
            open_window(character, size=args.size, start=args.view, mode=args.mode, time=args.time,
                        trace=args.trace, screenshot_dir=args.screenshot_dir, max_frames=args.frames,
                        max_fps=args.max_fps, samples=args.samples)
        except RenderError as e:
            raise UserError(str(e)) from None
        except Exception as e:  # pyglet's display errors (no DISPLAY, no GLX) have no common base class
            if type(e).__module__.startswith("pyglet"):
                raise UserError(f"cannot open a window: {e} (set DISPLAY, or use toon25d render)") from None
            raise
    return 0
