"""`toon25d preview FILE -o page.html`: a web page that plays a character in any browser.

FILE is a `.glb`, a source model (``*.toon.json``) or an SVG drawing (exported in memory). The
page is one self-contained HTML file: the player in JavaScript and three.js are inside it, and it
requests nothing. The `.glb` goes beside the page (``NAME.glb``, and ``NAME.glb.js``, the same
bytes for a page opened from file://) or, with --embed, into it. With --serve the page is served
on 127.0.0.1 and reloads whenever FILE is saved (a drawing or model is exported again); a save
that fails keeps the last good version on screen and shows the error in the page. See
docs/preview.md.
"""
import http.server
import json
import os
import socketserver
import sys
import threading
import time
from dataclasses import dataclass

from toon25d.argtypes import positive_number, whole_number
from toon25d.errors import UserError
from toon25d.inputs import is_source, read_source

DEFAULT_PORT = 8725
POLL_SECONDS = 0.25  # how often the server checks FILE (SourceWatcher debounces the saves)
MAX_CONNECTIONS = 16  # requests handled at once; more wait for a free slot
REQUEST_TIMEOUT = 10.0  # seconds a connection may sit idle


@dataclass(frozen=True)
class Glb:
    """One version of FILE, ready to serve: the `.glb` bytes and what the terminal says of it."""

    data: bytes
    name: str
    part_count: int


def glb_of(path):
    """The `Glb` of FILE: a `.glb` read and checked by the runtime's loader, or a source model or
    drawing read (`toon25d.inputs.read_source`) and exported in memory.

    Raises
    ------
    UserError
    """
    from toon25d.runtime import LoadError, load_bytes

    path = os.fspath(path)
    if not os.path.exists(path):
        raise UserError(f"{path}: no such file")
    if is_source(path):
        from toon25d.exporter import export_bytes

        model = read_source(path)
        try:
            data, _ = export_bytes(model)
        except (ValueError, OSError) as e:
            raise UserError(f"{path}: {e}") from None
        return Glb(data, model.name, len(model.parts))
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise UserError(f"{path}: cannot read: {e.strerror or e}") from None
    try:
        # From bytes, as the page reads it: no side files (the page can read none).
        character = load_bytes(data)
    except LoadError as e:
        hint = ""
        if "external files need the file's folder" in str(e):
            hint = " (the page reads the .glb alone: toon25d export writes one file with everything in it)"
        raise UserError(f"{path}: {e}{hint}") from None
    return Glb(data, character.name, character.part_count)


def stem(path):
    """``parade`` of ``parade.toon.json``, ``parade.svg``, ``parade.glb`` or ``parade.html``."""
    name = os.path.basename(os.fspath(path))
    for suffix in (".toon.json", ".json", ".svg", ".glb", ".html", ".htm"):
        if name.lower().endswith(suffix):
            return name[:-len(suffix)] or name
    return name


# ---- writing a page -------------------------------------------------------------------------

def write_page(glb, output, embed=False, view=(0.0, 0.0, 0.0), mode="smooth", time_=0.0, source=None):
    """Write the page (and, unless embedded, the `.glb` and its ``.glb.js`` beside it), atomically.

    Returns
    -------
    paths : list of str
        What was written, the page first.
    """
    from toon25d.atomic_text import check_output_folder, write_bytes_atomically
    from toon25d.preview_page import page_html, side_script

    check_output_folder(output)
    folder = os.path.dirname(os.path.abspath(output))
    base = stem(output)
    glb_name, script_name = f"{base}.glb", f"{base}.glb.js"
    if embed:
        html = page_html(glb.name, glb_name, glb=glb.data, view=view, mode=mode, time=time_)
        write_bytes_atomically(output, html.encode("utf-8"))
        return [output]
    glb_path = os.path.join(folder, glb_name)
    script_path = os.path.join(folder, script_name)
    written = []
    same = source is not None and os.path.exists(glb_path) and os.path.samefile(source, glb_path)
    if not same:  # `preview out/parade.glb -o out/parade.html` leaves the .glb alone
        write_bytes_atomically(glb_path, glb.data)
        written.append(glb_path)
    write_bytes_atomically(script_path, side_script(glb.data, glb_name).encode("ascii"))
    written.append(script_path)
    html = page_html(glb.name, glb_name, script=script_name, view=view, mode=mode, time=time_)
    write_bytes_atomically(output, html.encode("utf-8"))
    return [output] + written


