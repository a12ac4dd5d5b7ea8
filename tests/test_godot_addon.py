"""The Godot addon's files, the sample project and `toon25d godot-addon`.

Godot 4 cannot be installed here, so the Godot 4 scripts are checked with gdtoolkit
(gdparse: Godot 4 grammar; gdlint: its default style rules). The engine-neutral
scripts must also parse in Godot 3 (godot3-server --check-only) and avoid what the
two engines name differently; their behaviour is tested in the engine by
test_godot_engine.py.
"""
import configparser
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from toon25d.cli.cmd_godot_addon import PLUGIN_CFG, addon_files, enable_plugin
from toon25d.cli.errors import UserError

REPO = Path(__file__).resolve().parent.parent
ADDON = REPO / "runtime" / "godot" / "addons" / "toon25d"
SAMPLE = REPO / "samples" / "godot"
DOC = REPO / "docs" / "godot.md"
PORTABLE = ["view_table.gd", "gltf_tables.gd", "view_apply.gd"]
BIN = Path(sys.executable).parent
GODOT3 = shutil.which("godot3-server")
TOON25D = [sys.executable, "-m", "toon25d"]


def gd_tool(name):
    path = BIN / name
    assert path.exists(), f"{name} missing: gdtoolkit is a test dependency (pip install -e '.[test]')"
    return str(path)


def addon_scripts():
    return sorted(ADDON.glob("*.gd"))


def code_only(text):
    """GDScript without comments and string literals (for the name checks)."""
    text = re.sub(r'"(?:[^"\\\n]|\\.)*"', '""', text)
    return re.sub(r"#.*", "", text)


