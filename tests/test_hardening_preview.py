"""Issue 23 hardening of `toon25d preview` and the watcher behind `view --watch` and `preview --serve`.

Each finding of the adversarial run, reproduced:

- the page: a model named like the template's placeholders (``@CONFIG@``) broke the page's JSON, and
  a `.glb` named ``my drawing.glb``, ``café.glb``, ``a#b.glb`` or ``q?x.glb`` was not URL-encoded, so
  the page asked its server (or a static one) for a file that is not there; found on the way: a
  name outside ASCII crashed ``-o`` (NAME.glb.js is written as ASCII) and ``*/`` in a name ended
  NAME.glb.js's comment (the rest of the name ran as script);
- ``preview FIFO.glb`` hung, ``preview link-to-/dev/zero.glb`` died of a MemoryError traceback;
- the server: slow clients dripping their headers (Slowloris) and idle connections held every
  request slot, so normal GETs got no answer;
- the watcher: after a load that never ends, or a FIFO in place of FILE, it never reloaded again;
  a 3 GB sparse file and a link to /dev/zero were read into memory.

Every server test talks to 127.0.0.1 only, every loop and socket is bounded in time, and the slow
clients stop by themselves. The watcher tests drive `SourceWatcher` itself (no window, no browser).
"""
import functools
import html
import http.client
import http.server
import json
import os
import re
import socket
import subprocess
import sys
import threading
import time
import urllib.parse

import pytest

from factory import two_view_doc
from sample_files import sample_glb
from test_preview_cli import Served

TOON25D = [sys.executable, "-m", "toon25d"]
ANSWER_SECONDS = 3.0  # a normal GET must be answered within this while slow clients hold connections
QUICK = 60  # seconds: a subprocess takes a few; a hang takes far longer


def config_of(text):
    m = re.search(r'<script type="application/json" id="toon25d-config">(.*?)</script>', text, re.S)
    return json.loads(m.group(1))


def import_map_of(text):
    m = re.search(r'<script type="importmap">(.*?)</script>', text, re.S)
    return json.loads(m.group(1))


def title_of(text):
    return html.unescape(re.search(r"<title>(.*?)</title>", text, re.S).group(1))


# ---- the page ------------------------------------------------------------------------------------

PLACEHOLDER_NAMES = ["@IMPORTMAP@", "@CONFIG@", "@EMBED@", "@TITLE@ @GENERATOR@ @CONFIG@ @IMPORTMAP@ @EMBED@"]


@pytest.mark.parametrize("name", PLACEHOLDER_NAMES)
def test_a_name_holding_the_templates_placeholders_keeps_the_page_whole(name):
    from toon25d.runtime.preview_page import MODULES, page_html

    glb = b"glTF-bytes"
    for kwargs in ({"glb": glb}, {"script": f"{name}.glb.js"}, {"serve_version": 3}):
        text = page_html(name, f"{name}.glb", **kwargs)
        assert sorted(import_map_of(text)["imports"]) == sorted(m for m, _ in MODULES), kwargs
        config = config_of(text)
        assert urllib.parse.unquote(config["glb"]) == f"{name}.glb", kwargs
        assert title_of(text) == f"{name}: toon25d preview", kwargs
        m = re.search(r'<script type="application/octet-stream" id="toon25d-glb">(.*?)</script>', text, re.S)
        assert (m is not None) == ("glb" in kwargs), kwargs


@pytest.mark.parametrize("name", ["</script><script>alert(1)</script>", "<!--", "a\u2028b\u2029c", "x</SCRIPT y",
                                  "x*/alert(1)/*", "café"])
