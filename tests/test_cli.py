"""The command line: solve --json against the equations, validate's exit codes, no tracebacks."""
import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from factory import two_view_doc
from test_solve import random_doc
from toon25d.cli.main import main

TOON25D = [sys.executable, "-m", "toon25d"]


def run_cli(*args):
    return subprocess.run(TOON25D + [str(a) for a in args], capture_output=True, text=True, timeout=120)


def write(tmp_path, doc, name="m.toon.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def reference_view(doc, yaw, pitch, roll):
    """Eq. (1)-(4), (7) written out plainly from the source JSON, independent of toon25d.core."""
    def rot(y, p, r):
        y, p, r = np.radians([y, p, r])
        Ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
        Rx = np.array([[1, 0, 0], [0, np.cos(p), -np.sin(p)], [0, np.sin(p), np.cos(p)]])
        Rz = np.array([[np.cos(r), -np.sin(r), 0], [np.sin(r), np.cos(r), 0], [0, 0, 1]])
        return Rz @ Rx @ Ry

    def centroid(v, t):
        a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
        area = 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
        return (area[:, None] * (a + b + c) / 3).sum(0) / area.sum()

    def shape(part, entry):
        v = np.array(part["mesh"]["vertices"], float)
        if "transform" not in entry:
            return np.array(entry.get("vertices", v), float)
        tr = entry["transform"]
        base = centroid(v, np.array(part["mesh"]["triangles"]))
        s = np.broadcast_to(np.array(tr.get("scale", 1.0), float), (2,))
        a = np.radians(tr.get("rotate", 0.0))
        m = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        return base + np.array(tr.get("translate", [0, 0])) + ((v - base) * s) @ m.T

    Rs = [rot(v["rotation"]["yaw"], v["rotation"]["pitch"], v["rotation"]["roll"]) if "yaw" in v["rotation"]
          else rot(*{"front": (0, 0, 0), "right": (90, 0, 0)}[v["rotation"]["preset"]]) for v in doc["views"]]
    R = rot(yaw, pitch, roll)
    phi = np.array([np.linalg.norm(R - Rj) ** doc.get("alpha", -4.0) for Rj in Rs])
    w = phi / phi.sum()
    out = []
    for part in doc["parts"]:
        t = np.array(part["mesh"]["triangles"])
        v2 = [centroid(shape(part, view["parts"][part["name"]]), t) for view in doc["views"]]
        A = np.vstack([Rj[:2] for Rj in Rs])
        v3 = np.linalg.pinv(A) @ np.concatenate(v2)
        d = [v2[j] - (Rs[j] @ v3)[:2] for j in range(len(Rs))]
        cur = R @ v3 + sum(w[j] * R @ Rs[j].T @ np.r_[d[j], 0] for j in range(len(Rs)))
        def color(c):
            return np.array([int(c[i:i + 2], 16) / 255 for i in (1, 3, 5, 7)]) if isinstance(c, str) else np.array(c)
        colors = [color(view["parts"][part["name"]].get("color", part["color"])) for view in doc["views"]]
        out.append({"anchor": cur[:2], "depth": (R @ v3)[2] + part.get("depth_bias", 0.0), "color": w @ np.array(colors)})
    return w, out


@pytest.mark.parametrize("seed,view", [(20, (33.0, 12.0, 4.0)), (21, (-120.0, -40.0, 10.0)), (22, (170.0, 75.0, -20.0))])
def test_solve_json_agrees_with_the_equations(tmp_path, seed, view):
    doc = random_doc(seed)
    path = write(tmp_path, doc)
    res = run_cli("solve", path, "--view=" + ",".join(map(str, view)), "--json")
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)
    w, parts = reference_view(doc, *view)
    assert got["model"] == doc["name"]
    np.testing.assert_allclose(got["weights"], w, atol=1e-6)  # the bar for unseen models
    for g, ref in zip(got["parts"], parts):
        np.testing.assert_allclose(g["anchor"], ref["anchor"], atol=1e-6)
        assert g["depth"] == pytest.approx(ref["depth"], abs=1e-6)
        np.testing.assert_allclose(g["color"], ref["color"], atol=1e-6)


