"""`toon25d paper`: figures and report from one command; each section's numbers checked against the solver."""
import json
import re
import shutil
import subprocess
import sys
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from factory import two_view_doc, walk_doc_for_validation
from toon25d.core import euler_to_matrix, model_precompute, read_model
from toon25d.cli.main import main
from toon25d.reports import (anchors_key_views, anchors_oblique, departures, paper, shapes, table1, weight_fields,
                             weights)
from toon25d.reports.samples import load_samples, pick_ghost
from toon25d.reports.settings import PaperSettings
from toon25d.reports.text import fmt_w

REPO = Path(__file__).resolve().parent.parent
GHOST = REPO / "samples" / "ghost.toon.json"
LINK = re.compile(r"!\[[^\]]*\]\(([^)]+)\)")
QUICK = PaperSettings.make(True)


def _samples(folder):
    """The ghost and two tiny models: one with a distorted ear, one with two poses."""
    folder.mkdir()
    shutil.copy(GHOST, folder / "ghost.toon.json")
    (folder / "twoview.toon.json").write_text(json.dumps(two_view_doc()))
    walk = walk_doc_for_validation()
    walk["name"] = "walk"
    (folder / "walk.toon.json").write_text(json.dumps(walk))
    return folder


def _twoview(tmp_path):
    samples = tmp_path / "s"
    samples.mkdir()
    (samples / "twoview.toon.json").write_text(json.dumps(two_view_doc()))
    return load_samples(samples)[0]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One quick run of the command, shared by the tests below; `numbers` holds each section's numbers by title."""
    root = tmp_path_factory.mktemp("paper")
    samples = _samples(root / "samples")
    out = root / "docs" / "paper"
    out.mkdir(parents=True)
    (out / "fig9-stale.png").write_bytes(b"not a figure of this run")
    (out / "notes.txt").write_text("kept")
    copy = root / "docs" / "paper-reproduction.md"
    result = {}
    real = paper.write_paper_reproduction

    def keep_result(*args, **kwargs):
        result.update(real(*args, **kwargs))
        return result

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(paper, "write_paper_reproduction", keep_result)
        rc = main(["paper", str(out), "--samples", str(samples), "--quick", "--no-bench", "--report", str(copy)])
    return {"rc": rc, "out": out, "copy": copy, "samples": samples, "root": root, "result": result,
            "numbers": {s.title: s.numbers for s in result.get("sections", [])}}


# -- the report and its figures ----------------------------------------------------

def test_command_writes_every_figure_and_both_reports(run):
    assert run["rc"] == 0
    report = run["out"] / "paper-reproduction.md"
    for path in (report, run["copy"]):
        text = path.read_text()
        links = LINK.findall(text)
        # Weights, anchors (key views, oblique, paths), shapes, weight fields, roll compensation.
        assert len(links) == 7, links
        for link in links:
            png = (path.parent / link).resolve()
            assert png.parent == run["out"].resolve(), link
            with Image.open(png) as im:
                assert im.format == "PNG" and im.width > 300 and im.height > 200
    # Each figure is named in the report; the command line heads it.
    assert "toon25d paper" in report.read_text().split("\n\n")[2]
    figures = sorted(p.name for p in run["out"].glob("fig*.png"))
    assert figures == sorted(Path(link).name for link in LINK.findall(report.read_text()))
    assert figures == sorted(run["result"]["figures"])
    assert list(run["numbers"]) == [weights.TITLE, anchors_key_views.TITLE, anchors_oblique.TITLE, shapes.TITLE,
                                    weight_fields.TITLE, table1.TITLE, departures.TITLE]


def test_stale_figures_go_other_files_stay_no_temporaries(run):
    assert not (run["out"] / "fig9-stale.png").exists()
    assert (run["out"] / "notes.txt").read_text() == "kept"
    assert not [p.name for p in run["out"].iterdir() if p.name.startswith(".")]


def test_figures_are_deterministic(run, tmp_path):
    s, _ = load_samples(run["samples"])
    n = weights.numbers(pick_ghost(s), QUICK)
    data = []
    for name in ("a", "b"):
        out = tmp_path / name
        out.mkdir()
        data.append((out / weights.figure(n, QUICK, out)).read_bytes())
    assert data[0] == data[1]
    assert data[0] == (run["out"] / weights.FIGURE).read_bytes()  # the figure the command wrote


# -- 1. weights --------------------------------------------------------------------

