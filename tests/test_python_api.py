"""docs/python-api.md's example runs as written (from a scratch folder, with the repository's samples)."""
import os
import re
import shutil
import subprocess
import sys

from sample_files import REPO

DOC = os.path.join(REPO, "docs", "python-api.md")


def example():
    """The first ```python block of the page."""
    text = open(DOC, encoding="utf-8").read()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "docs/python-api.md has no python example"
    return blocks[0]


def test_the_documented_pipeline_runs(tmp_path):
    code = example()
    assert 20 <= len(code.strip().splitlines()) <= 40  # the page promises about thirty lines
    shutil.copytree(os.path.join(REPO, "samples"), tmp_path / "samples",
                    ignore=shutil.ignore_patterns("drawings", "godot", "*.py"))
    (tmp_path / "example.py").write_text(code)
    done = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    out = done.stdout.splitlines()
    assert re.search(r"chick.glb: \d+ cells", out[0]), out[0]
    assert out[1] == "(2, 2) (2, 9, 2)"  # chick: 2 key views, 9 parts
    assert out[-1].startswith("max error ")
    assert (tmp_path / "chick.glb").stat().st_size > 0
