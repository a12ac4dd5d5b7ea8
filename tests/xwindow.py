"""Windows under Xvfb for the tests: the display fixture and a program whose window xdotool drives.

Xvfb and xdotool come from ``tools/setup.sh --test``; if they are missing the tests fail with
that message (they are not skipped). A program runs in its own process; xdotool sends it real
X events; its ``--trace`` file (JSON lines) reports its state.
"""
import json
import os
import shutil
import subprocess
import time

import pytest

TIMEOUT = 90  # seconds for a window to come up on a loaded 2-core machine


def need(tool):
    path = shutil.which(tool)
    assert path, f"{tool} is not installed: run tools/setup.sh --test (it installs Xvfb and xdotool)"
    return path


@pytest.fixture(scope="module")
def display():
    xvfb = need("Xvfb")
    need("xdotool")
    for n in range(90, 140):
        if not os.path.exists(f"/tmp/.X{n}-lock") and not os.path.exists(f"/tmp/.X11-unix/X{n}"):
            break
    proc = subprocess.Popen([xvfb, f":{n}", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 30
    while not os.path.exists(f"/tmp/.X11-unix/X{n}"):
        assert proc.poll() is None, f"Xvfb :{n} exited: {proc.stderr.read().decode()[-500:]}"
        assert time.time() < deadline, "Xvfb did not start in 30 s"
        time.sleep(0.1)
    yield f":{n}"
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()


class WindowProcess:
    """A program with a window, started with `command`, found by its title, read through its trace."""

    what = "window"

    def __init__(self, display, command, trace, log_path, title, first):
        self.env = dict(os.environ, DISPLAY=display)
        self.trace = trace
        self.log = open(log_path, "w")
        self.proc = subprocess.Popen(command, env=self.env, stdout=self.log, stderr=subprocess.STDOUT)
        self.wait_for(first, "the first frame")
        found = self.xdo("search", "--sync", "--onlyvisible", "--name", title).split()
        assert found, f"no {self.what} window"
        self.window = found[-1]

    def xdo(self, *args):
        done = subprocess.run(["xdotool", *args], env=self.env, capture_output=True, text=True, timeout=30)
        return done.stdout

    def states(self):
        if not self.trace.exists():
            return []
        return [json.loads(line) for line in self.trace.read_text().splitlines() if line.strip()]

    def wait_for(self, pred, what, timeout=TIMEOUT):
        deadline = time.time() + timeout
        while time.time() < deadline:
            states = self.states()
            if states and pred(states[-1]):
                return states[-1]
            if self.proc.poll() is not None:
                break
            time.sleep(0.1)
        self.log.flush()
        log = open(self.log.name).read()[-2000:]
        raise AssertionError(f"{self.what}: no {what} (exit {self.proc.poll()}); last state {self.states()[-1:]}; "
                             f"log:\n{log}")

    def key(self, *names):
        for name in names:
            self.xdo("key", "--window", self.window, name)

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(10)
        self.log.close()
