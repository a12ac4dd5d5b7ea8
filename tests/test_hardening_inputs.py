"""Issue 23 hardening: inputs that are not files, given where a source model is expected.

Found by the adversarial run: `/dev/zero` (or a link to it) as the MODEL of `export`, `solve`,
`sheet`, `preview` or `export-svg` was read whole into memory (MemoryError, or the 4 GB bound), and
a FIFO blocked the reader forever. Now the reader takes regular files only, opened non-blocking,
and refuses one over `MAX_FILE_BYTES` before reading it: exit 1, one located line, nothing written.

The commands of one case run through the command line's entry point in one child process with a
memory limit and a timeout (a hang is the timeout expiring), one interpreter start per case.
"""
import os
import subprocess
import sys

import pytest

from toon25d.core import ModelError, read_model
from toon25d.core.read_model import MAX_FILE_BYTES

TOON25D = [sys.executable, "-m", "toon25d"]
# A refusal takes a second or two; a command still running after this is a hang.
QUICK = 45
# The child's address-space limit: a good command stays far under it, reading /dev/zero does not.
CHILD_MEMORY = 2 * 2**30
# Over the limit, and bigger than CHILD_MEMORY: reading it whole is a MemoryError (it is sparse: no disk used).
SPARSE_BYTES = 3 * 2**30


def _limit_memory():
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (CHILD_MEMORY, CHILD_MEMORY))


def _make(kind, folder):
    """The hostile input of `kind` in `folder`, named like a source model (plain /dev/zero for 'devzero')."""
    if kind == "devzero":
        return "/dev/zero"
    path = folder / ("m.svg" if kind.startswith("svg-") else "m.toon.json")
    kind = kind.removeprefix("svg-")
    if kind == "link":
        os.symlink("/dev/zero", path)
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        path.mkdir()
    elif kind == "sparse":
        with open(path, "wb") as f:
            f.truncate(SPARSE_BYTES)
    return str(path)


def _commands(model, out):
    """The command lines that take a model, by command."""
    return {
        "export": ["export", model, "-o", str(out / "m.glb")],
        "solve": ["solve", model, "--view", "30,0,0"],
        "sheet": ["sheet", model, "-o", str(out / "s.png")],
        "preview": ["preview", model, "-o", str(out / "p.html")],
        "export-svg": ["export-svg", model, "-o", str(out / "m.svg")],
        "validate": ["validate", model],
    }


# Runs each command through the command line's entry point, one after the other in this one child
# (one interpreter start instead of six), and reports each on a line of its own: "@@ NAME" when it
# starts, "@@ NAME STATUS OUTPUT" (JSON) when it ends. A MemoryError is reported as the command's.
_DRIVER = r"""
import contextlib, io, json, sys, traceback
from toon25d.cli.main import main
for name, args in json.loads(sys.argv[1]).items():
    print("@@", name, flush=True)
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        try:
            status = main(args)
        except BaseException:
            status = "crash"
            traceback.print_exc()
    print("@@", name, json.dumps([status, out.getvalue()]), flush=True)
"""


def _run_commands(commands, timeout=QUICK):
    """Every command's (exit status, output); (None, "hung") for the one still running at `timeout`,
    (None, "not run") for those after it."""
    import json

    try:
        done = subprocess.run([sys.executable, "-c", _DRIVER, json.dumps(commands)], capture_output=True, text=True,
                              timeout=timeout, preexec_fn=_limit_memory)
        text = done.stdout
    except subprocess.TimeoutExpired as e:
        text = (e.stdout or b"").decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
    results = {name: (None, "not run") for name in commands}
    for line in text.splitlines():
        name, _, rest = line[3:].partition(" ")
        if line.startswith("@@ "):
            results[name] = tuple(json.loads(rest)) if rest else (None, "hung")
    return results


EXPECTED = {
    "devzero": "is a device, not a regular file",
    "link": "is a device, not a regular file",
    "fifo": "is a FIFO, not a regular file",
    "folder": "is a folder, not a regular file",
    "sparse": f"is {SPARSE_BYTES} bytes, over the {MAX_FILE_BYTES}-byte limit",
    # Drawings are read by the authoring package's reader, which takes regular files only already
    # ("no such file (or not a regular file)"; `validate` reads any MODEL as a source model).
    "svg-link": "not a regular file",
    "svg-fifo": "not a regular file",
}


@pytest.mark.parametrize("kind", list(EXPECTED))
def test_every_command_refuses_an_input_that_is_not_a_regular_file(tmp_path, kind):
    """Was: MemoryError tracebacks (devzero, link, sparse), hangs (fifo); folder: 'cannot read file:
    Is a directory'; drawings: refused already (kept here so that they stay so). Now: exit 1, the one
    located line, nothing written, in bounded time."""
    model = _make(kind, tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    commands = _commands(model, out)
    if kind == "devzero":
        # A FILE without .json or .svg is a .glb to preview: its reader is cmd_preview's
        # (tests/test_hardening_preview.py); the source reader is checked through the other cases.
        del commands["preview"]
    failures = []
    for name, (status, output) in _run_commands(commands).items():
        lines = [line for line in output.splitlines() if f"{model}: " in line]
        if status is None:
            failures.append(f"{name}: {output} (the child stopped after {QUICK} s)")
        elif status != 1 or "Traceback" in output or len(lines) != 1 or EXPECTED[kind] not in lines[0]:
            failures.append(f"{name}: exit {status}: {output[-600:]!r}")
    assert not failures, "\n".join(failures)
    assert os.listdir(out) == []


# `read_model` of one path in a child (memory-limited: the reader used to read /dev/zero without end),
# printing the ModelError's problems as JSON.
_READ = r"""
import json, sys
from toon25d.core import ModelError, read_model
try:
    read_model(sys.argv[1])
    print(json.dumps(None))
except ModelError as e:
    print(json.dumps([str(e), [str(p) for p in e.problems]]))
"""


@pytest.mark.parametrize("kind", ["link", "fifo", "folder", "sparse"])
def test_read_model_refuses_what_is_not_a_regular_file(tmp_path, kind):
    """The library call: a `ModelError` with the one problem, raised before anything is read."""
    import json

    path = _make(kind, tmp_path)
    try:
        done = subprocess.run([sys.executable, "-c", _READ, path], capture_output=True, text=True, timeout=QUICK,
                              preexec_fn=_limit_memory)
    except subprocess.TimeoutExpired:
        pytest.fail(f"read_model of a {kind} still running after {QUICK} s")
    assert done.returncode == 0, done.stderr[-600:]
    text, problems = json.loads(done.stdout)
    assert problems == [EXPECTED[kind] + (" (a source model is kilobytes to a few megabytes)" if kind == "sparse" else "")]
    assert text == f"{path}: {problems[0]}"


def test_a_model_at_the_limit_is_still_read(tmp_path):
    """The limit is on the size only: a valid model padded with spaces to exactly the limit reads."""
    from factory import two_view_doc
    import json

    text = json.dumps(two_view_doc())
    path = tmp_path / "m.toon.json"
    path.write_text(text + " " * (MAX_FILE_BYTES - len(text)))
    assert path.stat().st_size == MAX_FILE_BYTES
    assert read_model(path).name == "twoview"
    with open(path, "a") as f:
        f.write(" ")
    with pytest.raises(ModelError, match=f"is {MAX_FILE_BYTES + 1} bytes, over the"):
        read_model(path)
