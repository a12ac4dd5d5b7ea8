"""The Godot addon's per-frame cost in a real engine (Debian's Godot 3.2 server build).

The engine tests (tests/test_godot_engine.py) run `runtime/godot/tests/engine_check.gd` on every
sample exported with the defaults; the check also times the addon's shared logic per file
(`evaluate` in smooth and limited mode, `apply` to the nodes). This runs that test module with
TOON25D_GODOT_TIMING set, so the engine check writes its timings, and prints them:

    .venv/bin/python benchmarks/bench_godot.py [--json]

Needs what `bash tools/setup.sh --test` installs (godot3-server). GDScript in Godot 3.2's
headless server is an interpreter: these are upper bounds for a Godot 4 game.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "timing.json")
        env = dict(os.environ, TOON25D_GODOT_TIMING=out)
        run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                              os.path.join(REPO, "tests", "test_godot_engine.py"), "-k", "test_angle_and_time_helpers"],
                             cwd=REPO, env=env, capture_output=True, text=True)
        if not os.path.exists(out):
            sys.exit(f"bench_godot: the engine check did not run:\n{run.stdout[-3000:]}{run.stderr[-3000:]}")
        with open(out) as f:
            timing = json.load(f)
    if args.json:
        print(json.dumps(timing, indent=1))
        return
    print("Godot 3.2 GDScript per frame, as engine_check.gd times it:")
    for name, t in sorted(timing.items()):
        print(f"  {name:8s} evaluate smooth {t['evaluate_smooth_us']:7.0f} us, limited {t['evaluate_limited_us']:7.0f} us,"
              f" apply {t['apply_us']:6.0f} us ({t['runs']} runs)")


if __name__ == "__main__":
    main()
