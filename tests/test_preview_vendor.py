"""The preview page's files: three.js vendored from its pinned npm package, and shipped in the wheel."""
import json
import os
import re
import subprocess
import sys
import zipfile

import pytest

from conftest import REPO
from toon25d.runtime.preview_page import MODULES

pytestmark = pytest.mark.needs_node

WEB = REPO / "runtime" / "web"
VENDOR = WEB / "vendor"
TOOLS = REPO / "tools" / "web"
NODE_THREE = TOOLS / "node_modules" / "three"


def pinned():
    return json.loads((TOOLS / "package.json").read_text())["dependencies"]


def test_versions_are_pinned_exactly_and_locked():
    deps = pinned()
    assert set(deps) == {"three", "puppeteer-core"}
    for name, version in deps.items():
        assert re.fullmatch(r"\d+\.\d+\.\d+", version), f"{name} {version!r}: pin an exact version, not a range"
    lock = json.loads((TOOLS / "package-lock.json").read_text())
    for name, version in deps.items():
        assert lock["packages"][f"node_modules/{name}"]["version"] == version
        assert lock["packages"][f"node_modules/{name}"]["integrity"].startswith("sha512-")
    # No browser download: puppeteer-core, never the puppeteer package that fetches its own Chromium.
    assert "node_modules/puppeteer" not in lock["packages"]


def test_the_vendored_three_is_the_pinned_release():
    code = (VENDOR / "three.module.min.js").read_bytes()
    revision = re.search(rb'const t="(\d+)"', code[:2000]).group(1).decode()
    assert pinned()["three"] == f"0.{revision}.0"
    assert b"SPDX-License-Identifier: MIT" in code[:300]
    assert (VENDOR / "three.LICENSE").read_text().startswith("The MIT License")
    assert pinned()["three"] in (VENDOR / "README.md").read_text()


def test_the_committed_copy_is_the_npm_packages_file():
    if not NODE_THREE.is_dir():
        pytest.fail("tools/web/node_modules is not installed: run bash tools/setup.sh --test (npm ci --prefix tools/web)")
    installed = json.loads((NODE_THREE / "package.json").read_text())["version"]
    assert installed == pinned()["three"], "node_modules is stale: npm ci --prefix tools/web"
    assert (VENDOR / "three.module.min.js").read_bytes() == (NODE_THREE / "build" / "three.module.min.js").read_bytes()
    assert (VENDOR / "three.LICENSE").read_bytes() == (NODE_THREE / "LICENSE").read_bytes()


def test_the_page_files_are_committed():
    """A wheel from a clean checkout must have them: they are tracked by git, not made at install."""
    tracked = subprocess.run(["git", "ls-files", "runtime/web"], cwd=REPO, capture_output=True, text=True,
                             check=True).stdout.split()
    for _, path in MODULES:
        assert f"runtime/web/{path}" in tracked
    assert {"runtime/web/page.html", "runtime/web/vendor/three.LICENSE"} <= set(tracked)


def test_every_module_import_is_in_the_import_map():
    names = {n for n, _ in MODULES}
    files = sorted(p.name for p in WEB.glob("*.js"))
    assert files == sorted(p for n, p in MODULES if "/" not in p), "a module of runtime/web is not in the page"
    for path in files:
        text = (WEB / path).read_text()
        for spec in re.findall(r'^\s*import\s[^;]*?from\s+"([^"]+)"', text, re.M) + re.findall(r'import\("([^"]+)"\)', text):
            assert spec in names, f"{path} imports {spec!r}, which the page's import map does not have"


def test_the_wheel_ships_the_page(tmp_path):
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(REPO)],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    (wheel,) = tmp_path.glob("toon25d-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    want = {f"toon25d/runtime/web/{p}" for _, p in MODULES} | {"toon25d/runtime/web/page.html",
                                                               "toon25d/runtime/web/vendor/three.LICENSE"}
    assert want <= names, sorted(want - names)
    assert {"toon25d/runtime/preview_page.py", "toon25d/preview_server.py", "toon25d/cli/cmd_preview.py"} <= names
    # Nothing of the npm tooling goes into the wheel.
    assert not [n for n in names if "node_modules" in n or n.endswith("package-lock.json")]
    assert os.path.getsize(wheel) < 20e6
