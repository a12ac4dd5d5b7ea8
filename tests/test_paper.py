"""`toon25d paper`: figures and report from one command, numbers that agree with the solver."""
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from factory import two_view_doc, walk_doc_for_validation
from toon25d import paper
from toon25d.core import euler_to_matrix, model_precompute, read_model
from toon25d.main import main

REPO = Path(__file__).resolve().parent.parent
GHOST = REPO / "samples" / "ghost.toon.json"
LINK = re.compile(r"!\[[^\]]*\]\(([^)]+)\)")
EQ3 = re.compile(r"\*\*Ours, eq\. \(3\), at roll 135: w = \(([-\d.e]+), ([-\d.e]+), ([-\d.e]+)\)\*\*")


def _samples(folder):
    """The ghost and two tiny models: one with a distorted ear, one with two poses."""
    folder.mkdir()
    shutil.copy(GHOST, folder / "ghost.toon.json")
    (folder / "twoview.toon.json").write_text(json.dumps(two_view_doc()))
    walk = walk_doc_for_validation()
    walk["name"] = "walk"
    (folder / "walk.toon.json").write_text(json.dumps(walk))
    return folder


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One quick run of the command, shared by the tests below."""
    root = tmp_path_factory.mktemp("paper")
    samples = _samples(root / "samples")
    out = root / "docs" / "paper"
    out.mkdir(parents=True)
    (out / "fig9-stale.png").write_bytes(b"not a figure of this run")
    (out / "notes.txt").write_text("kept")
    copy = root / "docs" / "paper-reproduction.md"
    rc = main(["paper", str(out), "--samples", str(samples), "--quick", "--no-bench", "--report", str(copy)])
    return {"rc": rc, "out": out, "copy": copy, "samples": samples, "root": root}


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
    assert sorted(p.name for p in run["out"].glob("fig*.png")) == sorted(Path(l).name for l in LINK.findall(report.read_text()))


def test_stale_figures_go_other_files_stay_no_temporaries(run):
    assert not (run["out"] / "fig9-stale.png").exists()
    assert (run["out"] / "notes.txt").read_text() == "kept"
    assert not [p.name for p in run["out"].iterdir() if p.name.startswith(".")]


def test_report_eq3_weights_match_the_solver_and_the_closed_form(run):
    text = run["copy"].read_text()
    match = EQ3.search(text)
    assert match, "eq. (3) weights line missing"
    printed = np.array([float(x) for x in match.groups()])
    solver = model_precompute(read_model(run["samples"] / "ghost.toon.json"))
    w = solver.evaluate(euler_to_matrix(0.0, 0.0, 135.0)).weights[0]
    assert np.abs(printed - w).max() <= 5e-7
    # Written out independently: phi_j = ||Rz(135) - Rz(r_j)||_F^-4.
    rz = lambda a: np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    phi = np.array([np.linalg.norm(rz(np.radians(135)) - rz(np.radians(r))) ** -4.0 for r in (0, 90, 180)])
    assert np.abs(printed - phi / phi.sum()).max() <= 5e-7
    assert f"{printed[0]:.4f}" == "0.0145"  # the paper's first weight, to its four places


def test_report_says_how_the_paper_rounded(run):
    text = run["copy"].read_text()
    assert "(1 - 0.0145) / 2 = 0.49275" in text
    assert "0.4927, not 0.4928" in text


def test_comparison_weights_in_the_report(run):
    text = run["copy"].read_text()
    row = lambda label: next(line for line in text.splitlines() if line.startswith(f"| {label} |"))
    assert "(1.000000, 0.000000, 0.000000)" in row("Rivers et al.")
    assert "(1.000000, 0.000000, 0.000000)" in row("Rademacher")
    assert "(0.333333, 0.333333, 0.333333)" in row("Koyama et al.")


def test_table_1_rows_and_the_machine(run):
    text = run["copy"].read_text()
    for name, parts, keys, poses in (("ghost", 6, "3", 1), ("twoview", 2, "2", 1), ("walk", 2, "2 + 2", 2)):
        line = next(l for l in text.splitlines() if l.startswith(f"| `{name}` | {parts} | {keys} | {poses} |"))
        assert line.rstrip().endswith("| n/a (skipped: --no-bench) | n/a (skipped: --no-bench) |")
    cpu = paper.machine()["cpu"]
    assert f"**{cpu}, " in text


def test_missing_components_say_so(tmp_path, monkeypatch):
    samples = tmp_path / "s"
    samples.mkdir()
    (samples / "twoview.toon.json").write_text(json.dumps(two_view_doc()))
    monkeypatch.setattr(paper, "_exporter", lambda: None)
    s, _ = paper.load_samples(samples)
    section = paper.table_section(s, [], paper.PaperSettings.make(True), tmp_path, bench=True)
    row = section.numbers["rows"][0]
    assert row["bake_s"] == row["glb_bytes"] == row["fps"] == row["update_us"] == paper.MISSING
    assert "| n/a (component missing) | n/a (component missing) |" in section.markdown


def test_exporter_numbers_when_it_is_there(tmp_path):
    if paper._exporter() is None:
        pytest.skip("exporter not installed")
    samples = tmp_path / "s"
    samples.mkdir()
    (samples / "twoview.toon.json").write_text(json.dumps(two_view_doc()))
    s, _ = paper.load_samples(samples)
    row = paper.table_section(s, [], paper.PaperSettings.make(True), tmp_path, bench=False).numbers["rows"][0]
    assert isinstance(row["bake_s"], float) and row["bake_s"] > 0
    assert isinstance(row["glb_bytes"], int) and row["glb_bytes"] > 1000


def test_figures_are_deterministic(tmp_path):
    s, _ = paper.load_samples(_samples(tmp_path / "s"))
    ghost = paper.pick_ghost(s)
    settings = paper.PaperSettings.make(True)
    data = []
    for name in ("a", "b"):
        out = tmp_path / name
        out.mkdir()
        written = []
        section = paper.weights_section(ghost, settings, out, written)
        data.append((out / written[0]).read_bytes())
        assert section.numbers["methods"]["frobenius"]["distinct_rows"] > 1
        assert max(section.numbers["methods"]["frobenius"]["key_error_pct"]) < 1e-6
        assert min(section.numbers["methods"]["koyama"]["key_error_pct"]) > 1.0
    assert data[0] == data[1]


def test_anchor_errors_ours_exact_3d_not(tmp_path):
    s, _ = paper.load_samples(_samples(tmp_path / "s"))
    sample = paper.pick_anchor_sample(s)
    assert sample.name == "twoview"  # the one with an ear
    section = paper.anchor_key_views_section(sample, paper.PaperSettings.make(True), tmp_path, [])
    assert section.numbers["marked"] == ["ear"]
    assert section.numbers["worst_ours_pct"] < 1e-9
    assert section.numbers["worst_marked_3d_pct"] > 1.0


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


def test_bench_numbers_go_into_the_table(tmp_path, monkeypatch):
    if paper._exporter() is None:
        pytest.skip("exporter not installed")
    samples = tmp_path / "s"
    samples.mkdir()
    (samples / "twoview.toon.json").write_text(json.dumps(two_view_doc()))
    fake = {"fps": 1234.4, "fps_median": 1100.2, "update_us": 7.25, "size": [512, 512], "renderer": "FakeGL",
            "load_average": [0.5, 0.5, 0.5]}
    monkeypatch.setattr(paper, "_bench_available", lambda: True)
    monkeypatch.setattr(paper, "_bench", lambda glb, quick: dict(fake, file=str(glb)))
    s, _ = paper.load_samples(samples)
    section = paper.table_section(s, [], paper.PaperSettings.make(True), tmp_path, bench=True)
    line = next(l for l in section.markdown.splitlines() if l.startswith("| `twoview` |"))
    assert line.endswith("| 1234 / 1100 | 7.2 us |")
    assert "512x512 on FakeGL" in section.markdown


def test_the_real_bench_runs_on_an_exported_file(tmp_path):
    if paper._exporter() is None or not paper._bench_available():
        pytest.skip("exporter or player benchmark not installed")
    s, _ = paper.load_samples(_samples(tmp_path / "s"))
    glb = tmp_path / "twoview.glb"
    paper._exporter()(next(x for x in s if x.name == "twoview").model, glb, 45.0)
    data = paper._bench(glb, quick=True)
    assert isinstance(data, dict), data
    assert data["fps"] > 0