def test_eq3_weights_match_the_solver_and_the_closed_form(run):
    n = run["numbers"][weights.TITLE]
    solver = model_precompute(read_model(run["samples"] / "ghost.toon.json"))
    w = solver.evaluate(euler_to_matrix(0.0, 0.0, 135.0)).weights[0]
    assert np.abs(n.ours - w).max() <= 1e-12
    # Written out independently: phi_j = ||Rz(135) - Rz(r_j)||_F^-4.

    def rz(a):
        return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])

    phi = np.array([np.linalg.norm(rz(np.radians(135)) - rz(np.radians(r))) ** -4.0 for r in (0, 90, 180)])
    assert np.abs(n.ours - phi / phi.sum()).max() <= 1e-12
    assert np.abs(n.closed_form - phi / phi.sum()).max() <= 1e-12
    # What the report prints is these numbers.
    assert f"**Ours, eq. (3), at roll 135: w = {fmt_w(n.ours)}**" in run["copy"].read_text()


def test_the_paper_rounded_its_first_weight_before_the_others(run):
    n = run["numbers"][weights.TITLE]
    assert n.ours_rounded == (Decimal("0.0145"), Decimal("0.4927"), Decimal("0.4927"))  # the paper's first weight
    assert n.paper_rest == Decimal("0.49275")  # (1 - 0.0145) / 2, which rounds half up to the paper's 0.4928
    text = weights.prose(n)
    assert "(1 - 0.0145) / 2 = 0.49275" in text and "0.4927, not 0.4928" in text


def test_comparison_weights(run):
    m = run["numbers"][weights.TITLE].methods
    for option in ("rivers", "rademacher"):  # all the weight to the first of the coincident key views
        assert np.abs(m[option].weights - [1.0, 0.0, 0.0]).max() < 5e-7, option
        assert m[option].distinct_rows == 1
    assert np.abs(m["koyama"].weights - 1 / 3).max() < 5e-7 and m["koyama"].distinct_rows == 1
    assert min(m["koyama"].key_error_pct) > 1.0  # reproduces none of the key views
    assert m["frobenius"].distinct_rows > 1
    assert max(m["frobenius"].key_error_pct) < 1e-6


# -- 2. anchors --------------------------------------------------------------------

def test_anchor_errors_ours_exact_3d_not(run):
    n = run["numbers"][anchors_key_views.TITLE]
    assert n.sample.name == "twoview"  # the one with an ear
    assert n.marked_names == ["ear"]
    assert n.worst_ours_pct < 1e-9
    assert n.worst_marked_3d_pct > 1.0


def test_oblique_anchor_distances(run):
    n = run["numbers"][anchors_oblique.TITLE]
    assert list(n.distances) == ["2d_rivers", "2d", "3d", "ours"]
    assert n.distances["ours"].from_ours_max == 0.0
    assert min(n.distances[k].from_ours_max for k in ("2d_rivers", "2d", "3d")) > 1.0
    assert n.undistorted_names == ["head"]
    assert n.distances["ours"].from_3d_max < 1e-9  # an undistorted part sits at its 3D point


# -- 3. shapes, 4. weight fields ---------------------------------------------------

def test_shape_statistics(run):
    n = run["numbers"][shapes.TITLE]
    assert sorted(n.stats) == ["ghost", "twoview", "walk"]
    for name, st in n.stats.items():
        assert st.arap.flipped == 0 and st.linear.flipped == 0, name
        assert 0 < st.arap.min <= st.arap.mean and 0 < st.linear.min <= st.linear.mean
        assert st.keys_min <= st.keys_max
    # No sample shrinks a triangle beyond its key drawings: the figure shows the one that shrinks most.
    assert n.figure_samples == ["twoview"]
    assert n.stats["twoview"].linear.min == min(st.linear.min for st in n.stats.values())


def test_weight_field_shares(run):
    n = run["numbers"][weight_fields.TITLE]
    assert n.sample.name == "twoview"
    assert sum(n.share) == pytest.approx(1.0) and sum(n.share_rivers) == pytest.approx(1.0)
    assert 1 / len(n.share) <= n.min_top <= 1.0
    assert np.allclose(n.weights.sum(axis=-1), 1.0)


# -- 5. Table 1 --------------------------------------------------------------------

def test_table_1_rows_and_the_machine(run):
    n = run["numbers"][table1.TITLE]
    rows = {r["name"]: r for r in n.rows}
    for name, parts, keys, poses in (("ghost", 6, "3", 1), ("twoview", 2, "2", 1), ("walk", 2, "2 + 2", 2)):
        r = rows[name]
        assert (r["parts"], r["keys"], r["poses"]) == (parts, keys, poses)
        assert r["fps"] == r["fps_median"] == r["update_us"] == table1.NO_BENCH
        assert isinstance(r["bake_s"], float) and r["bake_s"] > 0
        assert isinstance(r["glb_bytes"], int) and r["glb_bytes"] > 1000
        assert isinstance(r["cells"], int) and r["cells"] > 0 and isinstance(r["correctives"], int)
        assert isinstance(r["error_pct"], float) and r["error_pct"] < 1.0  # the exporter's tolerance is 0.1 %
    text = run["copy"].read_text()
    line = next(table_line for table_line in text.splitlines() if table_line.startswith("| `walk` | 2 | 2 + 2 | 2 |"))
    assert line.endswith("| n/a (skipped: --no-bench) | n/a (skipped: --no-bench) |")
    assert n.machine["cpu"] == table1.machine()["cpu"]
    assert f"**{n.machine['cpu']}, " in text


