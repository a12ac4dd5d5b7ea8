"""Regenerate every sample model, deterministically (the same bytes every run).

    .venv/bin/python samples/make_all.py [--out FOLDER]

Each ``make_<name>.py`` builds one character; this writes them all (by default
into this folder) and then the table of samples in the top-level README.
"""
import argparse
import importlib
import os

import _rig

# Smallest first; parade is the largest, the model performance is measured on.
SAMPLES = ("ghost", "chick", "robot", "turtle", "mouse", "cat", "parade")
HERE = os.path.dirname(os.path.abspath(__file__))


def build_all(folder):
    """Write every sample into `folder`.

    Returns
    -------
    paths : list of str
    """
    paths = []
    for name in SAMPLES:
        module = importlib.import_module(f"make_{name}")
        paths.append(_rig.save(module.build(), folder))
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=HERE, help="folder to write the models into (default: samples/)")
    parser.add_argument("--readme", action="store_true",
                        help="also rewrite the samples table in the top-level README.md (only with the default --out)")
    args = parser.parse_args(argv)
    for path in build_all(args.out):
        print(path)
    if args.readme:
        import _table
        print(_table.update_readme())


if __name__ == "__main__":
    main()
