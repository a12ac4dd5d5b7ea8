"""`toon25d paper OUT_DIR [--report PATH] [--samples DIR] [--quick] [--no-bench]`: the paper's figures and report.

Writes one PNG per figure and ``paper-reproduction.md`` into OUT_DIR; ``--report`` writes a copy of the
report elsewhere too, its figure links pointing into OUT_DIR. The project's committed report comes from
``toon25d paper docs/paper --report docs/paper-reproduction.md``.
"""
import os
import shlex
import sys
from pathlib import Path

from toon25d.cli.errors import UserError
from toon25d.cli.output_paths import check_not_inputs


def add_parser(sub):
    p = sub.add_parser("paper", help="regenerate the paper's comparisons: PNG figures and paper-reproduction.md")
    p.add_argument("out_dir", metavar="OUT_DIR", help="folder for the figures and paper-reproduction.md")
    p.add_argument("--report", action="append", default=[], metavar="PATH",
                   help="also write the report here (figure links adjusted); may be repeated")
    p.add_argument("--samples", default="samples", metavar="DIR",
                   help="folder of *.toon.json sample models (default: samples)")
    p.add_argument("--quick", action="store_true", help="coarse grids and small figures (seconds, for tests)")
    p.add_argument("--no-bench", dest="bench", action="store_false",
                   help="do not run the player's benchmark for Table 1's FPS column")
    p.set_defaults(run=run)


def _command_line(args):
    words = ["toon25d", "paper", args.out_dir]
    for r in args.report:
        words += ["--report", r]
    if args.samples != "samples":
        words += ["--samples", args.samples]
    if args.quick:
        words.append("--quick")
    if not args.bench:
        words.append("--no-bench")
    return " ".join(shlex.quote(w) for w in words)


def run(args):
    try:
        from toon25d.reports.paper import write_paper_reproduction
    except ModuleNotFoundError as e:
        if e.name != "matplotlib":
            raise
        raise UserError("the figures need matplotlib: pip install 'toon25d[paper]'") from None

    samples = Path(args.samples)
    if not samples.is_dir():
        raise UserError(f"no samples folder {args.samples} (give one with --samples DIR)")
    if not any(samples.glob("*.toon.json")):
        raise UserError(f"no *.toon.json models in {args.samples}")
    out = Path(args.out_dir)
    if out.exists() and not out.is_dir():
        raise UserError(f"{args.out_dir} exists and is not a folder")
    for target in [out] + [Path(r).parent for r in args.report]:
        probe = target
        while not probe.exists():
            probe = probe.parent
        if not os.access(probe, os.W_OK):
            raise UserError(f"cannot write into {target}")
    for r in args.report:
        if Path(r).is_dir():
            raise UserError(f"--report {r} is a folder; give a file name")
    check_not_inputs(args.report, sorted(str(p) for p in samples.glob("*.toon.json")), "--report")
    try:
        result = write_paper_reproduction(out, samples_dir=samples, report_copies=args.report, quick=args.quick,
                                          bench=args.bench, command=_command_line(args))
    except ValueError as e:
        raise UserError(str(e)) from None
    except OSError as e:
        raise UserError(f"cannot write: {e.strerror or e}") from None
    print(result["report"], file=sys.stderr)
    return 0