# ---- serving ----------------------------------------------------------------------------------

class ServedState:
    """What the server hands out: the last good version of FILE, its number, the last error."""

    def __init__(self, glb, glb_name, view, mode, time_):
        self.lock = threading.Lock()
        self.glb, self.version, self.error = glb, 1, None
        self.glb_name, self.view, self.mode, self.time = glb_name, view, mode, time_
        self._page = None

    def update(self, result):
        with self.lock:
            if isinstance(result, Glb):
                self.glb, self.version, self.error, self._page = result, self.version + 1, None, None
            else:
                self.error = result

    def page(self):
        from toon25d.preview_page import page_html

        with self.lock:
            if self._page is None:
                self._page = page_html(self.glb.name, self.glb_name, serve_version=self.version, view=self.view,
                                       mode=self.mode, time=self.time).encode("utf-8")
            return self._page

    def snapshot(self):
        with self.lock:
            return self.glb, self.version, self.error


class _Handler(http.server.BaseHTTPRequestHandler):
    """GET and HEAD of three paths: the page, the `.glb` and the state; nothing else is served."""

    server_version = "toon25d-preview"
    timeout = REQUEST_TIMEOUT

    def _host_ok(self):
        # A page elsewhere on the web must not reach this server through a name that resolves to
        # 127.0.0.1 (DNS rebinding): only the loopback names are accepted.
        host = (self.headers.get("Host") or "").rsplit(":", 1)[0].strip("[]").lower()
        return host in ("127.0.0.1", "localhost", "::1")

    def _send(self, status, body, kind):
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def do_GET(self):
        state = self.server.state
        if not self._host_ok():
            self._send(403, b"forbidden host\n", "text/plain; charset=utf-8")
            return
        path = self.path.split("?", 1)[0].split("#", 1)[0]
        glb, version, error = state.snapshot()
        if path in ("/", "/index.html"):
            self._send(200, state.page(), "text/html; charset=utf-8")
        elif path == f"/{state.glb_name}":
            self._send(200, glb.data, "model/gltf-binary")
        elif path == "/state":
            body = json.dumps({"version": version, "error": error, "model": glb.name}).encode("utf-8")
            self._send(200, body, "application/json")
        else:
            self._send(404, b"not found\n", "text/plain; charset=utf-8")

    do_HEAD = do_GET

    def log_message(self, format, *args):  # noqa: A002  the terminal is for reload messages
        pass


class _Server(socketserver.ThreadingMixIn, http.server.HTTPServer):
    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, address, state):
        self.state = state
        self.slots = threading.BoundedSemaphore(MAX_CONNECTIONS)
        super().__init__(address, _Handler)

    def process_request(self, request, client_address):
        self.slots.acquire()  # bounded: at most MAX_CONNECTIONS threads at once
        try:
            super().process_request(request, client_address)
        except BaseException:
            self.slots.release()
            raise

    def handle_error(self, request, client_address):
        # A browser that closes a connection early (a reload during a transfer) is not an error
        # worth a traceback in the artist's terminal; anything else is printed as usual.
        if not isinstance(sys.exc_info()[1], (ConnectionError, TimeoutError)):
            super().handle_error(request, client_address)

    def process_request_thread(self, request, client_address):
        try:
            super().process_request_thread(request, client_address)
        finally:
            self.slots.release()