def test_json_in_the_pages_scripts_cannot_be_closed_or_broken(name):
    """The config (JSON in a <script>) and NAME.glb.js (a classic script, written as ASCII) hold any
    name as data: nothing in it closes the element or the comment, or ends a line of script."""
    from toon25d.runtime.preview_page import page_html, side_script

    page = page_html(name, f"{name}.glb", script=f"{name}.glb.js")
    config_text = re.search(r'id="toon25d-config">(.*?)</script>', page, re.S).group(1)
    for bad in ("</script", "</SCRIPT", "<!--", "\u2028", "\u2029"):
        assert bad not in config_text, (bad, config_text)
    config = json.loads(config_text)
    assert urllib.parse.unquote(config["glb"]) == f"{name}.glb"
    assert urllib.parse.unquote(config["script"]) == f"{name}.glb.js"
    side = side_script(b"glTF", f"{name}.glb")
    side.encode("ascii")  # write_page writes it as ASCII
    comment_end = side.index("*/")
    assert side[comment_end:].startswith("*/\nglobalThis.TOON25D_GLB = {"), side  # no name ends the comment
    assert "\u2028" not in side and "\u2029" not in side, side
    assert json.loads(re.search(r'"name": ("[^"]*")', side).group(1)) == f"{name}.glb"


URL_NAMES = ["my drawing", "café", "a#b", "q?x", "50%", "a&b=c"]
ALL_IN_ONE = "my drawing, café #1 ?x 50% a&b=c"


def browser_request_target(base, reference):
    """The request target a browser sends for `reference` (a relative URL in the page) from `base`:
    resolved (WHATWG URL), the fragment dropped, the path and query percent-encoded as browsers do."""
    parts = urllib.parse.urlsplit(urllib.parse.urljoin(base, reference))
    path = urllib.parse.quote(parts.path, safe="/%!$&'()*+,;=:@~-._[]")
    query = urllib.parse.quote(parts.query, safe="/%!$&'()*+,;=:@~-._?[]")
    return path + (f"?{query}" if parts.query else "")


def http_get(port, target, timeout=10):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        c.request("GET", target)
        r = c.getresponse()
        return r.status, r.read()
    finally:
        c.close()


def test_a_file_name_that_needs_url_encoding_is_served_for_the_url_the_page_uses(tmp_path):
    """--serve: the page's own request for its `.glb` is answered 200 with the model."""
    data = open(sample_glb("chick"), "rb").read()
    path = tmp_path / f"{ALL_IN_ONE}.glb"
    path.write_bytes(data)
    server = Served(path)
    try:
        status, page = http_get(server.port, "/")
        config = config_of(page.decode("utf-8"))
        target = browser_request_target(f"http://127.0.0.1:{server.port}/", f"{config['glb']}?v={config['version']}")
        status, body = http_get(server.port, target)
        assert (status, body == data) == (200, True), (config["glb"], target, status)
    finally:
        assert server.stop() == 0


class QuietStaticHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002
        pass


@pytest.fixture
def static_site(tmp_path):
    """(folder, port): a static server of a folder (as `python -m http.server`) on 127.0.0.1."""
    site = tmp_path / "site"
    site.mkdir()
    static = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(QuietStaticHandler, directory=str(site)))
    threading.Thread(target=static.serve_forever, kwargs={"poll_interval": 0.1}, daemon=True).start()
    yield site, static.server_address[1]
    static.shutdown()
    static.server_close()


def written_page_reaches_its_files(site, port, name, data):
    """Whether the page NAME.html in `site` finds its `.glb` (over http) and its `.glb.js` (from file://)."""
    config = config_of((site / f"{name}.html").read_text(encoding="utf-8"))
    base = f"http://127.0.0.1:{port}/{urllib.parse.quote(name)}.html"
    status, body = http_get(port, browser_request_target(base, config["glb"]))
    script = urllib.parse.unquote(config["script"])  # a file:// URL resolves to the decoded name
    return status == 200 and body == data and (site / script).is_file() and "?" not in config["script"]


def test_a_file_name_that_needs_url_encoding_is_found_beside_a_written_page(static_site):
    """-o: a static server answers the page's request for its `.glb`; the `.glb.js` is where it points."""
    site, port = static_site
    data = open(sample_glb("chick"), "rb").read()
    glb = site / f"{ALL_IN_ONE}.glb"
    glb.write_bytes(data)
    res = subprocess.run(TOON25D + ["preview", str(glb), "-o", str(site / f"{ALL_IN_ONE}.html")],
                         capture_output=True, text=True, timeout=QUICK)
    assert res.returncode == 0, res.stderr
    assert written_page_reaches_its_files(site, port, ALL_IN_ONE, data)


