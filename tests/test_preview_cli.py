"""`toon25d preview`: the files it writes, its errors, and the --serve server (no browser here;
the page itself is tested in Chromium by test_preview_page.py)."""
import base64
import http.client
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

import pytest

from factory import two_view_doc
from sample_files import pack_glb, sample_glb, split_glb
from toon25d.file_names import model_stem as stem
from toon25d.exporter import export_bytes
from toon25d.source_files import read_source
from toon25d.runtime import load_bytes
from toon25d.runtime.preview_page import MODULES, import_map, page_html, web_file

TOON25D = [sys.executable, "-m", "toon25d"]


def run(*args, **kw):
    return subprocess.run(TOON25D + ["preview", *map(str, args)], capture_output=True, text=True, timeout=300, **kw)


def config_of(html):
    m = re.search(r'<script type="application/json" id="toon25d-config">(.*?)</script>', html, re.S)
    return json.loads(m.group(1))


def embedded(html):
    m = re.search(r'<script type="application/octet-stream" id="toon25d-glb">(.*?)</script>', html, re.S)
    return base64.b64decode(m.group(1)) if m else None


def side_bytes(path):
    text = open(path, encoding="ascii").read()
    return base64.b64decode(re.search(r'"base64": "([A-Za-z0-9+/=]*)"', text).group(1))


def write_model(tmp_path, doc=None, name="twoview"):
    path = tmp_path / f"{name}.toon.json"
    path.write_text(json.dumps(doc or two_view_doc()))
    return path


def test_a_source_model_becomes_a_page_with_the_glb_beside_it(tmp_path):
    src = write_model(tmp_path)
    out = tmp_path / "site" / "twoview.html"
    out.parent.mkdir()
    res = run(src, "-o", out, "--view=30,10,0", "--limited")
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == f"{out}: twoview (2 parts), beside it twoview.glb, twoview.glb.js"
    assert sorted(p.name for p in out.parent.iterdir()) == ["twoview.glb", "twoview.glb.js", "twoview.html"]
    glb = (out.parent / "twoview.glb").read_bytes()
    assert glb == export_bytes(read_source(src))[0]  # the same bake as toon25d export
    assert side_bytes(out.parent / "twoview.glb.js") == glb
    html = out.read_text()
    assert embedded(html) is None
    assert config_of(html) == {"glb": "twoview.glb", "script": "twoview.glb.js", "serve": False, "version": None,
                               "view": [30.0, 10.0, 0.0], "mode": "limited", "time": 0.0}
    assert "<title>twoview: toon25d preview</title>" in html
    # Every module of the page is in it, as a data: URL of the shipped file.
    imports = json.loads(re.search(r'<script type="importmap">(.*?)</script>', html, re.S).group(1))["imports"]
    for name, path in MODULES:
        assert base64.b64decode(imports[name].split(",", 1)[1]) == web_file(path)


def test_embed_puts_the_glb_into_the_one_page(tmp_path):
    out = tmp_path / "chick.html"
    res = run(sample_glb("chick"), "-o", out, "--embed")
    assert res.returncode == 0, res.stderr
    assert os.listdir(tmp_path) == ["chick.html"]
    html = out.read_text()
    assert embedded(html) == open(sample_glb("chick"), "rb").read()
    assert config_of(html)["script"] is None


def test_a_glb_beside_its_own_page_is_left_alone(tmp_path):
    glb = tmp_path / "chick.glb"
    glb.write_bytes(open(sample_glb("chick"), "rb").read())
    os.utime(glb, (1_000_000_000, 1_000_000_000))
    res = run(glb, "-o", tmp_path / "chick.html")
    assert res.returncode == 0, res.stderr
    assert glb.stat().st_mtime == 1_000_000_000
    assert side_bytes(tmp_path / "chick.glb.js") == glb.read_bytes()


def test_a_drawing_becomes_a_page(tmp_path):
    from test_authoring_svg import simple_drawing

    drawing = tmp_path / "blob.svg"
    drawing.write_bytes(simple_drawing())
    res = run(drawing, "-o", tmp_path / "blob.html", "--embed")
    assert res.returncode == 0, res.stderr
    data = embedded((tmp_path / "blob.html").read_text())
    assert load_bytes(data).part_count == len(read_source(drawing).parts) == 4
    assert sorted(os.listdir(tmp_path)) == ["blob.html", "blob.svg"]  # nothing else next to the drawing


