"""`toon25d import DRAWING.svg -o MODEL.toon.json`: a drawing becomes a source model (see docs/authoring.md)."""
import sys

from toon25d.cli.argtypes import positive_number
from toon25d.cli.errors import UserError


def _mirror(text):
    import argparse

    if text == "none":
        return text  # no automatic mirroring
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
    p.add_argument("--depth", choices=("drawn", "anchors", "order"), default="drawn",
                   help="drawn: depth from the 3D anchors, kept in the drawn stacking where parts overlap in a key "
                        "view; anchors: from the 3D anchors alone (the paper's); order: the drawn stacking as ranks "
                        "in every key view (default drawn)")
    p.add_argument("--edge", type=positive_number, default=None, metavar="LENGTH",
                   help="target mesh edge length in drawing units (default: fitted to each part)")
    p.add_argument("--mirror", type=_mirror, action="append", default=[], metavar="A:B",
                   help="make view B from view A mirrored left-right, _l/_r parts swapped (repeatable); "
                        "'none': no automatic mirroring (by default a missing left or right view is made "
                        "from the other when the parts' left/right pairing is unambiguous)")


def import_options(args):
    from toon25d.authoring import ImportOptions

    return ImportOptions(depth=args.depth, edge_length=args.edge,
                         mirror=tuple(m for m in args.mirror if m != "none"), auto_mirror="none" not in args.mirror)


def run(args):
    from toon25d.core.document_json import document_json
    from toon25d.cli.atomic_text import check_output_folder, write_bytes_atomically
    from toon25d.authoring import DrawingError, import_drawing
    from toon25d.authoring.boundary_loops import LoopLimitError
    from toon25d.cli.advice import advised
    from toon25d.source_files import print_warnings

    if not args.output.endswith(".json"):
        raise UserError(f"-o {args.output}: the model's name should end in .toon.json")
    check_output_folder(args.output)
    try:
        result = import_drawing(args.drawing, import_options(args))
    except DrawingError as e:
        # What was found before the import stopped helps as much as when it succeeds (a spin warning
        # names the view whose match then failed).
        print_warnings([advised(w) for w in e.warnings], "toon25d import: ")
        for problem in e.problems:
            print(advised(problem), file=sys.stderr)
        raise UserError(f"{len(e.problems)} problem{'s' if len(e.problems) != 1 else ''} in {args.drawing}; "
                        "nothing written") from None
    except LoopLimitError as e:
        # A backstop: the reader refuses a part of that many subpaths first, located (read_svg.MAX_PART_LOOPS).
        raise UserError(f"{args.drawing}: {e}; nothing written") from None
    except OSError as e:
        raise UserError(f"{args.drawing}: {e.strerror or e}") from None
    print_warnings([advised(w) for w in result.warnings], "toon25d import: ")
    for line in left_out_notes(result.inferred):
        print(f"toon25d import: note: {line}", file=sys.stderr)
    write_bytes_atomically(args.output, document_json(result.document).encode("utf-8"))
    print(result.summary(args.drawing, args.output))
    return 0


def left_out_notes(inferred):
    """One line per view on the parts a drawing leaves out of it on purpose (covered there).

    A part left out of a view is hidden there, shaped as in the nearest view that draws it and
    placed where its 3D anchor projects. That is the way to draw a part the view does not show,
    so it is a note, not a warning; a part left out on the side that faces a drawn view is likely
    forgotten, and the importer warns about it instead (`InferredPart.likely_forgotten`), so it is
    not here.

    Parameters
    ----------
    inferred : list of InferredPart
        `ImportResult.inferred`, in the import's order (pose, then part).

    Returns
    -------
    lines : list of str
        ``view 'back' leaves out 'belly', 'tail': hidden there, shaped as in view 'right', placed where
        the other views put them``; a part shaped from another view than the others of its line names
        that view after it.
    """
    views = {}
    for item in inferred:
        if not item.likely_forgotten:
            views.setdefault(item.where(), []).append(item)
    lines = []
    for where, items in views.items():
        sources = list(dict.fromkeys(item.shape_view for item in items))
        if len(sources) == 1:
            names = ", ".join(repr(item.part) for item in items)
            shaped = f", shaped as in view {sources[0]!r}"
        else:
            names = ", ".join(f"{item.part!r} (shaped as in view {item.shape_view!r})" for item in items)
            shaped = ""
        lines.append(f"{where} leaves out {names}: hidden there{shaped}, placed where the other views put "
                     f"{'it' if len(items) == 1 else 'them'}")
    return lines
