"""Batch `toon25d export`, run as the real command: what each model's line says, the exit status,
workers that die with their parent, SIGTERM, and the temporary files of interrupted writes.

Two real ways make an export fail or stall where a test needs it, without touching toon25d's code:

- a file size limit (RLIMIT_FSIZE, as a full disk or a quota does): a model whose file is bigger
  than the limit fails in the write, after its bake;
- a slow disk: a ``sitecustomize`` on the command's PYTHONPATH (so in every worker too) makes
  ``os.fsync`` take a minute and leaves a mark when a write reaches it, so a signal lands while the
  temporary file is open.
"""
import os
import re
import resource
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from export_models import posed_doc, two_view_doc, write_doc

TOON25D = [sys.executable, "-m", "toon25d"]
TEMP = re.compile(r"\.(?P<target>.+)\.toon25d-(?P<pid>[1-9][0-9]*)-[0-9a-f]{12}\.tmp")

SLOW_DISK = textwrap.dedent("""
    import os, time
    _fsync = os.fsync

    def fsync(fd):
        # A disk that takes a minute to sync: the write is under way until then. It makes progress
        # (a signal is handled between two steps, as after a real fsync returns: a process in a
        # system call handles a signal that another of its threads took when the call returns).
        open(os.path.join(os.environ["SLOW_DISK_MARKS"], str(os.getpid())), "w").close()
        for _ in range(600):
            time.sleep(0.1)
        _fsync(fd)

    os.fsync = fsync
""")


def files_in(folder):
    return sorted(os.listdir(folder))


def temporaries(folder):
    return [n for n in files_in(folder) if TEMP.fullmatch(n)]


def cli(*args, limit_file_size=None, timeout=300):
    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_file_size, limit_file_size))
    return subprocess.run(TOON25D + [str(a) for a in args], capture_output=True, text=True, timeout=timeout,
                          preexec_fn=limit if limit_file_size else None)


def slow_disk(tmp_path):
    """(environment, marks folder) for a command whose every fsync takes a minute."""
    site = tmp_path / "slow_disk"
    marks = tmp_path / "marks"
    site.mkdir()
    marks.mkdir()
    (site / "sitecustomize.py").write_text(SLOW_DISK)
    path = os.pathsep.join(p for p in (str(site), os.environ.get("PYTHONPATH")) if p)
    return dict(os.environ, PYTHONPATH=path, SLOW_DISK_MARKS=str(marks)), marks


def start(args, env, tmp_path):
    """The command in the background, its output in files (so nothing blocks on a full pipe)."""
    out, err = open(tmp_path / "stdout.txt", "w+"), open(tmp_path / "stderr.txt", "w+")
    proc = subprocess.Popen(TOON25D + [str(a) for a in args], stdout=out, stderr=err, env=env, text=True)
    proc.outputs = (out, err)
    return proc


def reap(proc, kill=None):
    """A test's cleanup: kill the command if it is still running (`kill`, default SIGKILL of it alone)."""
    if proc.poll() is None:
        (kill or proc.kill)()
        proc.wait(timeout=30)


def outputs(proc):
    texts = []
    for f in proc.outputs:
        f.seek(0)
        texts.append(f.read())
        f.close()
    return texts


