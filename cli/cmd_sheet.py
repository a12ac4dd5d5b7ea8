"""`toon25d sheet MODEL -o sheet.png [--size N] [--columns C]`: a contact sheet of the exact solver."""
import os
import sys

from toon25d.cli.advice import advised
from toon25d.source_files import read_source
from toon25d.cli.errors import UserError


def add_parser(sub):
    p = sub.add_parser("sheet", help="draw a model in the named, key and a few oblique views into one PNG")
    p.add_argument("model", metavar="MODEL", help="a source model (*.toon.json) or an SVG drawing")
    p.add_argument("-o", "--output", required=True, metavar="PNG", help="image to write (PNG)")
    p.add_argument("--size", type=int, default=256, metavar="N", help="pixels per view, width and height (default 256)")
    p.add_argument("--columns", type=int, default=6, metavar="C", help="views per row (default 6)")
    p.set_defaults(run=run)


def run(args):
    from toon25d.cli.output_paths import check_not_inputs
    from toon25d.reports.contact_sheet import render_sheet

    if not 32 <= args.size <= 4096:
        raise UserError(f"--size must be between 32 and 4096 pixels, got {args.size}")
    if args.columns < 1:
        raise UserError(f"--columns must be at least 1, got {args.columns}")
    folder = os.path.dirname(os.path.abspath(args.output))
    if not os.path.isdir(folder):
        raise UserError(f"cannot write {args.output}: no folder {folder}")
    check_not_inputs([args.output], [args.model])
    model = read_source(args.model, advise=advised)
    image = render_sheet(model, size=args.size, columns=args.columns)
    write_png_atomically(image, args.output)
    print(f"{args.output}: {image.width}x{image.height}", file=sys.stderr)
    return 0


def write_png_atomically(image, path):
    """Save a PIL image as PNG, whole or not at all (the project's one atomic writer)."""
    from toon25d.runtime.atomic_files import WriteError, write_atomic

    try:
        write_atomic(path, lambda f: image.save(f, format="PNG", optimize=True))
    except WriteError as e:
        raise UserError(f"cannot write {path}: {e.reason}") from None