def test_errors_are_one_located_line_and_write_nothing(tmp_path):
    data = open(sample_glb("chick"), "rb").read()
    doc, bin_chunk = split_glb(data)
    doc["accessors"][0]["byteOffset"] = 10**6
    bad = tmp_path / "bad.glb"
    bad.write_bytes(pack_glb(doc, bin_chunk))
    res = run(bad, "-o", tmp_path / "bad.html")
    assert res.returncode == 1 and "Traceback" not in res.stderr
    assert res.stderr.strip().splitlines() == [
        f"toon25d preview: {bad}: accessors[0].byteOffset: 1000000 is past the end of bufferView 0 "
        f"({doc['bufferViews'][0]['byteLength']} bytes)"]
    broken = two_view_doc()
    broken["parts"][1]["color"] = "#zz"
    res = run(write_model(tmp_path, broken, "broken"), "-o", tmp_path / "broken.html")
    assert res.returncode == 1 and "broken.toon.json: parts[ear].color" in res.stderr, res.stderr
    for args, message in (
            ((tmp_path / "missing.glb", "-o", tmp_path / "x.html"), "missing.glb: no such file"),
            ((sample_glb("chick"), "-o", tmp_path / "x.png"), "the page must be an .html file"),
            # A missing folder is made (tests/test_artist_messages.py); a file in its place is refused.
            ((sample_glb("chick"), "-o", tmp_path / "bad.glb" / "x.html"), "is a file, not a folder"),
            ((sample_glb("chick"), "-o", tmp_path / "x.html", "--port", "9"), "--port and --for are for --serve"),
            ((sample_glb("chick"), "--serve", "--embed"), "--embed is for -o")):
        res = run(*args)
        assert res.returncode == 1 and message in res.stderr and "Traceback" not in res.stderr, (args, res.stderr)
    # A .glb whose buffer is a file beside it: the runtime can read it, the page cannot.
    doc, bin_chunk = split_glb(data)
    doc["buffers"][0]["uri"] = "side.bin"
    (tmp_path / "side.bin").write_bytes(bin_chunk)
    (tmp_path / "side.glb").write_bytes(pack_glb(doc))
    res = run(tmp_path / "side.glb", "-o", tmp_path / "side.html")
    assert res.returncode == 1 and "buffers[0].uri: refusing 'side.bin'" in res.stderr
    assert "the page reads the .glb alone" in res.stderr
    assert sorted(os.listdir(tmp_path)) == ["bad.glb", "broken.toon.json", "side.bin", "side.glb"]
    res = run(sample_glb("chick"))
    assert res.returncode == 2 and "one of the arguments -o/--output --serve is required" in res.stderr


def test_the_page_template_and_names():
    assert stem("a/parade.toon.json") == stem("parade.svg") == stem("parade.glb") == stem("x/parade.html") == "parade"
    html = page_html("</script><b>x", "a.glb", glb=b"glTF")
    assert "</script><b>x" not in html  # names cannot close the page's scripts
    assert config_of(html)["glb"] == "a.glb"
    assert not [m for m in ("@GENERATOR@", "@TITLE@", "@IMPORTMAP@", "@CONFIG@", "@EMBED@") if m in html]
    assert import_map() is import_map()  # built once a process


# ---- --serve ---------------------------------------------------------------------------------------

class Served:
    """A `toon25d preview --serve` process on a free port."""

    def __init__(self, path, *extra):
        self.proc = subprocess.Popen(TOON25D + ["preview", str(path), "--serve", "--port", "0", "--for", "120", *extra],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.err = []
        threading.Thread(target=lambda: self.err.extend(self.proc.stderr), daemon=True).start()
        line = self.proc.stdout.readline()
        m = re.search(r"at http://127\.0\.0\.1:(\d+)/ \(Ctrl\+C to stop\)", line)
        assert m, (line, self.err)
        self.port = int(m.group(1))

    def get(self, path, host=None, method="GET"):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=10)
        headers = {"Host": host} if host else {}
        c.request(method, path, headers=headers)
        r = c.getresponse()
        body = r.read()
        c.close()
        return r.status, r.getheader("Content-Type"), body

    def state(self):
        return json.loads(self.get("/state")[2])

    def wait_state(self, pred, seconds=30):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            s = self.state()
            if pred(s):
                return s
            time.sleep(0.1)
        raise AssertionError(f"the server's state stayed {s}")

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)  # Ctrl+C
        return self.proc.wait(timeout=20)


