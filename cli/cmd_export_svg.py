"""`toon25d export-svg MODEL -o DRAWING.svg`: any model as a drawing (Inkscape layers) that imports back the same."""
import sys

from toon25d.cli.errors import UserError


def add_parser(sub):
    p = sub.add_parser("export-svg", help="write a model as an SVG drawing for Inkscape (imports back unchanged)")
    p.add_argument("model", metavar="MODEL", help="a source model (*.toon.json) or a drawing")
    p.add_argument("-o", "--output", required=True, metavar="DRAWING.svg")
    p.set_defaults(run=run)


def run(args):
    from toon25d.cli.atomic_text import check_output_folder, write_bytes_atomically
    from toon25d.authoring.export_svg import export_svg
    from toon25d.cli.advice import advised
    from toon25d.source_files import read_source
    from toon25d.cli.output_paths import check_not_inputs

    if not args.output.lower().endswith(".svg"):
        raise UserError(f"-o {args.output}: the drawing's name should end in .svg")
    check_output_folder(args.output)
    check_not_inputs([args.output], [args.model])
    model = read_source(args.model, advise=advised)
    data = export_svg(model)
    write_bytes_atomically(args.output, data)
    views = sum(len(p.views) for p in model.poses)
    print(f"{args.model} -> {args.output}: {len(model.parts)} parts, {views} views, {len(data) / 1e6:.2f} MB",
          file=sys.stderr)
    return 0