def wait_for(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def children(pid):
    """Pids of the running processes whose parent is `pid` (Linux /proc)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            state = process_state(int(entry))
            if state and state[1] == pid:
                found.append(int(entry))
    return found


def process_state(pid):
    """(state letter, parent pid) of a process, or None once it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return fields[0], int(fields[1])


def alive(pid):
    state = process_state(pid)
    return state is not None and state[0] not in "ZX"  # a zombie has stopped: it only waits to be reaped


def models(tmp_path, names=("a", "b", "c")):
    return [write_doc(tmp_path, two_view_doc(), n) for n in names]


def out_folder(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    return out


# -- the truth per model ------------------------------------------------------------------------

# a.glb and b.glb are about 100 kB, c.glb (three poses) about 290 kB: under this limit c fails in
# its write, after a and b are written and after its own bake.
LIMIT = 200_000


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_model_failing_late_is_told_and_fails_the_batch(tmp_path, jobs):
    a, b = models(tmp_path, ("a", "b"))
    c = write_doc(tmp_path, posed_doc(), "c")
    out = out_folder(tmp_path)
    done = cli("export", a, b, c, "-o", out, "-j", jobs, limit_file_size=LIMIT)
    assert done.returncode == 1, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 5, done.stdout  # two summary lines for each written model, one for the failed one
    assert re.match(re.escape(f"{a} -> {out / 'a.glb'}: ") + r"\d+\.\d\d MB; ", lines[0]), lines[0]
    assert re.match(r"  \d+ cells", lines[1]), lines[1]
    assert re.match(re.escape(f"{b} -> {out / 'b.glb'}: ") + r"\d+\.\d\d MB; ", lines[2]), lines[2]
    assert re.match(r"  \d+ cells", lines[3]), lines[3]
    assert lines[4] == f"{c} -> {out / 'c.glb'}: failed, not written: cannot write {out / 'c.glb'}: File too large"
    err = done.stderr.splitlines()
    assert err == [f"toon25d export: {c}: cannot write {out / 'c.glb'}: File too large",
                   f"toon25d export: 1 of 3 models failed; the 2 others were written and are kept "
                   f"(whole files): {out / 'a.glb'}, {out / 'b.glb'}"], done.stderr
    # The earlier files are whole; c's temporary file is gone.
    assert files_in(out) == ["a.glb", "b.glb"]
    assert all((out / n).stat().st_size < LIMIT and (out / n).read_bytes()[:4] == b"glTF" for n in files_in(out))


def test_the_models_after_a_failure_are_still_exported(tmp_path):
    c = write_doc(tmp_path, posed_doc(), "c")
    a, b = models(tmp_path, ("a", "b"))
    out = out_folder(tmp_path)
    done = cli("export", c, a, b, "-o", out, limit_file_size=LIMIT)
    assert done.returncode == 1
    lines = done.stdout.splitlines()
    heads = [line for line in lines if not line.startswith("  ")]  # a written model's second line is indented
    assert [line.split(": ", 1)[1].startswith("failed, not written") for line in heads] == [True, False, False]
    assert len(lines) == 5 and lines[2].startswith("  ") and lines[4].startswith("  "), lines
    assert files_in(out) == ["a.glb", "b.glb"]
    assert "1 of 3 models failed" in done.stderr


def test_one_failing_model_says_why(tmp_path):
    c = write_doc(tmp_path, posed_doc(), "c")
    done = cli("export", c, "-o", tmp_path / "c.glb", limit_file_size=LIMIT)
    assert done.returncode == 1
    assert done.stderr == f"toon25d export: {c}: cannot write {tmp_path / 'c.glb'}: File too large\n"
    assert done.stdout.endswith(": failed, not written: " + f"cannot write {tmp_path / 'c.glb'}: File too large\n")
    assert not (tmp_path / "c.glb").exists() and temporaries(tmp_path) == []


def test_an_output_that_is_a_folder_fails_before_any_bake(tmp_path):
    a, b, c = models(tmp_path)
    out = out_folder(tmp_path)
    (out / "c.glb").mkdir()
    done = cli("export", a, b, c, "-o", out)
    assert done.returncode == 1 and "Traceback" not in done.stderr
    assert f"{out / 'c.glb'} is a folder" in done.stderr
    assert files_in(out) == ["c.glb"] and done.stdout == ""


# -- workers die with their parent ---------------------------------------------------------------

def test_workers_die_with_a_killed_parent_and_write_nothing(tmp_path):
    """kill -9 of `toon25d export -j 2` while its workers write: they stop, remove their temporary
    files, and no file appears later."""
    env, marks = slow_disk(tmp_path)
    out = out_folder(tmp_path)
    proc = start(["export", *models(tmp_path), "-o", out, "-j", "2"], env, tmp_path)
    try:
        wait_for(lambda: len(os.listdir(marks)) == 2 or proc.poll() is not None, 120, "two workers in their write")
        assert proc.poll() is None, outputs(proc)
        workers = [int(p) for p in os.listdir(marks)]
        assert sorted(workers) == sorted(p for p in children(proc.pid) if p in workers)
        assert len(temporaries(out)) == 2
        family = children(proc.pid)  # the workers, and multiprocessing's resource tracker
        proc.kill()
        proc.wait(timeout=30)
        wait_for(lambda: not any(alive(p) for p in family), 10, "the workers to die with their parent")
    finally:
        reap(proc)
        outputs(proc)
    time.sleep(1.0)
    assert files_in(out) == []  # no .glb, and no temporary file left behind


def test_sigterm_during_a_batch_stops_the_workers(tmp_path):
    env, marks = slow_disk(tmp_path)
    out = out_folder(tmp_path)
    srcs = models(tmp_path)
    proc = start(["export", *srcs, "-o", out, "-j", "2"], env, tmp_path)
    try:
        wait_for(lambda: len(os.listdir(marks)) == 2 or proc.poll() is not None, 120, "two workers in their write")
        family = children(proc.pid)
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
    finally:
        reap(proc)
    stdout, stderr = outputs(proc)
    assert proc.returncode == 143, stderr
    assert stderr.splitlines()[-1] == "toon25d export: terminated (SIGTERM)" and "Traceback" not in stderr
    assert stdout.splitlines() == [f"{s} -> {out / (s.name.split('.')[0] + '.glb')}: not written (terminated)"
                                   for s in srcs]
    # The workers are gone (the parent waited for them); multiprocessing's resource tracker follows.
    assert not any(alive(int(p)) for p in os.listdir(marks))
    wait_for(lambda: not any(alive(p) for p in family), 10, "the workers and the resource tracker to end")
    time.sleep(1.0)
    assert files_in(out) == []


@pytest.mark.parametrize("sig,status,word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_a_signal_to_the_whole_process_group(tmp_path, sig, status, word):
    """Ctrl-C in a terminal (or a SIGTERM to the group) reaches the workers and the parent at once:
    each worker removes its temporary file, the parent waits for them and tells."""
    env, marks = slow_disk(tmp_path)
    out = out_folder(tmp_path)
    srcs = models(tmp_path)
    out_file, err_file = open(tmp_path / "stdout.txt", "w+"), open(tmp_path / "stderr.txt", "w+")
    proc = subprocess.Popen(TOON25D + ["export", *map(str, srcs), "-o", str(out), "-j", "2"], stdout=out_file,
                            stderr=err_file, env=env, text=True, start_new_session=True)
    proc.outputs = (out_file, err_file)
    try:
        wait_for(lambda: len(os.listdir(marks)) == 2 or proc.poll() is not None, 120, "two workers in their write")
        family = children(proc.pid)
        os.killpg(proc.pid, sig)
        proc.wait(timeout=60)
    finally:
        reap(proc, lambda: os.killpg(proc.pid, signal.SIGKILL))
    stdout, stderr = outputs(proc)
    assert proc.returncode == status, stderr
    assert stderr.splitlines()[-1].startswith(f"toon25d export: {word}") and "Traceback" not in stderr
    assert all(line.endswith(f": not written ({word})") for line in stdout.splitlines()), stdout
    wait_for(lambda: not any(alive(p) for p in family), 10, "the workers to end")
    assert files_in(out) == []


# -- SIGTERM and temporary files -----------------------------------------------------------------

def test_sigterm_during_the_write(tmp_path):
    env, marks = slow_disk(tmp_path)
    out = out_folder(tmp_path)
    (src,) = models(tmp_path, ("a",))
    proc = start(["export", src, "-o", out], env, tmp_path)
    try:
        wait_for(lambda: os.listdir(marks) or proc.poll() is not None, 120, "the write")
        assert len(temporaries(out)) == 1  # the write is under way
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
    finally:
        reap(proc)
    stdout, stderr = outputs(proc)
    assert proc.returncode == 143
    assert stderr == "toon25d export: terminated (SIGTERM)\n"
    assert stdout == f"{src} -> {out / 'a.glb'}: not written (terminated)\n"
    assert files_in(out) == []


def test_a_killed_writer_s_temporary_file_is_removed_by_the_next_run(tmp_path):
    """kill -9 during the write leaves a temporary file (nothing can stop that); the next export into
    the folder removes it, and only it: files with similar names, and the temporary files of writers
    that may still be at work, stay."""
    env, marks = slow_disk(tmp_path)
    out = out_folder(tmp_path)
    (src,) = models(tmp_path, ("a",))
    proc = start(["export", src, "-o", out], env, tmp_path)
    try:
        wait_for(lambda: os.listdir(marks) or proc.poll() is not None, 120, "the write")
        proc.kill()
        proc.wait(timeout=30)
    finally:
        reap(proc)
        outputs(proc)
    (stray,) = temporaries(out)
    assert TEMP.fullmatch(stray)["target"] == "a.glb" and TEMP.fullmatch(stray)["pid"] == str(proc.pid)
    dead = proc.pid

    # What must survive: names that are almost ours, and our names whose writer may be alive.
    kept = {
        f".a.glb.toon25d-{dead}-0123456789ab.tmp.bak": b"user",
        f"a.glb.toon25d-{dead}-0123456789ab.tmp": b"user",       # not hidden
        f".a.glb.toon25d-{dead}-0123456789AB.tmp": b"user",      # upper-case
        f".a.glb.toon25d-{dead}-0123456789a.tmp": b"user",       # 11 digits
        f".a.glb.toon25d-x{dead}-0123456789ab.tmp": b"user",
        ".a.glb.toon25d--0123456789ab.tmp": b"user",
        ".a.glb.tmp": b"user",
        ".a.glb.k3j4h5g6.tmp": b"user",                           # the old exporter's naming: not ours to judge
        ".tmp-k3j4h5g6.png": b"user",                             # the old image writer's
        f".b.glb.toon25d-{os.getpid()}-0123456789ab.tmp": b"live",  # its writer (this test) is running
        f".c.glb.toon25d-{dead}-fedcba987654.tmp": b"locked",     # its writer holds the lock
    }
    for name, data in kept.items():
        (out / name).write_bytes(data)
    (out / f".d.glb.toon25d-{dead}-aaaaaaaaaaaa.tmp").mkdir()     # a folder, whatever its name
    # Stale too: a running pid on a temporary file untouched for two days is a reused pid.
    old = out / f".e.glb.toon25d-{os.getpid()}-bbbbbbbbbbbb.tmp"
    old.write_bytes(b"old")
    two_days_ago = time.time() - 2 * 86400
    os.utime(old, (two_days_ago, two_days_ago))

    import fcntl
    with open(out / f".c.glb.toon25d-{dead}-fedcba987654.tmp", "rb") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        done = cli("export", src, "-o", out)
    assert done.returncode == 0, done.stderr
    assert done.stderr.splitlines() == [
        "toon25d export: removed 2 temporary files left by interrupted writes: "
        + ", ".join(sorted([str(out / stray), str(old)]))]
    assert sorted(files_in(out)) == sorted(["a.glb", f".d.glb.toon25d-{dead}-aaaaaaaaaaaa.tmp", *kept])
    assert all((out / name).read_bytes() == data for name, data in kept.items())