def test_serve_hands_out_the_page_the_glb_and_reloads_on_save(tmp_path):
    doc = two_view_doc()
    src = write_model(tmp_path, doc)
    server = Served(src)
    try:
        status, kind, body = server.get("/")
        assert status == 200 and kind.startswith("text/html")
        assert config_of(body.decode())["serve"] is True and config_of(body.decode())["version"] == 1
        status, kind, glb = server.get("/twoview.glb?v=1")
        assert status == 200 and kind == "model/gltf-binary" and load_bytes(glb).part_count == 2
        assert server.state() == {"version": 1, "error": None, "model": "twoview"}
        for path in ("/../../etc/passwd", "/twoview.toon.json", "/x", "/%2e%2e/etc/passwd"):
            assert server.get(path)[0] == 404, path
        assert server.get("/", host="evil.example:80")[0] == 403  # DNS rebinding
        assert server.get("/", method="POST")[0] == 501
        assert server.get("/", method="HEAD")[:2] == (200, "text/html; charset=utf-8")
        # A save: a new version, a new .glb, a new page.
        doc["parts"][0]["color"] = "#2266ccff"
        src.write_text(json.dumps(doc))
        server.wait_state(lambda s: s["version"] == 2)
        glb2 = server.get("/twoview.glb")[2]
        assert glb2 != glb and glb2 == export_bytes(read_source(src))[0]
        assert config_of(server.get("/")[2].decode())["version"] == 2
        # A failed save: the error is reported, the last good version is still served.
        src.write_text("{ not json")
        s = server.wait_state(lambda s: s["error"] is not None)
        assert s["version"] == 2 and "twoview.toon.json" in s["error"]
        assert server.get("/twoview.glb")[2] == glb2
        src.write_text(json.dumps(doc))
        server.wait_state(lambda s: s["error"] is None and s["version"] == 3)
    finally:
        code = server.stop()
    assert code == 0
    err = "".join(server.err)
    assert "exporting" in err and "reloaded" in err and err.strip().endswith("stopped") and "Traceback" not in err


def test_serve_refuses_a_bad_first_file_and_a_busy_port(tmp_path):
    bad = tmp_path / "bad.glb"
    bad.write_bytes(b"glTF nope")
    res = subprocess.run(TOON25D + ["preview", str(bad), "--serve", "--port", "0", "--for", "5"], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 1 and res.stderr.startswith(f"toon25d preview: {bad}: header:") and not res.stdout
    server = Served(sample_glb("chick"))
    try:
        res = subprocess.run(TOON25D + ["preview", sample_glb("chick"), "--serve", "--port", str(server.port),
                                        "--for", "5"], capture_output=True, text=True, timeout=60)
        assert res.returncode == 1 and f"cannot serve on 127.0.0.1:{server.port}" in res.stderr, res.stderr
    finally:
        assert server.stop() == 0


def test_serve_stops_by_itself_after_for_seconds(tmp_path):
    t0 = time.monotonic()
    res = subprocess.run(TOON25D + ["preview", sample_glb("chick"), "--serve", "--port", "0", "--for", "1"],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and "stopped" in res.stderr
    assert time.monotonic() - t0 < 30


@pytest.mark.needs_node
def test_a_missing_chromium_fails_the_browser_tests(tmp_path):
    """Without Chromium on PATH the browser tests fail with what to install: never a skip."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for tool in ("node", "git"):
        found = shutil.which(tool)
        if found:
            os.symlink(found, bin_dir / tool)
    env = {**os.environ, "PATH": str(bin_dir)}
    res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          os.path.join(os.path.dirname(__file__), "test_preview_page.py"), "-k", "drag_turns"],
                         capture_output=True, text=True, timeout=300, env=env)
    assert res.returncode == 1, res.stdout[-2000:]
    assert "1 error" in res.stdout and "skipped" not in res.stdout, res.stdout[-2000:]
    assert "Chromium is not installed" in res.stdout and "tools/setup.sh --test" in res.stdout
