"""A headless Chromium for the preview page's tests and benchmark (tools/web/drive.mjs).

`launch()` starts Debian's Chromium through puppeteer-core (installed by ``npm ci --prefix
tools/web``, never a downloaded browser) and returns a `Browser` that sends the driver JSON
commands. A missing Chromium, Node or node_modules raises `Missing` with what to install: the
tests turn it into a failure, never a skip.

The browser runs WebGL on SwiftShader (``--use-angle=swiftshader``), Chromium's own software
renderer: the GL driver of the default path (ANGLE on Mesa) writes "GPU stall due to ReadPixels"
performance notes into the console of the first pages that make a WebGL context, whatever the
page does, and the console test must see only what the page itself says.
"""
import json
import os
import queue
import shutil
import subprocess
import threading

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WEB_TOOLS = os.path.join(REPO, "tools", "web")
DRIVER = os.path.join(WEB_TOOLS, "drive.mjs")
CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
# The browser's default WebGL (ANGLE on the system's OpenGL: Mesa's llvmpipe here), for the benchmark.
SYSTEM_GL_ARGS = ["--enable-unsafe-swiftshader"]
SETUP = "run bash tools/setup.sh --test (it installs Debian's chromium and runs npm ci --prefix tools/web)"


class Missing(RuntimeError):
    """Something the browser tests need is not installed."""


class BrowserError(RuntimeError):
    """The driver or the page reported an error."""


def chromium_path():
    """The system Chromium, or `Missing`."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    raise Missing(f"Chromium is not installed (no chromium on PATH): {SETUP}")


def check_tools():
    """(node, chromium) paths, or `Missing` naming what to install."""
    node = shutil.which("node")
    if not node:
        raise Missing(f"Node is not installed: {SETUP}")
    if not os.path.isdir(os.path.join(WEB_TOOLS, "node_modules", "puppeteer-core")):
        raise Missing(f"tools/web/node_modules has no puppeteer-core: {SETUP}")
    return node, chromium_path()


class Page:
    """One tab: its driver id, and shortcuts to the driver's ops on it."""

    def __init__(self, browser, pid, wall_ms):
        self.browser, self.id, self.wall_ms = browser, pid, wall_ms

    def eval(self, expr, timeout=60):
        return self.browser.call("eval", timeout=timeout, page=self.id, expr=expr)

    def screenshot(self, path, selector="#view", omit_background=True):
        return self.browser.call("screenshot", page=self.id, path=os.fspath(path), selector=selector,
                                 omitBackground=omit_background)

    def drag(self, start, end, steps=10, shift=False):
        return self.browser.call("drag", page=self.id, **{"from": list(start), "to": list(end)}, steps=steps,
                                 shift=shift)

    def key(self, key):
        return self.browser.call("key", page=self.id, key=key)

    def click(self, selector):
        return self.browser.call("click", page=self.id, selector=selector)

    def log(self):
        return self.browser.call("log", page=self.id)

    def close(self):
        return self.browser.call("close", page=self.id)


class Browser:
    """A running driver process and its Chromium."""

    def __init__(self, args=(), start_timeout=60, gl="swiftshader"):
        node, chromium = check_tools()
        base = CHROMIUM_ARGS if gl == "swiftshader" else SYSTEM_GL_ARGS
        cmd = [node, DRIVER, "--chromium", chromium] + [f"--arg={a}" for a in list(base) + list(args)]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, bufsize=1, cwd=WEB_TOOLS)
        self.lines = queue.Queue()
        self.stderr = []
        threading.Thread(target=self._read, args=(self.proc.stdout, self.lines), daemon=True).start()
        threading.Thread(target=self._drain, daemon=True).start()
        self.next_id = 0
        first = self._line(start_timeout)
        if not first.get("ready"):
            self.close()
            raise BrowserError(f"Chromium did not start: {first.get('error')}")
        self.version = first["version"]

    @staticmethod
    def _read(stream, q):
        for line in stream:
            q.put(line)
        q.put(None)

    def _drain(self):
        for line in self.proc.stderr:
            self.stderr.append(line)

    def _line(self, timeout):
        try:
            line = self.lines.get(timeout=timeout)
        except queue.Empty:
            raise BrowserError(f"no answer from the browser driver in {timeout} s") from None
        if line is None:
            raise BrowserError("the browser driver exited: " + "".join(self.stderr[-20:]))
        return json.loads(line)

    def call(self, op, timeout=60, **kwargs):
        """Send one command and wait (at most `timeout` s) for its answer."""
        self.next_id += 1
        cmd = {"id": self.next_id, "op": op, **kwargs}
        self.proc.stdin.write(json.dumps(cmd) + "\n")
        self.proc.stdin.flush()
        answer = self._line(timeout)
        if answer.get("id") != self.next_id:
            raise BrowserError(f"answer {answer} to command {self.next_id}")
        if not answer["ok"]:
            raise BrowserError(f"{op}: {answer['error']}")
        return answer["result"]

    def open(self, url, size=(320, 320), wait=None, timeout=30):
        """Open `url` in a new tab of `size` CSS pixels; wait until the page is no longer loading."""
        kwargs = {"url": url, "width": size[0], "height": size[1], "timeoutMs": timeout * 1000}
        if wait is not None:
            kwargs["wait"] = wait
        r = self.call("open", timeout=timeout + 10, **kwargs)
        return Page(self, r["page"], r["wallMs"])

    def warm_up(self):
        """Make one WebGL context in a blank tab: SwiftShader starts in the GPU process on the first
        (about half a second, once per browser), which is the browser's start, not a page's load."""
        page = self.open("about:blank", wait="true")
        page.eval("(() => !!document.createElement('canvas').getContext('webgl2'))()")
        page.close()

    def close(self):
        if self.proc.poll() is None:
            try:
                self.proc.stdin.close()
                self.proc.wait(timeout=20)
            except (OSError, subprocess.TimeoutExpired):
                self.proc.kill()
                self.proc.wait(timeout=10)


def launch(args=(), gl="swiftshader"):
    """A started `Browser` (warmed up); `Missing` if Chromium, Node or puppeteer-core is absent."""
    b = Browser(args, gl=gl)
    b.warm_up()
    return b
