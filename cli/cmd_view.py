"""`toon25d view FILE`: the interactive viewer (a pyglet window).

FILE is a `.glb` from ``toon25d export``, a source model (``*.toon.json``) or an SVG drawing,
which is baked in memory first (the player itself only ever reads the file's bytes). Drag to
turn, shift-drag to roll, 1-6 for the six named views,
K for the key views, L for limited / smooth, space to play poses, T for a
turntable, R to reset, S for a screenshot, H for the HUD; see docs/player.md.
With --watch it reloads FILE whenever the file is saved (a drawing is imported
again); a save that fails keeps the last good model on screen and shows the
error in the window, and a load that never ends is stopped at the next save.
"""
import functools
import os
import sys

from toon25d.cli.errors import UserError
from toon25d.cli.output_paths import check_not_inputs
from toon25d.file_names import is_source


def add_parser(sub):
    from toon25d.cli.argtypes import add_time_and_mode, image_size, view_angles

    p = sub.add_parser("view", help="open a .glb (or a source model) in the interactive viewer",
                       description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("file", metavar="FILE", help="a .glb from toon25d export, a source model (*.toon.json) or an SVG drawing")
    p.add_argument("--view", type=view_angles, default=(0.0, 0.0, 0.0), metavar="Y,P,R",
                   help="starting yaw,pitch,roll in degrees (default 0,0,0)")
    add_time_and_mode(p)
    p.add_argument("--size", type=image_size, default=(800, 800), metavar="WxH", help="window size (default 800x800)")
    p.add_argument("--samples", type=int, default=4, metavar="N", help="multisampling where available (default 4)")
    p.add_argument("--max-fps", type=float, default=60.0, metavar="N",
                   help="redraw rate cap, 0 for as fast as possible (default 60)")
    p.add_argument("--screenshot-dir", default=".", metavar="DIR", help="where S saves PNGs (default .)")
    p.add_argument("--trace", metavar="FILE", help="append the view state as JSON lines (for tests and scripts)")
    p.add_argument("--frames", type=int, default=None, metavar="N", help="close after N frames")
    p.add_argument("--watch", action="store_true",
                   help="reload FILE whenever it is saved (a drawing or model is imported and exported again, in "
                        "memory); a failed save keeps the last good model and shows the error in the window")
    p.set_defaults(run=run)


def run(args):
    from toon25d.cli.advice import advised
    from toon25d.cli.inputs import open_named_file
    from toon25d.open_character import open_character
    from toon25d.source_watcher import SourceWatcher

    if not os.path.isdir(args.screenshot_dir):
        raise UserError(f"--screenshot-dir {args.screenshot_dir}: no such folder")
    if args.trace is not None:  # (appended to, line by line)
        check_not_inputs([args.trace], [args.file], "--trace")
    watcher = None
    if args.watch:
        if not os.path.exists(args.file):
            raise UserError(f"{args.file}: no such file")
        watcher = SourceWatcher(args.file, load=functools.partial(open_character, advise=advised))
        if is_source(args.file):
            print(f"exporting {args.file} ...", file=sys.stderr, flush=True)
        character = watcher.load_now()
    else:
        character = open_named_file(args.file)
    try:
        import pyglet  # noqa: F401
    except ImportError as e:
        raise UserError(f"the viewer needs pyglet ({e}); pip install 'toon25d[runtime]'") from None
    from toon25d.runtime import RenderError
    from toon25d.runtime.viewer_window import open_window

    try:
        open_window(character, size=args.size, start=args.view, mode=args.mode, time=args.time,
                    trace=args.trace, screenshot_dir=args.screenshot_dir, max_frames=args.frames,
                    max_fps=args.max_fps, samples=args.samples, reload=watcher)
    except RenderError as e:
        raise UserError(str(e)) from None
    except Exception as e:  # pyglet's display errors (no DISPLAY, no GLX) have no common base class
        if type(e).__module__.startswith("pyglet"):
            raise UserError(f"cannot open a window: {e} (set DISPLAY, or use toon25d render)") from None
        raise
    finally:
        if watcher is not None:
            watcher.close()  # its loader process, also when no window opened
    return 0