# --- the scripts ---------------------------------------------------------------------
@pytest.mark.parametrize("script", addon_scripts() + sorted(SAMPLE.glob("*.gd")), ids=lambda p: p.name)
def test_godot4_scripts_parse_and_lint(script):
    for tool in ("gdparse", "gdlint"):
        p = subprocess.run([gd_tool(tool), str(script)], capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, f"{tool} {script.name}:\n{p.stdout}{p.stderr}"


# What the engine-neutral scripts must not contain, and why.
NOT_PORTABLE = {
    r"^\s*extends\b": "an extends line (the shared files must be plain scripts)",
    r"^\s*@": "a Godot 4 annotation",
    r"^\s*(tool|export|onready)\b": "a Godot 3 keyword",
    r"\bclass_name\b": "a global class name",
    r"\b(clamp|min|max)\s*\(": "clamp/min/max (Godot 3 returns 32-bit floats; use clamp_double)",
    r"\b(deg2rad|rad2deg|deg_to_rad|rad_to_deg|stepify|snapped|clampf|clampi|lerpf)\b": "a renamed built-in",
    r"\.(empty|is_empty|instance|instantiate|subarray|slice)\s*\(": "a renamed method",
    r"\b(Pool\w*Array|Packed\w*Array|Transform3D|Transform|Quat|Quaternion|Spatial|Node3D|File|FileAccess|JSON)\b":
        "a class named differently (or missing) in one of the engines",
    r"\b(yield|await|funcref|Callable|super|setget)\b": "flow or callables that differ",
    r"\bArray\[": "a typed array (Godot 4 only)",
    r"\bfunc\s*\(": "a lambda (Godot 4 only)",
}


@pytest.mark.parametrize("name", PORTABLE)
def test_shared_scripts_avoid_engine_differences(name):
    code = code_only((ADDON / name).read_text())
    for pattern, why in NOT_PORTABLE.items():
        m = re.search(pattern, code, flags=re.M)
        assert m is None, f"{name}: {why}: {m.group(0)!r}"


def test_the_checks_catch_engine_specific_code():
    """The name checks above are not vacuous: each sample line is caught."""
    bad = ["extends Node3D", "@tool", "var x = clamp(a, 0.0, 1.0)", "var r = deg_to_rad(a)", "if d.is_empty():",
           "var b = PoolByteArray()", "var f = FileAccess.open(p, 1)", "var a: Array[float] = []"]
    for line in bad:
        assert any(re.search(p, code_only(line), flags=re.M) for p in NOT_PORTABLE), line


@pytest.mark.parametrize("name", PORTABLE + ["<broken>"])
@pytest.mark.needs_godot
def test_shared_scripts_parse_in_godot3(name, tmp_path):
    if GODOT3 is None:
        pytest.fail("Godot 3 server is not installed (godot3-server): run bash tools/setup.sh --test")
    (tmp_path / "project.godot").write_text("config_version=4\n")
    if name == "<broken>":  # the check itself can fail
        (tmp_path / "s.gd").write_text("static func f(:\n\treturn 1\n")
    else:
        shutil.copy(ADDON / name, tmp_path / "s.gd")
    p = subprocess.run([GODOT3, "--path", str(tmp_path), "--check-only", "-s", "res://s.gd"],
                       capture_output=True, text=True, timeout=60)
    if name == "<broken>":
        assert p.returncode != 0 and "Parse Error" in p.stdout + p.stderr
    else:
        assert p.returncode == 0 and "SCRIPT ERROR" not in p.stdout + p.stderr, p.stdout + p.stderr


def test_plugin_cfg():
    cfg = configparser.ConfigParser()
    cfg.read(ADDON / "plugin.cfg")
    plugin = {k: v.strip('"') for k, v in cfg["plugin"].items()}
    assert plugin["name"] == "toon25d"
    for key in ("description", "author", "version", "script"):
        assert plugin.get(key), key
    script = ADDON / plugin["script"]
    assert script.exists()
    assert re.search(r"^extends EditorPlugin$", script.read_text(), flags=re.M)
    assert re.search(r"^@tool$", script.read_text(), flags=re.M)


NODE = ADDON / "toon25d_character.gd"


def node_api():
    text = NODE.read_text()
    props = re.findall(r"^@export\S*(?:\([^)]*\))?\s+var\s+(\w+)", text, flags=re.M)
    signals = re.findall(r"^signal\s+(\w+)", text, flags=re.M)
    methods = [m for m in re.findall(r"^func\s+(\w+)", text, flags=re.M) if not m.startswith("_")]
    return props, signals, methods


def test_node_api_is_documented():
    props, signals, methods = node_api()
    assert {"mode", "update_mode", "yaw", "pitch", "roll", "pose_time"} <= set(props)
    assert {"view_computed", "view_applied"} <= set(signals)
    assert "advance" in methods
    doc = DOC.read_text()
    missing = [n for n in props + signals + methods if f"`{n}" not in doc]
    assert not missing, f"docs/godot.md does not describe: {missing}"
    text = NODE.read_text()
    assert re.search(r"^class_name Toon25DCharacter$", text, flags=re.M)
    assert re.search(r"^extends Node3D$", text, flags=re.M)


# --- the sample project --------------------------------------------------------------
def test_sample_project_references():
    project = (SAMPLE / "project.godot").read_text()
    assert "config_version=5" in project  # Godot 4
    assert f'"{PLUGIN_CFG}"' in project
    main = re.search(r'run/main_scene="res://([^"]+)"', project).group(1)
    scene = (SAMPLE / main).read_text()
    samples = {p.name[:-len(".toon.json")] for p in (REPO / "samples").glob("*.toon.json")}
    paths = re.findall(r'\[ext_resource [^\]]*path="res://([^"]+)"', scene)
    assert paths
    for path in paths:
        if path.startswith("addons/toon25d/"):
            assert (ADDON / path[len("addons/toon25d/"):]).exists(), path
        elif path.startswith("characters/"):
            assert path.endswith(".glb") and Path(path).stem in samples, path  # exported per README
        else:
            assert (SAMPLE / path).exists(), path
    assert (SAMPLE / "README.md").exists()
    readme = (SAMPLE / "README.md").read_text()
    assert "toon25d godot-addon" in readme and "toon25d export" in readme


# --- toon25d godot-addon -------------------------------------------------------------
def run_cli(*args):
    return subprocess.run(TOON25D + ["godot-addon", *map(str, args)], capture_output=True, text=True, timeout=120)


@pytest.fixture
def project(tmp_path):
    root = tmp_path / "game"
    root.mkdir()
    (root / "project.godot").write_text('config_version=5\n\n[application]\n\nconfig/name="game"\n')
    return root


def test_install_copies_the_addon(project):
    p = run_cli(project)
    assert p.returncode == 0, p.stderr
    dest = project / "addons" / "toon25d"
    source = {f.name: f.read_bytes() for f in ADDON.iterdir() if f.is_file()}
    assert {f.name: f.read_bytes() for f in dest.iterdir()} == source
    assert addon_files() == source
    assert "plugin.gd" in source and "view_table.gd" in source
    p = run_cli(project)  # again: nothing to do
    assert p.returncode == 0 and f"0 added, 0 replaced, {len(source)} unchanged" in p.stdout


def test_install_does_not_clobber_without_force(project):
    assert run_cli(project).returncode == 0
    dest = project / "addons" / "toon25d"
    (dest / "plugin.gd").write_text("# my edit\n")
    (dest / "my_notes.txt").write_text("mine")
    p = run_cli(project)
    assert p.returncode == 1
    assert "plugin.gd" in p.stderr and "--force" in p.stderr and "Traceback" not in p.stderr
    assert (dest / "plugin.gd").read_text() == "# my edit\n"
    p = run_cli(project, "--force")
    assert p.returncode == 0 and "1 replaced" in p.stdout
    assert (dest / "plugin.gd").read_bytes() == (ADDON / "plugin.gd").read_bytes()
    assert (dest / "my_notes.txt").read_text() == "mine"  # files of the user's own are left alone


def test_install_errors(tmp_path):
    p = run_cli(tmp_path / "missing")
    assert p.returncode == 1 and "no such directory" in p.stderr and "Traceback" not in p.stderr
    p = run_cli(tmp_path)
    assert p.returncode == 1 and "no project.godot" in p.stderr
    f = tmp_path / "file"
    f.write_text("x")
    p = run_cli(f)
    assert p.returncode == 1 and "not a directory" in p.stderr
    assert not (tmp_path / "addons").exists()


def test_install_enable(project):
    config = project / "project.godot"
    p = run_cli(project, "--enable")
    assert p.returncode == 0, p.stderr
    text = config.read_text()
    assert text.startswith('config_version=5\n\n[application]\n\nconfig/name="game"\n')
    assert f'[editor_plugins]\n\nenabled=PackedStringArray("{PLUGIN_CFG}")' in text
    p = run_cli(project, "--enable")
    assert p.returncode == 0 and "already" not in p.stderr and config.read_text() == text


def test_enable_plugin_edits():
    other = '[editor_plugins]\n\nenabled=PackedStringArray("res://addons/other/plugin.cfg")\n\n[rendering]\n\nx=1\n'
    out = enable_plugin(other)
    assert f'enabled=PackedStringArray("res://addons/other/plugin.cfg", "{PLUGIN_CFG}")' in out
    assert out.endswith("[rendering]\n\nx=1\n")
    assert enable_plugin(out) is None
    empty_section = "[editor_plugins]\n\n[input]\n"
    assert enable_plugin(empty_section).startswith(f'[editor_plugins]\nenabled=PackedStringArray("{PLUGIN_CFG}")')
    with pytest.raises(UserError, match="PackedStringArray"):
        enable_plugin("[editor_plugins]\nenabled=something_else\n")
