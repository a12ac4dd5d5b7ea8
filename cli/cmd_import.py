"""`toon25d import DRAWING.svg -o MODEL.toon.json`: a drawing becomes a source model (see docs/authoring.md)."""
import sys

from toon25d.argtypes import positive_number
from toon25d.errors import UserError


def _mirror(text):
    import argparse

    src, sep, dst = text.partition(":")
    if not sep or not src or not dst or src == dst:
        raise argparse.ArgumentTypeError(f"expected SOURCE:TARGET view names (e.g. right:left), got {text!r}")
    return src, dst


def add_parser(sub):
    p = sub.add_parser("import", help="turn an SVG drawing (views as layers, parts as shapes) into a source model")
    p.add_argument("drawing", metavar="DRAWING.svg")
    p.add_argument("-o", "--output", required=True, metavar="MODEL.toon.json")
    add_import_options(p)
    p.set_defaults(run=run)


def add_import_options(p):
    """The import options (other commands read drawings with the defaults)."""
    p.add_argument("--depth", choices=("anchors", "order"), default="anchors",
                   help="anchors: depth from the 3D anchors (the paper's); order: each view stacks exactly as drawn "
                        "(default anchors)")
    p.add_argument("--edge", type=positive_number, default=None, metavar="LENGTH",
                   help="target mesh edge length in drawing units (default: fitted to each part)")
    p.add_argument("--mirror", type=_mirror, action="append", default=[], metavar="A:B",
                   help="make view B from view A mirrored left-right, _l/_r parts swapped (repeatable)")


def import_options(args):
    from toon25d.authoring import ImportOptions

    return ImportOptions(depth=args.depth, edge_length=args.edge, mirror=tuple(args.mirror))


def run(args):
    from toon25d.document_text import document_json
    from toon25d.atomic_text import check_output_folder, write_bytes_atomically
    from toon25d.authoring import DrawingError, import_drawing
    from toon25d.authoring.boundary_loops import LoopLimitError

    if not args.output.endswith(".json"):
        raise UserError(f"-o {args.output}: the model's name should end in .toon.json")
    check_output_folder(args.output)
    try:
        result = import_drawing(args.drawing, import_options(args))
    except DrawingError as e:
        for problem in e.problems:
            print(problem, file=sys.stderr)
        raise UserError(f"{len(e.problems)} problem{'s' if len(e.problems) != 1 else ''} in {args.drawing}; "
                        "nothing written") from None
    except LoopLimitError as e:
        # A backstop: the reader refuses a part of that many subpaths first, located (read_svg.MAX_PART_LOOPS).
        raise UserError(f"{args.drawing}: {e}; nothing written") from None
    except OSError as e:
        raise UserError(f"{args.drawing}: {e.strerror or e}") from None
    for warning in result.warnings:
        print(f"toon25d import: warning: {warning}", file=sys.stderr)
    for view, part in result.inferred:
        print(f"toon25d import: {args.drawing}: view {view!r} does not draw part {part!r}: hidden there, "
              "its shape and anchor inferred", file=sys.stderr)
    write_bytes_atomically(args.output, document_json(result.document).encode("utf-8"))
    print(result.summary(args.drawing, args.output))
    return 0