def serve(path, port=DEFAULT_PORT, view=(0.0, 0.0, 0.0), mode="smooth", time_=0.0, seconds=None, log=None):
    """Serve FILE's page on 127.0.0.1:`port` until Ctrl+C (or `seconds`), reloading FILE on every save.

    Returns
    -------
    status : int
    """
    from toon25d.source_watcher import SourceWatcher

    log = log or sys.stderr
    watcher = SourceWatcher(path, load=glb_of, log=log)
    if is_source(path):
        print(f"exporting {path} ...", file=log, flush=True)
    first = watcher.load_now()
    state = ServedState(first, f"{stem(path)}.glb", view, mode, time_)
    try:
        server = _Server(("127.0.0.1", port), state)
    except OSError as e:
        raise UserError(f"cannot serve on 127.0.0.1:{port}: {e.strerror or e} (try another --port, or --port 0)") from None
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.2}, daemon=True)
    thread.start()
    url = f"http://127.0.0.1:{server.server_address[1]}/"
    print(f"serving {path} at {url} (Ctrl+C to stop)", flush=True)
    deadline = None if seconds is None else time.monotonic() + seconds
    try:
        while deadline is None or time.monotonic() < deadline:
            result = watcher.poll()
            if result is not None:
                state.update(result)
            time.sleep(POLL_SECONDS)
    except KeyboardInterrupt:
        pass
    finally:
        watcher.close()
        server.shutdown()
        server.server_close()
    print("stopped", file=log, flush=True)
    return 0


# ---- the command --------------------------------------------------------------------------------

# 0 asks the system for any free port.
_port = whole_number(0, 65535, "a port number")


def add_parser(sub):
    from toon25d.argtypes import add_time_and_mode, view_angles

    p = sub.add_parser("preview", help="a web page that plays a .glb (or a source model or drawing) in a browser",
                       description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("file", metavar="FILE", help="a .glb from toon25d export, a source model (*.toon.json) or a drawing")
    out = p.add_mutually_exclusive_group(required=True)
    out.add_argument("-o", "--output", metavar="PAGE.html", help="write the page (and the .glb beside it)")
    out.add_argument("--serve", action="store_true",
                     help="serve the page on 127.0.0.1 and reload it whenever FILE is saved (Ctrl+C stops)")
    p.add_argument("--embed", action="store_true", help="put the .glb into the page (one file) instead of beside it")
    p.add_argument("--port", type=_port, default=None, metavar="N",
                   help=f"--serve: the port on 127.0.0.1 (default {DEFAULT_PORT}; 0 for any free one)")
    p.add_argument("--for", dest="seconds", type=positive_number, default=None, metavar="SECONDS",
                   help="--serve: stop after SECONDS (default: until Ctrl+C)")
    p.add_argument("--view", type=view_angles, default=(0.0, 0.0, 0.0), metavar="Y,P,R",
                   help="the starting yaw,pitch,roll in degrees (default 0,0,0)")
    add_time_and_mode(p)
    p.set_defaults(run=run)


def run(args):
    if args.serve:
        if args.embed:
            raise UserError("--embed is for -o (a served page always reads the .glb from the server)")
        port = DEFAULT_PORT if args.port is None else args.port
        return serve(args.file, port, view=args.view, mode=args.mode, time_=args.time, seconds=args.seconds)
    if args.port is not None or args.seconds is not None:
        raise UserError("--port and --for are for --serve")
    if not args.output.lower().endswith((".html", ".htm")):
        raise UserError(f"-o {args.output}: the page must be an .html file")
    if is_source(args.file):
        print(f"exporting {args.file} ...", file=sys.stderr, flush=True)
    glb = glb_of(args.file)
    paths = write_page(glb, args.output, embed=args.embed, view=args.view, mode=args.mode, time_=args.time,
                       source=None if is_source(args.file) else args.file)
    size = os.path.getsize(paths[0])
    if args.embed:
        print(f"{paths[0]}: {glb.name} ({glb.part_count} parts), the .glb embedded, {size / 1e6:.2f} MB")
    else:
        print(f"{paths[0]}: {glb.name} ({glb.part_count} parts), beside it {', '.join(os.path.basename(p) for p in paths[1:]) or 'the .glb itself'}")
    return 0
