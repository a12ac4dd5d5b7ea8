"""`toon25d validate MODEL...`: one line per problem; exit 1 if any."""
import sys

from toon25d.core import ModelError, read_model


def add_parser(sub):
    p = sub.add_parser("validate", help="check source models (*.toon.json) and list every problem")
    p.add_argument("models", nargs="+", metavar="MODEL")
    p.set_defaults(run=run)


def run(args):
    bad = 0
    for path in args.models:
        try:
            model = read_model(path)
        except ModelError as e:
            bad += 1
            for problem in e.problems:
                print(f"{path}: {problem}")
            continue
        views = sum(len(p.views) for p in model.poses)
        poses = f"{len(model.poses)} pose{'s' if len(model.poses) != 1 else ''}"
        print(f"{path}: ok ({len(model.parts)} parts, {views} key views, {poses})", file=sys.stderr)
    return 1 if bad else 0
