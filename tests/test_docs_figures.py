"""Benchmark figures in README.md and docs/*.md: every figure block well formed, the copies of one
block identical, each written by a benchmark, and the block writer's round trip on a scratch file.

The benchmarks write their figures into marked blocks (``<!-- bench:NAME:begin -->`` ...
``<!-- bench:NAME:end -->``, benchmarks/figure_blocks.py); a figure shown in two places is one
block shown twice, so the copies cannot disagree.
"""
import os
import re
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "benchmarks"))

import figure_blocks as fb  # noqa: E402  (benchmarks/ is not a package: on the path above)


def all_blocks():
    """(file relative to the repository, Block) for every figure block of the doc files."""
    out = []
    for path in fb.doc_files(str(REPO)):
        rel = os.path.relpath(path, REPO)
        out += [(rel, b) for b in fb.find_blocks(Path(path).read_text(encoding="utf-8"), rel)]
    return out


def test_every_block_is_well_formed():
    blocks = all_blocks()  # raises BlockError, naming the file and line, on a malformed one
    assert blocks, "README.md and docs/*.md show no figure block"
    for rel, b in blocks:
        assert b.body.strip(), f"{rel}:{b.line}: block {b.name!r} is empty"


def test_copies_of_a_block_are_identical():
    seen = {}
    for rel, b in all_blocks():
        seen.setdefault(b.name, []).append((rel, b))
    differ = []
    for name, copies in seen.items():
        first_rel, first = copies[0]
        differ += [f"block {name!r}: {rel}:{b.line} differs from {first_rel}:{first.line}"
                   for rel, b in copies[1:] if b.body != first.body]
    assert not differ, "\n".join(differ)


def test_every_block_has_a_benchmark_that_writes_it():
    sources = {p.name: p.read_text(encoding="utf-8") for p in (REPO / "benchmarks").glob("bench_*.py")}
    orphans = []
    for rel, b in all_blocks():
        stem = re.sub(r"\d+$", "", b.name)  # player-msaa4 is written as f"player-msaa{samples}"
        writers = [n for n, text in sources.items() if f'"{stem}' in text or f"'{stem}" in text]
        if not writers or not any("--write-docs" in sources[n] for n in writers):
            orphans.append(f"{rel}:{b.line}: no benchmarks/bench_*.py with --write-docs writes block {b.name!r}")
    assert not orphans, "\n".join(orphans)


DOC = """# A page

Prose before.

<!-- bench:speed:begin -->
| figure | measured |
| --- | --- |
| old | 1 s |
<!-- bench:speed:end -->

Prose between.

<!-- bench:other:begin -->
kept as it is
<!-- bench:other:end -->

<!-- bench:speed:begin -->
| figure | measured |
| --- | --- |
| old | 1 s |
<!-- bench:speed:end -->
Prose after, no newline at the end"""


def test_write_block_round_trip(tmp_path):
    path = tmp_path / "page.md"
    path.write_text(DOC, encoding="utf-8")
    os.chmod(path, 0o640)
    body = fb.table(("figure", "measured"), [("new", fb.figure(0.7134, "s")), ("big", fb.figure(4051.2, "us"))])
    assert fb.write_block(str(path), "speed", body + "\n")
    text = path.read_text(encoding="utf-8")
    blocks = fb.find_blocks(text)
    assert [b.name for b in blocks] == ["speed", "other", "speed"]
    assert blocks[0].body == blocks[2].body == "| figure | measured |\n| --- | --- |\n| new | 0.713 s |\n| big | 4,051 us |"
    assert blocks[1].body == "kept as it is"
    # Outside the blocks nothing moved: putting the old body back gives the file as it was.
    assert fb.replace_block(text, "speed", "| figure | measured |\n| --- | --- |\n| old | 1 s |") == DOC
    assert os.stat(path).st_mode & 0o777 == 0o640
    assert not fb.write_block(str(path), "speed", body)  # unchanged: not written again
    assert [p.name for p in tmp_path.iterdir()] == ["page.md"]  # no temporary file left behind


def test_publish_writes_every_file_that_shows_the_block(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "README.md").write_text(DOC, encoding="utf-8")
    (tmp_path / "docs" / "a.md").write_text("x\n<!-- bench:speed:begin -->\n<!-- bench:speed:end -->\n", encoding="utf-8")
    (tmp_path / "docs" / "b.md").write_text("no blocks here\n", encoding="utf-8")
    assert fb.publish("speed", "| 2 s |", repo=str(tmp_path)) == ["README.md", os.path.join("docs", "a.md")]
    assert (tmp_path / "docs" / "a.md").read_text() == "x\n<!-- bench:speed:begin -->\n| 2 s |\n<!-- bench:speed:end -->\n"
    assert (tmp_path / "docs" / "b.md").read_text() == "no blocks here\n"
    with pytest.raises(fb.BlockError, match="no doc file shows block 'absent'"):
        fb.publish("absent", "x", repo=str(tmp_path))


@pytest.mark.parametrize("text, message", [
    ("<!-- bench:a:begin -->\nx", "block 'a' is never closed"),
    ("x\n<!-- bench:a:end -->", "end of block 'a' without its begin"),
    ("<!-- bench:a:begin -->\n<!-- bench:b:begin -->\n<!-- bench:b:end -->\n<!-- bench:a:end -->",
     "block 'b' begins inside block 'a'"),
    ("<!-- bench:a:begin -->\n<!-- bench:b:end -->", "end of block 'b' without its begin"),
    ("<!--bench:a:begin-->\n<!-- bench:a:end -->", "not a figure marker line"),
    ("  <!-- bench:a:begin -->\n<!-- bench:a:end -->", "not a figure marker line"),
    ("<!-- bench:A:begin -->\n<!-- bench:A:end -->", "bad block name 'A'"),
])
def test_malformed_blocks_are_refused(text, message):
    with pytest.raises(fb.BlockError, match=re.escape(message)):
        fb.find_blocks(text)


def test_a_body_cannot_hold_a_marker():
    with pytest.raises(fb.BlockError, match="holds a figure marker"):
        fb.replace_block(DOC, "speed", "<!-- bench:other:end -->")
    with pytest.raises(fb.BlockError, match="no block 'nowhere'"):
        fb.replace_block(DOC, "nowhere", "x")


def test_player_benchmark_block_names_and_rows():
    import bench_player

    result = {"samples": 0, "size": [512, 512], "fps": 862.4, "fps_median": 801.0, "static_fps": 950.0,
              "static_fps_median": 900.0, "static_fraction": 0.907, "update_us": 8.41, "update_limited_us": 4.9,
              "solve_us": 4051.3, "solver_ratio": 481.7, "load_average": [0.7, 0.6, 0.5], "model": "parade",
              "parts": 27, "triangles": 5728, "renderer": "llvmpipe"}
    name, body = bench_player.figures_block(result)
    assert name == "player"
    assert "| player at 512x512, no multisampling | 862 FPS (median 801) | at least 300 |" in body
    assert "| solving the view per frame instead | 4,051 us: 482x the update | at least 100x |" in body
    assert "load average 0.7" in body
    assert bench_player.figures_block(dict(result, samples=4))[0] == "player-msaa4"