def test_an_export_failure_is_said_in_its_row(tmp_path, monkeypatch):
    def broken(model, path, step):
        raise RuntimeError("no")

    monkeypatch.setattr(table1, "export", broken)
    n = table1.numbers(_twoview(tmp_path), [], QUICK, tmp_path, bench=True)
    row = n.rows[0]
    assert row["bake_s"] == row["glb_bytes"] == row["fps"] == row["update_us"] == "n/a (export failed: RuntimeError)"
    assert "| n/a (export failed: RuntimeError) | n/a (export failed: RuntimeError) |" in table1.prose(n)
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".paper-bake.")]


def test_bench_numbers_go_into_the_table(tmp_path, monkeypatch):
    fake = {"fps": 1234.4, "fps_median": 1100.2, "update_us": 7.25, "size": [512, 512], "renderer": "FakeGL",
            "load_average": [0.5, 0.5, 0.5]}
    monkeypatch.setattr(table1, "_bench", lambda glb, quick: dict(fake, file=str(glb)))
    n = table1.numbers(_twoview(tmp_path), [], QUICK, tmp_path, bench=True)
    row = n.rows[0]
    assert (row["fps"], row["fps_median"], row["update_us"]) == (1234.4, 1100.2, 7.25)
    assert row["bench"]["renderer"] == "FakeGL"
    text = table1.prose(n)
    line = next(table_line for table_line in text.splitlines() if table_line.startswith("| `twoview` |"))
    assert line.endswith("| 1234 / 1100 | 7.2 us |")
    assert "512x512 on FakeGL" in text


def test_the_real_bench_runs_on_an_exported_file(tmp_path):
    s, _ = load_samples(_samples(tmp_path / "s"))
    glb = tmp_path / "twoview.glb"
    table1.export(next(x for x in s if x.name == "twoview").model, glb, 45.0)
    data = table1._bench(glb, quick=True)
    assert isinstance(data, dict), data
    assert data["fps"] > 0


# -- 6. departures -----------------------------------------------------------------

def test_departure_numbers(run):
    n = run["numbers"][departures.TITLE]
    assert n.worst_key_error_pct < 1e-6  # every key drawing comes back at its key view
    assert n.multi_piece_parts == []
    assert [r["name"] for r in n.correctives] == ["ghost", "twoview", "walk"]
    # Roll compensation: the drawings as drawn flip triangles when blended; compensated, nothing flips.
    rc = n.roll_compensation.stats
    assert rc["raw linear"]["flipped"] > 0 and rc["raw linear"]["min"] < 0
    assert rc["linear"]["flipped"] == rc["ARAP"]["flipped"] == 0 and rc["ARAP"]["min"] > 0
    assert [r.name for r in n.poles.rows] == ["ghost", "twoview", "walk"]
    assert n.poles.apart < 2.0 and max(r.weight for r in n.poles.rows) < 0.05
    assert [name for name, _ in n.inplane.per_sample] == ["twoview", "walk"]  # the ghost has rolled key views


# -- errors ------------------------------------------------------------------------

def test_user_errors(tmp_path, capsys):
    assert main(["paper", str(tmp_path / "out"), "--samples", str(tmp_path / "nowhere")]) == 1
    assert "no samples folder" in capsys.readouterr().err
    samples = _samples(tmp_path / "s")
    (tmp_path / "file").write_text("x")
    assert main(["paper", str(tmp_path / "file"), "--samples", str(samples)]) == 1
    assert "is not a folder" in capsys.readouterr().err
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["paper", str(tmp_path / "out"), "--samples", str(empty)]) == 1
    assert "no *.toon.json" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_missing_matplotlib_is_a_user_error(tmp_path):
    samples = _samples(tmp_path / "s")
    code = ("import sys; sys.modules['matplotlib'] = None; from toon25d.cli.main import main; "
            f"sys.exit(main(['paper', {str(tmp_path / 'out')!r}, '--samples', {str(samples)!r}]))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 1, res.stderr
    assert "toon25d paper: the figures need matplotlib: pip install 'toon25d[paper]'" in res.stderr
    assert "Traceback" not in res.stderr
