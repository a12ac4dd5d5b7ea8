"""`toon25d export` and `toon25d inspect`: outputs, summaries, bad input, determinism, atomic writes."""
import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from export_models import big_doc, posed_doc, two_view_doc, write_doc
from toon25d.exporter import WriteError, export_bytes, write_atomic
from toon25d.core import parse_model
from toon25d.cli.main import main

TOON25D = [sys.executable, "-m", "toon25d"]


def cli(*args, timeout=300):
    return subprocess.run(TOON25D + [str(a) for a in args], capture_output=True, text=True, timeout=timeout)


def cpu_seconds(pid):
    """User + system CPU time of a running process (Linux /proc), 0 once it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def files_in(folder):
    return sorted(os.listdir(folder))


@pytest.fixture
def model_file(tmp_path):
    return write_doc(tmp_path, two_view_doc())


@pytest.mark.needs_node  # (the Khronos glTF-Validator runs in Node)
def test_export_one_file_summary_and_inspect(tmp_path, model_file):
    out = tmp_path / "char.glb"
    done = cli("export", model_file, "-o", out)
    assert done.returncode == 0, done.stderr
    assert out.is_file() and out.read_bytes()[:4] == b"glTF"
    # Two summary lines: the file, its size and how close it plays (in pixels); then cells, parts,
    # morph targets, errors, size, time.
    first, line = done.stdout.strip("\n").split("\n")
    assert re.fullmatch(re.escape(f"{model_file} -> {out}: ") + r"\d+\.\d\d MB; on a character 1000 px tall, "
                        r"every view checked within \d+(\.\d)? px of the model", first), first
    assert re.match(r"  \d+ cells", line), line  # 684 coarse cells, more where smooth mode needs extra nodes
    for piece in ("2 parts", "morph targets", "2 key views", "correctives", "error max", "% of height", "MB", " s"):
        assert piece in line, piece
    assert done.stderr == ""  # not a terminal: no progress bar
    shown = cli("inspect", out)
    assert shown.returncode == 0, shown.stderr
    d = json.loads(cli("inspect", out, "--json").stdout)
    cells = d["grid"]["cellCount"]
    assert "model 'twoview'" in shown.stdout and f"{cells} cells" in shown.stdout and "glTF-Validator" in shown.stdout
    assert "0 errors, 0 warnings" in shown.stdout
    assert d["model"] == "twoview" and cells >= 684 and len(d["parts"]) == 2
    assert d["validator"]["available"] and d["validator"]["errors"] == 0 and d["validator"]["warnings"] == 0
    assert d["size"] == out.stat().st_size
    assert [k["name"] for k in d["keyViews"]] == ["front", "right"]
    assert d["morphTargets"] == sum(len(p["targetNames"]) for p in d["parts"])


def test_export_many_into_a_folder_in_parallel(tmp_path):
    a = write_doc(tmp_path, two_view_doc(), "a")
    b = write_doc(tmp_path, posed_doc(), "b")
    out = tmp_path / "out"
    out.mkdir()
    done = cli("export", a, b, "-o", out, "-j", "2")
    assert done.returncode == 0, done.stderr
    assert files_in(out) == ["a.glb", "b.glb"]
    lines = done.stdout.strip("\n").splitlines()
    # In input order, whatever finished first: each model's two summary lines together.
    assert len(lines) == 4 and lines[0].startswith(f"{a} -> ") and lines[2].startswith(f"{b} -> "), lines
    assert lines[1].startswith("  ") and lines[3].startswith("  ") and "x 3 poses" in lines[3]
    # The same bytes as a sequential export.
    seq = tmp_path / "seq"
    seq.mkdir()
    assert cli("export", a, b, "-o", seq).returncode == 0
    assert (seq / "a.glb").read_bytes() == (out / "a.glb").read_bytes()
    assert (seq / "b.glb").read_bytes() == (out / "b.glb").read_bytes()


def test_invalid_model_exit_1_located_errors_nothing_written(tmp_path, model_file):
    doc = two_view_doc()
    doc["views"][1]["parts"]["ear"] = {"vertices": [[0.0, 0.0]] * 5}
    doc["parts"][0]["color"] = "#zz0000"
    bad = write_doc(tmp_path, doc, "bad")
    out = tmp_path / "out"
    out.mkdir()
    done = cli("export", model_file, bad, "-o", out)
    assert done.returncode == 1
    assert f"{bad}: views[right].parts.ear.vertices: expected" in done.stdout
    assert f"{bad}: parts[head].color" in done.stdout
    assert "Traceback" not in done.stderr and "nothing written" in done.stderr
    assert files_in(out) == []  # not even the valid model


@pytest.mark.parametrize("case", ["missing_folder", "missing_parent", "file_as_folder", "many_to_one_file"])
def test_bad_output_clear_error(tmp_path, model_file, case):
    out = {"missing_folder": tmp_path / "nope", "missing_parent": tmp_path / "nope" / "x.glb",
           "file_as_folder": model_file, "many_to_one_file": tmp_path / "x.glb"}[case]
    models = [model_file, model_file] if case == "many_to_one_file" else [model_file]
    before = files_in(tmp_path)
    done = cli("export", *models, "-o", out)
    assert done.returncode == 1
    assert done.stderr.startswith("toon25d export: ") and "Traceback" not in done.stderr
    expected = {"missing_folder": "does not exist", "missing_parent": "does not exist",
                "file_as_folder": "is not a folder", "many_to_one_file": "2 models"}[case]
    assert expected in done.stderr
    assert files_in(tmp_path) == before


def test_unwritable_folder(tmp_path, model_file):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):
            # Root ignores permission bits: /proc is a folder no one can create files in.
            target = "/proc"
        else:
            target = ro
        done = cli("export", model_file, "-o", target)
        assert done.returncode == 1 and "Traceback" not in done.stderr
        assert "not writable" in done.stderr or "cannot write" in done.stderr
        if target == ro:
            assert files_in(ro) == []
    finally:
        ro.chmod(0o700)


@pytest.mark.parametrize("args,message", [
    (["--step", "7"], "divide 180"),
    (["--step", "0"], "over 0"),
    (["--roll", "maybe"], "invalid choice"),
    (["--tolerance", "-1"], "positive"),
    (["--max-correctives", "x"], "whole number"),
    (["-j", "0"], "1 or more"),
])
def test_bad_options_exit_2(tmp_path, model_file, args, message):
    done = cli("export", model_file, "-o", tmp_path / "x.glb", *args)
    assert done.returncode == 2 and message in done.stderr
    assert not (tmp_path / "x.glb").exists()


def test_inspect_errors(tmp_path, model_file):
    assert cli("inspect", tmp_path / "none.glb").returncode == 1
    done = cli("inspect", model_file)
    assert done.returncode == 1 and "not a GLB" in done.stderr
    # A plain GLB without our extension.
    import pygltflib
    plain = tmp_path / "plain.glb"
    g = pygltflib.GLTF2()
    g.scenes.append(pygltflib.Scene(nodes=[0]))
    g.nodes.append(pygltflib.Node(name="n"))
    g.save_binary(str(plain))
    done = cli("inspect", plain)
    assert done.returncode == 1 and "no TOON25D_view_grid" in done.stderr


def test_same_input_same_bytes(tmp_path, model_file):
    """Determinism: two runs in separate processes give identical files."""
    for name in ("one.glb", "two.glb"):
        assert cli("export", model_file, "-o", tmp_path / name).returncode == 0
    assert (tmp_path / "one.glb").read_bytes() == (tmp_path / "two.glb").read_bytes()


def test_same_input_same_bytes_posed_in_process():
    model = parse_model(posed_doc())
    a, _ = export_bytes(model)
    b, _ = export_bytes(parse_model(posed_doc()))
    assert a == b and len(a) % 4 == 0


def test_options_change_the_bytes(tmp_path, model_file):
    """The determinism test can fail: a different option gives different bytes."""
    assert cli("export", model_file, "-o", tmp_path / "a.glb").returncode == 0
    assert cli("export", model_file, "-o", tmp_path / "b.glb", "--step", "15").returncode == 0
    assert (tmp_path / "a.glb").read_bytes() != (tmp_path / "b.glb").read_bytes()


# -- atomic writes ------------------------------------------------------------------------------

def test_writer_failing_midway_leaves_nothing(tmp_path):
    data = b"x" * (5 << 20)
    target = tmp_path / "out.glb"

    def boom(written):
        if written >= 2 << 20:
            raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError, match="disk on fire"):
        write_atomic(target, data, progress=boom)
    assert files_in(tmp_path) == []


def test_writer_failing_keeps_the_previous_file(tmp_path):
    target = tmp_path / "out.glb"
    target.write_bytes(b"old")

    def interrupt(written):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, b"new" * 1000, chunk=100, progress=interrupt)
    assert files_in(tmp_path) == ["out.glb"] and target.read_bytes() == b"old"
    write_atomic(target, b"new")
    assert target.read_bytes() == b"new" and files_in(tmp_path) == ["out.glb"]
    assert oct(target.stat().st_mode & 0o777) != oct(0o600)  # not mkstemp's private mode


def test_write_atomic_errors(tmp_path):
    with pytest.raises(WriteError, match="does not exist"):
        write_atomic(tmp_path / "no" / "x.glb", b"x")
    with pytest.raises(WriteError, match="is a folder"):
        write_atomic(tmp_path, b"x")


def test_one_atomic_writer_and_its_temporary_name(tmp_path):
    """The exporter, the command line and the runtime write through one writer; while it writes,
    its temporary file has the documented name, and a cleaner leaves it alone."""
    from toon25d.cli import atomic_text
    from toon25d.runtime import atomic_files

    assert write_atomic is atomic_files.write_atomic and WriteError is atomic_files.WriteError
    seen = []

    def look(written):
        seen.append((files_in(tmp_path), atomic_files.remove_stale_temporaries(tmp_path)))

    write_atomic(tmp_path / "x.glb", b"x" * 300, chunk=100, progress=look)
    (names, removed), *_ = seen
    assert len(seen) == 3 and removed == [] and len(names) == 1
    m = atomic_files.TEMP_NAME.fullmatch(names[0])
    assert m["target"] == "x.glb" and m["pid"] == str(os.getpid())
    assert files_in(tmp_path) == ["x.glb"] and (tmp_path / "x.glb").read_bytes() == b"x" * 300
    atomic_text.write_bytes_atomically(tmp_path / "y.json", b"{}")
    assert files_in(tmp_path) == ["x.glb", "y.json"]


def test_sigint_during_write_leaves_no_partial_glb(tmp_path):
    """A real SIGINT to a process in the middle of writing: no .glb and no temporary file remain."""
    src = write_doc(tmp_path, two_view_doc())
    out = tmp_path / "out"
    out.mkdir()
    script = textwrap.dedent(f"""
        import sys, time
        from toon25d.core import read_model
        from toon25d.exporter import export_bytes, write_atomic
        data, _ = export_bytes(read_model({str(src)!r}))
        def slow(written):
            print("writing", written, flush=True)
            time.sleep(0.05)
        write_atomic({str(out / 'twoview.glb')!r}, data, chunk=4096, progress=slow)
        print("finished", flush=True)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = proc.stdout.readline()
    assert first.startswith("writing"), proc.stderr.read()
    time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    rest, err = proc.communicate(timeout=60)
    assert "finished" not in rest and "KeyboardInterrupt" in err
    assert files_in(out) == []


