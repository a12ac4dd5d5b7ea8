"""Draw docs/godot-crowd.png with Godot 4.6 itself (its web build in headless Chromium).

    .venv/bin/python tools/godot_screenshot.py [-o docs/godot-crowd.png]

Exports chick, robot and parade, and runs runtime/godot/tests/screenshot4.gd: the three as
Toon25DCharacters (GPU renderer, use_camera and billboard on) before a perspective camera.
Needs what `bash tools/setup.sh --test` installs.
"""
import argparse
import base64
import json
import os
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "tests"))  # the Godot 4 harness lives with the tests (as in benchmarks/)
import godot4_web as gw  # noqa: E402

SCENE = {
    "size": [720, 360], "eye": [0.4, 0.5, 2.9], "target": [0.0, 0.05, 0.0], "fov": 40.0,
    "characters": [
        {"name": "chick", "position": [-1.05, 0.0, 0.0], "turn": 35.0, "scale": 0.9},
        {"name": "parade", "position": [0.0, 0.0, 0.0], "turn": -25.0, "scale": 1.2},
        {"name": "robot", "position": [1.05, 0.0, 0.0], "turn": 120.0, "scale": 1.0, "time": 0.3},
    ],
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output", default=os.path.join(REPO, "docs", "godot-crowd.png"))
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        extra = {}
        for ch in SCENE["characters"]:
            out = os.path.join(tmp, f"{ch['name']}.glb")
            subprocess.run([sys.executable, "-m", "toon25d", "export", os.path.join(REPO, "samples", f"{ch['name']}.toon.json"),
                            "-o", out], check=True, capture_output=True)
            extra[f"{ch['name']}.glb"] = open(out, "rb").read()
            ch["res"] = f"res://{ch['name']}.glb"
        extra["job.json"] = json.dumps(SCENE).encode()
        script = open(os.path.join(REPO, "runtime", "godot", "tests", "screenshot4.gd")).read()
        run = gw.run_project(gw.project_files("screenshot4.gd", script, extra, size=tuple(SCENE["size"])), timeout=300)
    png = next((p.split(" ", 2)[2] for p in run.prints if p.startswith("TOON25D_PNG ")), None)
    if png is None:
        sys.exit(f"godot_screenshot: the engine drew nothing\n{run.log()}")
    tmp_out = args.output + ".tmp"
    with open(tmp_out, "wb") as f:
        f.write(base64.b64decode(png))
    os.replace(tmp_out, args.output)
    print(f"godot_screenshot: wrote {args.output}")


if __name__ == "__main__":
    main()
