"""`toon25d solve MODEL --view YAW,PITCH,ROLL [--time T] [--limited] [--json]`.

Prints the exact solver's answer for one view, for pipelines and checking.
"""
import json

import numpy as np

from toon25d.core import SolveOptions, euler_to_matrix, matrix_to_euler, model_precompute, snap_rotation
from toon25d.cli.argtypes import view_angles
from toon25d.cli.advice import advised
from toon25d.source_files import read_source
from toon25d.core.solve import ANCHOR_METHODS, SHAPE_METHODS, WEIGHT_METHODS
from toon25d.cli.errors import UserError


def add_parser(sub):
    p = sub.add_parser("solve", help="evaluate a model's exact solution in one view")
    p.add_argument("model", metavar="MODEL", help="a source model (*.toon.json) or an SVG drawing")
    p.add_argument("--view", type=view_angles, required=True, metavar="YAW,PITCH,ROLL",
                   help="view rotation as Euler angles in degrees (use --view=-90,0,0 for negative yaw)")
    p.add_argument("--time", type=float, default=0.0, help="time, for models with poses (default 0)")
    p.add_argument("--limited", nargs="?", const=10.0, type=float, default=None, metavar="STEP",
                   help="snap yaw, pitch and roll to multiples of STEP degrees first "
                        "(default 10: the paper's limited-style camera)")
    p.add_argument("--weights", choices=WEIGHT_METHODS, default="frobenius", help="view weight scheme (default: eq. 3)")
    p.add_argument("--anchors", choices=ANCHOR_METHODS, default="distorted", help="anchor scheme (default: eq. 4)")
    p.add_argument("--shapes", choices=SHAPE_METHODS, default="arap", help="shape blending (default: ARAP, eq. 5)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run)


def solve_view(model, view, time=0.0, limited=None, options=None):
    """The exact solution of one view as the JSON-ready dict that `toon25d solve --json` prints."""
    R = euler_to_matrix(*view)
    if limited is not None:
        if not limited > 0:
            raise UserError(f"--limited step must be > 0 degrees, got {limited:g}")
        R = snap_rotation(R, limited)
    solver = model_precompute(model, options)
    sol = solver.evaluate(R[None], time=time)
    yaw, pitch, roll = matrix_to_euler(R)
    return {
        "model": model.name,
        "view": {"yaw": yaw, "pitch": pitch, "roll": roll},
        "time": float(time),
        "key_views": solver.key_names,
        "weights": sol.weights[0].tolist(),
        "parts": [
            {"name": part.name, "anchor": sol.anchors[0, i].tolist(), "depth": float(sol.depths[0, i]),
             "color": sol.colors[0, i].tolist(), "vertices": sol.shapes[i][0].tolist()}
            for i, part in enumerate(model.parts)
        ],
    }


def run(args):
    model = read_source(args.model, advise=advised)
    options = SolveOptions(weights=args.weights, anchors=args.anchors, shapes=args.shapes)
    result = solve_view(model, args.view, time=args.time, limited=args.limited, options=options)
    if args.json:
        print(json.dumps(result))
        return 0
    v = result["view"]
    print(f"{result['model']}: yaw {v['yaw']:.4g}, pitch {v['pitch']:.4g}, roll {v['roll']:.4g}, time {result['time']:g}")
    print("weights: " + ", ".join(f"{n} {w:.4f}" for n, w in zip(result["key_views"], result["weights"])))
    order = np.argsort([p["depth"] for p in result["parts"]], kind="stable")[::-1]
    print(f"{'part':<16} {'anchor x':>10} {'anchor y':>10} {'depth':>10}  color (sRGB)")
    for i in order:
        p = result["parts"][i]
        c = " ".join(f"{x:.3f}" for x in p["color"])
        print(f"{p['name']:<16} {p['anchor'][0]:>10.4f} {p['anchor'][1]:>10.4f} {p['depth']:>10.4f}  {c}")
    return 0