def test_solve_json_key_view_shapes_are_exact(tmp_path):
    doc = random_doc(23)
    path = write(tmp_path, doc)
    v = doc["views"][2]["rotation"]
    got = json.loads(run_cli("solve", path, f"--view={v['yaw']},{v['pitch']},{v['roll']}", "--json").stdout)
    from toon25d.core import parse_model
    model = parse_model(doc)
    for i, part in enumerate(got["parts"]):
        # 1e-9: the key shape through the ARAP solve and JSON's 17 digits.
        np.testing.assert_allclose(part["vertices"], model.key_views[2].shapes[i], atol=1e-9)


def test_solve_limited_snaps_the_view(tmp_path):
    path = write(tmp_path, two_view_doc())
    got = json.loads(run_cli("solve", path, "--view", "33,12,4", "--limited", "--json").stdout)
    assert got["view"] == pytest.approx({"yaw": 30.0, "pitch": 10.0, "roll": 0.0})


def test_validate_exit_codes_and_one_line_per_problem(tmp_path):
    good = write(tmp_path, two_view_doc(), "good.toon.json")
    doc = two_view_doc()
    doc["alpha"] = 3
    doc["views"][1]["rotation"] = {"preset": "sideways"}
    bad = write(tmp_path, doc, "bad.toon.json")
    assert run_cli("validate", good).returncode == 0
    res = run_cli("validate", good, bad)
    assert res.returncode == 1
    lines = res.stdout.strip().splitlines()
    assert len(lines) == 2 and all(line.startswith(f"{bad}: ") for line in lines)
    assert "views[right].rotation.preset" in res.stdout and "alpha" in res.stdout


@pytest.mark.parametrize("content", ["", "{", "[1, 2]", '{"format": "toon25d/model"}', "\x00\xff"])
def test_bad_input_never_gives_a_traceback(tmp_path, content):
    path = tmp_path / "x.toon.json"
    path.write_bytes(content.encode("latin-1"))
    for args in (["validate", path], ["solve", path, "--view", "0,0,0"]):
        res = run_cli(*args)
        assert res.returncode == 1
        assert "Traceback" not in res.stderr + res.stdout


def test_bad_arguments_exit_2_without_traceback(tmp_path):
    path = write(tmp_path, two_view_doc())
    # Every command's --view is one type (Y,P,R, or Y,P with roll 0): four angles are not a view.
    res = run_cli("solve", path, "--view", "1,2,3,4")
    assert res.returncode == 2 and "YAW,PITCH,ROLL" in res.stderr and "Traceback" not in res.stderr
    assert run_cli("solve", path, "--view", "1,2").returncode == 0
    res = run_cli("solve", path, "--view", "0,0,0", "--limited", "0")
    assert res.returncode == 1 and "step must be > 0" in res.stderr


def test_main_returns_status_in_process(tmp_path, capsys):
    path = write(tmp_path, two_view_doc())
    assert main(["solve", str(path), "--view", "10,0,0"]) == 0
    assert "weights: front" in capsys.readouterr().out


def test_wheel_installs_under_toon25d_only(tmp_path):
    from conftest import REPO
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(REPO)],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    (wheel,) = tmp_path.glob("toon25d-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "toon25d/core/solve.py" in names and "toon25d/cli/main.py" in names and "toon25d/__init__.py" in names
    assert "toon25d/exporter/__init__.py" in names and "toon25d/runtime/__init__.py" in names
    # Package data: the extension's schema, the shaders and the Godot addon.
    assert "toon25d/exporter/TOON25D_view_grid.schema.json" in names
    assert any(n.startswith("toon25d/runtime/shaders/") and n.endswith(".glsl") for n in names)
    assert "toon25d/runtime/godot/addons/toon25d/plugin.cfg" in names
    top = {n.split("/")[0] for n in names}
    assert top <= {"toon25d", next(n.split("/")[0] for n in names if ".dist-info/" in n)}, top