def test_sigint_during_cli_export(tmp_path):
    """Ctrl-C in `toon25d export` (during the bake of a big model): status 130, nothing written."""
    src = write_doc(tmp_path, big_doc())
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen(TOON25D + ["export", str(src), "-o", str(out), "--roll", "on"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Wait until it is well into the bake: 3 s of CPU is past the imports (~1 s) and the reading,
    # and far from the end (the full 24,624-cell grid of this model takes over 15 s of CPU).
    deadline = time.monotonic() + 120
    while cpu_seconds(proc.pid) < 3.0 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    assert proc.poll() is None, "the export finished before the signal: make the model bigger"
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "interrupted" in stderr and "Traceback" not in stderr
    assert files_in(out) == []


def test_main_in_process(tmp_path, model_file, capsys):
    """The subcommands are registered in toon25d.cli.main (in-process entry point)."""
    assert main(["export", str(model_file), "-o", str(tmp_path / "m.glb")]) == 0
    assert main(["inspect", str(tmp_path / "m.glb"), "--no-validator"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"\d+ cells", out) and "glTF-Validator" not in out


def test_inspect_without_validator_says_why(tmp_path, model_file):
    out = tmp_path / "m.glb"
    assert cli("export", model_file, "-o", out).returncode == 0
    env = dict(os.environ, TOON25D_NODE="/nonexistent/node")
    done = subprocess.run(TOON25D + ["inspect", str(out)], capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 0
    assert "glTF-Validator: not run (gltf_validator: node is not installed" in done.stdout


def test_validate_glb_reports_missing_node(tmp_path, monkeypatch):
    from toon25d.exporter import ValidatorUnavailable, validate_glb
    monkeypatch.setenv("TOON25D_NODE", "/nonexistent/node")
    with pytest.raises(ValidatorUnavailable, match="node is not installed"):
        validate_glb(tmp_path / "x.glb")