@pytest.mark.parametrize("name", URL_NAMES)
def test_each_file_name_that_needs_url_encoding_reaches_its_glb(static_site, name):
    """Each character on its own, through the library (`write_page`, `PreviewServer`)."""
    from toon25d.preview_server import PreviewServer, ServedState, glb_of, write_page

    site, port = static_site
    glb = glb_of(sample_glb("chick"))
    write_page(glb, str(site / f"{name}.html"))
    assert written_page_reaches_its_files(site, port, name, glb.data)
    server = PreviewServer(ServedState(glb, f"{name}.glb", (0.0, 0.0, 0.0), "smooth", 0.0), 0)
    server.start()
    try:
        config = config_of(http_get(server.port, "/")[1].decode("utf-8"))
        target = browser_request_target(f"http://127.0.0.1:{server.port}/", f"{config['glb']}?v=1")
        assert http_get(server.port, target) == (200, glb.data), target
    finally:
        server.close()


# ---- the server ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def served():
    """One `preview --serve` of the chick for the slow-client tests (stops by itself within 90 s)."""
    server = Served(sample_glb("chick"))
    yield server
    assert server.stop() == 0
    assert "Traceback" not in "".join(server.err)


class SlowClients:
    """`count` sockets to 127.0.0.1:`port`, each sending a request head one line every `every` seconds
    (never the blank line that ends it), or nothing at all (`every=None`); all stop by `close` or
    after `seconds`."""

    def __init__(self, port, count, every=None, seconds=20.0):
        self.socks = []
        for _ in range(count):
            s = socket.create_connection(("127.0.0.1", port), timeout=2)
            self.socks.append(s)
        self.stop = threading.Event()
        self.thread = None
        if every is not None:
            for s in self.socks:
                self._send(s, b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n")
            self.thread = threading.Thread(target=self._drip, args=(every, seconds), daemon=True)
            self.thread.start()

    @staticmethod
    def _send(s, data):
        try:
            s.sendall(data)
            return True
        except OSError:
            return False

    def _drip(self, every, seconds):
        deadline = time.monotonic() + seconds
        while not self.stop.wait(every) and time.monotonic() < deadline:
            for s in self.socks:
                self._send(s, b"X-Slow: 1\r\n")

    def close(self):
        self.stop.set()
        if self.thread is not None:
            self.thread.join(timeout=5)
        for s in self.socks:
            s.close()


def answered_within(port, count, seconds=ANSWER_SECONDS):
    """How many of `count` normal GETs of the page were answered 200 within `seconds` each."""
    ok = 0
    for _ in range(count):
        try:
            status, _ = http_get(port, "/state", timeout=seconds)
            ok += status == 200
        except OSError:
            pass
    return ok


def test_slow_clients_dripping_headers_do_not_starve_normal_requests(served):
    """Slowloris: 48 sockets, each sending one header line a second, and 7 normal GETs."""
    slow = SlowClients(served.port, 48, every=1.0, seconds=15)
    try:
        time.sleep(1.5)
        assert answered_within(served.port, 7) == 7
    finally:
        slow.close()


def test_idle_connections_do_not_starve_normal_requests(served):
    idle = SlowClients(served.port, 20)
    try:
        time.sleep(0.5)
        assert answered_within(served.port, 3) == 3
    finally:
        idle.close()


def closed_after(sock, seconds):
    """Seconds until the server closed `sock` (reading what it sent), or None if still open after `seconds`."""
    t0 = time.monotonic()
    sock.settimeout(0.2)
    while time.monotonic() - t0 < seconds:
        try:
            if sock.recv(4096) == b"":
                return time.monotonic() - t0
        except socket.timeout:
            continue
        except OSError:
            return time.monotonic() - t0
    return None


def test_the_servers_default_head_deadline_closes_a_slow_client(served):
    """The default deadline (the CLI's): a client dripping its head is closed once it has passed."""
    from toon25d.preview_server import HEAD_SECONDS

    assert HEAD_SECONDS == 5.0
    slow = SlowClients(served.port, 1, every=0.5, seconds=HEAD_SECONDS + 5)
    try:
        t = closed_after(slow.socks[0], HEAD_SECONDS + 4)
        assert t is not None and HEAD_SECONDS - 0.5 <= t <= HEAD_SECONDS + 2, t
    finally:
        slow.close()


@pytest.fixture
def library_server():
    """A `PreviewServer` of the chick in this process, with the limits a test passes."""
    from toon25d.preview_server import PreviewServer, ServedState, glb_of

    servers = []

    def start(**limits):
        state = ServedState(glb_of(sample_glb("chick")), "chick.glb", (0.0, 0.0, 0.0), "smooth", 0.0)
        server = PreviewServer(state, 0, **limits)
        server.start()
        servers.append(server)
        return server

    yield start
    for server in servers:
        server.close()


def test_a_slow_or_idle_client_is_closed_after_a_short_head_deadline(library_server):
    server = library_server(head_seconds=0.5)
    slow = SlowClients(server.port, 1, every=0.1, seconds=5)
    idle = SlowClients(server.port, 1)
    try:
        t_slow = closed_after(slow.socks[0], 4)
        t_idle = closed_after(idle.socks[0], 4)
        assert t_slow is not None and 0.3 <= t_slow <= 2.0, t_slow
        assert t_idle is not None and t_idle <= 2.0, t_idle
        assert answered_within(server.port, 2) == 2
    finally:
        slow.close()
        idle.close()


def test_a_full_server_drops_its_oldest_connection_for_a_new_client(library_server):
    server = library_server(max_connections=8)
    idle = SlowClients(server.port, 8)
    try:
        time.sleep(0.3)
        assert answered_within(server.port, 3) == 3
        assert closed_after(idle.socks[0], 2) is not None  # the oldest made room
    finally:
        idle.close()


def test_an_oversize_or_malformed_request_head_is_refused(library_server):
    from toon25d.preview_server import MAX_HEAD_BYTES

    server = library_server()
    for request, status in ((b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX: " + b"a" * MAX_HEAD_BYTES + b"\r\n\r\n", 431),
                            (b"NONSENSE\r\n\r\n", 400),
                            (b"GET /state HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", 200)):
        with socket.create_connection(("127.0.0.1", server.port), timeout=5) as s:
            try:
                s.sendall(request)
            except OSError:
                pass
            reply = b""
            while True:
                block = s.recv(65536)
                if not block:
                    break
                reply += block
        assert reply.startswith(f"HTTP/1.0 {status} ".encode()), (status, reply[:80])


# ---- the watcher ------------------------------------------------------------------------------------

HANG = b"HANG"  # a file starting with this makes `load_or_hang` never return
CARELESS_READ = 16 * 2**20  # what the hook reads at once; a file this long it takes for one that never ends


def load_or_hang(path):
    """The test hook: a careless load, else `glb_of`.

    It opens and reads the file with no check at all (a FIFO blocks it, /dev/zero never ends), and
    never returns for a file starting with HANG or as long as `CARELESS_READ` (reading a 3 GB
    file whole would take this test's memory): the watcher must not depend on its load being
    careful. Module level, so that the watcher can hand it to its loader process.
    """
    from toon25d.preview_server import glb_of

    with open(path, "rb") as f:
        head = f.read(CARELESS_READ)
    if head.startswith(HANG) or len(head) == CARELESS_READ:
        while True:
            time.sleep(1)
    return glb_of(path)


class Driven:
    """A `SourceWatcher` polled by the test as the window or server would, with bounded waits."""

    def __init__(self, path, **kwargs):
        import io

        from toon25d.source_watcher import SourceWatcher

        self.path = path
        self.log = io.StringIO()
        self.watcher = SourceWatcher(str(path), load=load_or_hang, stable=0.05, log=self.log, **kwargs)

    def save(self, data):
        tmp = self.path.with_name(self.path.name + ".tmp")
        if isinstance(data, str):
            data = data.encode("utf-8")
        tmp.write_bytes(data)
        os.replace(tmp, self.path)  # as an editor saves: a new file renamed over the old one

    def replace_with(self, make):
        if os.path.lexists(self.path):
            os.unlink(self.path)
        make(str(self.path))

    def next_result(self, seconds=20.0):
        """The next thing `poll` hands over (a `Glb` or an error string), or None after `seconds`."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            result = self.watcher.poll()
            if result is not None:
                return result
            time.sleep(0.02)
        return None

    def keep_polling(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            assert self.watcher.poll() is None
            time.sleep(0.02)


def sparse_file(path, size=3 * 2**30):
    """A file of `size` bytes that takes no disk space (all a hole)."""
    with open(path, "wb") as f:
        f.truncate(size)


def good_doc(color):
    doc = two_view_doc()
    doc["parts"][0]["color"] = color
    return json.dumps(doc)


def test_the_watcher_always_shows_the_next_good_save(tmp_path):
    """Good save, a load that never ends, good save (shown), a FIFO, good save (shown), a 3 GB
    sparse file, a link to /dev/zero, good save (shown): each failure one line, never a stuck watcher."""
    from toon25d.preview_server import Glb

    path = tmp_path / "model.toon.json"
    path.write_text(good_doc("#ff0000ff"))
    w = Driven(path)
    try:
        assert isinstance(w.watcher.load_now(), Glb)
        w.save(good_doc("#00ff00ff"))
        assert isinstance(w.next_result(), Glb)

        w.save(HANG + b" forever")
        w.keep_polling(1.0)  # the load has begun and does not end
        w.save(good_doc("#0000ffff"))
        shown = w.next_result()
        assert isinstance(shown, Glb), shown

        w.replace_with(os.mkfifo)
        message = w.next_result()
        assert isinstance(message, str) and "\n" not in message and "FIFO" in message, message
        w.save(good_doc("#ffff00ff"))
        assert isinstance(w.next_result(), Glb)

        w.replace_with(sparse_file)
        message = w.next_result()
        assert isinstance(message, str) and "\n" not in message and "3221225472 bytes" in message, message
        w.replace_with(lambda p: os.symlink("/dev/zero", p))
        message = w.next_result()
        assert isinstance(message, str) and "\n" not in message and "device" in message, message
        w.save(good_doc("#ff00ffff"))
        assert isinstance(w.next_result(), Glb)
    finally:
        w.watcher.close()
    log = w.log.getvalue().splitlines()
    assert sum(line.startswith("reloaded ") for line in log) == 4, log
    assert sum(line.startswith(f"{path}: ") for line in log) == 3, log


HAZARDS = {
    "hang": (lambda w: w.save(HANG + b" forever"), None),
    "fifo": (lambda w: w.replace_with(os.mkfifo), "is a FIFO, not a regular file"),
    "sparse-3GB": (lambda w: w.replace_with(sparse_file), "is 3221225472 bytes, over the"),
    "devzero": (lambda w: w.replace_with(lambda p: os.symlink("/dev/zero", p)), "is a device, not a regular file"),
}


@pytest.mark.parametrize("hazard", HAZARDS)
def test_the_watcher_shows_the_good_save_after_each_hazard(tmp_path, hazard):
    """One hazard between two good saves: its error is one line (none for a load that is still
    running when the next save comes), and the good save after it shows."""
    from toon25d.preview_server import Glb

    make, expected = HAZARDS[hazard]
    path = tmp_path / "model.toon.json"
    path.write_text(good_doc("#ff0000ff"))
    w = Driven(path)
    try:
        w.watcher.load_now()
        make(w)
        if expected is None:
            w.keep_polling(1.0)
        else:
            message = w.next_result()
            assert isinstance(message, str) and message.startswith("model.toon.json: ") and expected in message, message
            assert "\n" not in message
        w.save(good_doc("#00ff00ff"))
        shown = w.next_result()
        assert isinstance(shown, Glb), shown
    finally:
        w.watcher.close()


def test_a_load_past_the_deadline_is_stopped_and_reported(tmp_path):
    """No newer save comes: the load is stopped after the deadline, the error is one line, and the
    next good save shows."""
    from toon25d.preview_server import Glb
    from toon25d.source_watcher import LOAD_SECONDS

    assert LOAD_SECONDS == 120.0
    path = tmp_path / "model.toon.json"
    path.write_text(good_doc("#ff0000ff"))
    w = Driven(path, deadline=1.0)
    try:
        w.watcher.load_now()
        t0 = time.monotonic()
        w.save(HANG)
        message = w.next_result()
        assert isinstance(message, str) and "\n" not in message and "1 s" in message, message
        assert time.monotonic() - t0 < 10
        w.watcher.deadline = 60.0  # the good save's load in a fresh loader (imports first) may take over 1 s here
        w.save(good_doc("#00ff00ff"))
        assert isinstance(w.next_result(), Glb)
    finally:
        w.watcher.close()


def limit_memory():
    """In the child: at most 4 GiB of address space (a runaway read fails there, not on this machine)."""
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (4 * 2**30, 4 * 2**30))


def test_a_load_that_does_not_pickle_runs_on_a_thread_and_is_abandoned(tmp_path):
    """A `load` the loader process cannot take (a closure) runs on a thread; a newer save still shows."""
    from toon25d.preview_server import Glb

    release = threading.Event()

    def closure_load(path):
        if open(path, "rb").read(len(HANG)) == HANG:
            release.wait(30)  # bounded: the test releases it at the end
        return load_or_hang(path)

    path = tmp_path / "model.toon.json"
    path.write_text(good_doc("#ff0000ff"))
    w = Driven(path)
    w.watcher.load = closure_load
    try:
        w.watcher.load_now()
        w.save(HANG)
        w.keep_polling(0.5)
        assert w.watcher._job is not None and w.watcher._loader is None  # on a thread
        w.save(good_doc("#00ff00ff"))
        assert isinstance(w.next_result(), Glb)
    finally:
        release.set()
        w.watcher.close()


@pytest.mark.parametrize("command, kind", [("serve", "fifo"), ("page", "devzero")])
def test_preview_of_a_fifo_or_a_device_is_one_line_and_never_hangs(tmp_path, command, kind):
    path = tmp_path / "model.glb"
    if kind == "fifo":
        os.mkfifo(path)
    else:
        os.symlink("/dev/zero", path)
    args = ["--serve", "--port", "0", "--for", "5"] if command == "serve" else ["-o", str(tmp_path / "p.html")]
    try:
        res = subprocess.run(TOON25D + ["preview", str(path), *args], capture_output=True, text=True, timeout=QUICK,
                             preexec_fn=limit_memory)
    except subprocess.TimeoutExpired:
        pytest.fail("preview hung on a FIFO or a device")
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 1 and len(lines) == 1 and lines[0].startswith(f"toon25d preview: {path}: "), res.stderr
    assert "regular file" in lines[0] and not res.stdout
    assert sorted(os.listdir(tmp_path)) == ["model.glb"]


def test_closing_the_watcher_stops_its_loader_process(tmp_path):
    """`close` (the window's on close, the server's on stop) ends the loader process."""
    from toon25d.preview_server import glb_of
    from toon25d.source_watcher import SourceWatcher

    path = tmp_path / "model.toon.json"
    path.write_text(good_doc("#ff0000ff"))
    w = SourceWatcher(str(path), load=glb_of)
    w.load_now()
    process = w._loader.process
    assert process.is_alive()
    w.close()
    assert not process.is_alive() and w._loader is None
