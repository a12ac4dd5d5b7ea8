"""`toon25d bench FILE [--json]`: how fast the player plays a file, against the player's quality
bars (300 FPS, 80% of static, 50 us, 100x the solver).

Offscreen at 512x512 (EGL; Mesa llvmpipe on the project machine): the player's
frames per second (each frame a new view of a turntable in smooth mode: the
update, the upload and the draws), the rate of drawing the same triangles
statically (placed once on the CPU, same passes, nothing per frame) as its
limit, the per-frame update alone in microseconds, and the cost of solving the
view per frame with the core solver instead. The player and the static
baseline are timed in alternating bursts, so a shared machine's load hits both
alike: FPS is the best burst (with the median), the player / static fraction
the median of the back-to-back pairs.

FILE is a `.glb` or a source model (``*.toon.json``, exported first). The
solver comparison needs the source model: FILE itself, or ``--model``.
"""
import json
import os
import sys

from toon25d.cli.argtypes import image_size
from toon25d.cli.errors import UserError
from toon25d.file_names import is_source

def add_parser(sub):
    p = sub.add_parser("bench", help="benchmark the player on a file (FPS, static limit, update cost, vs the solver)",
                       description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("file", metavar="FILE", help="a .glb, a source model (*.toon.json) or an SVG drawing")
    p.add_argument("--model", metavar="MODEL", help="the source model of a .glb, for the solver comparison")
    p.add_argument("--size", type=image_size, default=(512, 512), metavar="WxH", help="pixels (default 512x512)")
    p.add_argument("--samples", type=int, default=0, metavar="N",
                   help="multisampling for the FPS figures (default 0; --samples 4 is what render uses)")
    p.add_argument("--bursts", type=int, default=12, metavar="N", help="timed bursts of each contender (default 12)")
    p.add_argument("--frames", type=int, default=60, metavar="N", help="frames per burst (default 60)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    p.set_defaults(run=run)


def run(args):
    from toon25d.cli.inputs import open_named_file
    from toon25d.player_benchmark import bench_file, report_lines
    from toon25d.runtime import RenderError

    if args.bursts < 1 or args.frames < 1:
        raise UserError("--bursts and --frames must be at least 1")
    model = args.model or (args.file if is_source(args.file) else None)
    if model and not os.path.exists(model):
        raise UserError(f"--model {model}: no such file")
    try:
        result = bench_file(open_named_file(args.file, quiet=args.json), model, args.size, args.samples, args.bursts,
                            args.frames)
    except RenderError as e:
        raise UserError(str(e)) from None
    result["file"] = args.file
    if args.json:
        json.dump(result, sys.stdout, indent=1)
        print()
    else:
        lines = report_lines(result)
        if result["solve_us"] is None:  # the command line's advice: where the source model comes from
            lines[-1] = "solver per frame       n/a (give the source model: FILE.toon.json or --model)"
        print("\n".join(lines))
    return 0
