"""`toon25d bench`: it runs and reports every figure (the goals themselves are measured by
benchmarks/bench_player.py on the project machine, not by timed tests)."""
import json
import subprocess
import sys

from sample_files import sample_glb, sample_path


def test_bench_json_reports_every_figure():
    done = subprocess.run([sys.executable, "-m", "toon25d", "bench", sample_glb("chick"), "--model",
                           sample_path("chick"), "--json", "--bursts", "2", "--frames", "5", "--size", "128x128"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    r = json.loads(done.stdout)
    for key in ("fps", "static_fps", "static_fraction", "update_us", "update_limited_us", "solve_us", "solver_ratio"):
        assert r[key] > 0, key
    assert r["parts"] == 9 and r["size"] == [128, 128] and r["renderer"]
    assert set(r["met"]) == {"fps", "static_fraction", "update_us", "solver_ratio"}
    # How much cheaper than solving is the benchmarks' figure (bench_player.py), not a timed test's.
    assert r["solver_ratio"] == r["solve_us"] / r["update_us"]


def test_bench_table_without_a_model():
    done = subprocess.run([sys.executable, "-m", "toon25d", "bench", sample_glb("chick"), "--bursts", "1",
                           "--frames", "3", "--size", "64x64"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    # The table's rows, by their label (the text before the first run of spaces).
    rows = {line.split("  ")[0]: line.split("  ", 1)[1].strip() for line in done.stdout.splitlines() if "  " in line}
    assert "player FPS" in rows and rows["solver per frame"].startswith("n/a"), done.stdout
