"""`toon25d preview FILE -o page.html`: a web page that plays a character in any browser.

FILE is a `.glb`, a source model (``*.toon.json``) or an SVG drawing (exported in memory). The
page is one self-contained HTML file: the player in JavaScript and three.js are inside it, and it
requests nothing. The `.glb` goes beside the page (``NAME.glb``, and ``NAME.glb.js``, the same
bytes for a page opened from file://) or, with --embed, into it. With --serve the page is served
on 127.0.0.1 and reloads whenever FILE is saved (a drawing or model is exported again); a save
that fails keeps the last good version on screen and shows the error in the page. See
docs/preview.md. The page and the server are the library's (`toon25d.preview_server`).
"""
import os
import sys

from toon25d.cli.argtypes import add_time_and_mode, positive_number, view_angles, whole_number
from toon25d.cli.errors import UserError
from toon25d.cli.output_paths import check_not_inputs, make_output_folder
from toon25d.file_names import is_source

DEFAULT_PORT = 8725  # toon25d.preview_server.DEFAULT_PORT, without loading the server to build the parser

# ---- the command --------------------------------------------------------------------------------

# 0 asks the system for any free port.
_port = whole_number(0, 65535, "a port number")


def add_parser(sub):
    p = sub.add_parser("preview", help="a web page that plays a .glb (or a source model or drawing) in a browser",
                       description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("file", metavar="FILE", help="a .glb from toon25d export, a source model (*.toon.json) or a drawing")
    out = p.add_mutually_exclusive_group(required=True)
    out.add_argument("-o", "--output", metavar="PAGE.html", help="write the page (and the .glb beside it)")
    out.add_argument("--serve", action="store_true",
                     help="serve the page on 127.0.0.1 and reload it whenever FILE is saved (Ctrl+C stops)")
    p.add_argument("--embed", action="store_true", help="put the .glb into the page (one file) instead of beside it")
    p.add_argument("--port", type=_port, default=None, metavar="N",
                   help=f"--serve: the port on 127.0.0.1 (default {DEFAULT_PORT}; 0 for any free one)")
    p.add_argument("--for", dest="seconds", type=positive_number, default=None, metavar="SECONDS",
                   help="--serve: stop after SECONDS (default: until Ctrl+C)")
    p.add_argument("--view", type=view_angles, default=(0.0, 0.0, 0.0), metavar="Y,P,R",
                   help="the starting yaw,pitch,roll in degrees (default 0,0,0)")
    add_time_and_mode(p)
    p.set_defaults(run=run)


def run(args):
    from toon25d.cli.advice import advised
    from toon25d.preview_server import PortUnavailable, glb_of, serve, write_page

    if args.serve:
        if args.embed:
            raise UserError("--embed is for -o (a served page always reads the .glb from the server)")
        port = DEFAULT_PORT if args.port is None else args.port
        try:
            return serve(args.file, port, view=args.view, mode=args.mode, time_=args.time, seconds=args.seconds,
                         advise=advised)
        except PortUnavailable as e:
            raise UserError(f"{e} (try another --port, or --port 0)") from None
    if args.port is not None or args.seconds is not None:
        raise UserError("--port and --for are for --serve")
    if not args.output.lower().endswith((".html", ".htm")):
        raise UserError(f"-o {args.output}: the page must be an .html file")
    check_not_inputs([args.output], [args.file])
    if is_source(args.file):
        print(f"exporting {args.file} ...", file=sys.stderr, flush=True)
    glb = glb_of(args.file, advise=advised)
    make_output_folder(args.output, "preview")  # after the input is read: a refused one leaves no empty folder
    paths = write_page(glb, args.output, embed=args.embed, view=args.view, mode=args.mode, time_=args.time,
                       source=None if is_source(args.file) else args.file)
    size = os.path.getsize(paths[0])
    if args.embed:
        print(f"{paths[0]}: {glb.name} ({glb.part_count} parts), the .glb embedded, {size / 1e6:.2f} MB")
    else:
        beside = ", ".join(os.path.basename(p) for p in paths[1:]) or "the .glb itself"
        print(f"{paths[0]}: {glb.name} ({glb.part_count} parts), beside it {beside}")
    return 0
