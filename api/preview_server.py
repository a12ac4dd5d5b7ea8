"""The web preview: a page that plays a character in any browser, written or served.

`glb_of` turns a `.glb`, a source model or a drawing into the bytes a page plays (a source is
baked in memory); `write_page` writes the page, one self-contained HTML file that requests
nothing, with the `.glb` embedded or beside it (``NAME.glb``, and ``NAME.glb.js`` for a page
opened from file://). `serve` serves the page on 127.0.0.1 and reloads it whenever the file is
saved; a save that fails keeps the last good version on screen and shows the error in the page.

The server (`PreviewServer`) is an asyncio event loop on its own thread, with a deadline for each
request's head: slow or idle clients cannot hold what other requests need. The reloads are the
watcher's (`toon25d.source_watcher.SourceWatcher`), in a loader process the server's loop never
waits on. The page itself is `toon25d.runtime.preview_page`'s.
"""
import asyncio
import functools
import http
import json
import os
import sys
import threading
import time
import urllib.parse
from dataclasses import dataclass
from typing import Callable, Optional, TextIO

from toon25d.errors import InputError
from toon25d.exporter import export_bytes
from toon25d.runtime import LoadError, load_bytes
from toon25d.runtime.atomic_files import WriteError, write_atomic
from toon25d.runtime.glb_container import MAX_FILE_BYTES, NotARegularFile, read_regular
from toon25d.runtime.preview_page import page_html, side_script
from toon25d.file_names import is_source, model_stem
from toon25d.source_files import read_source
from toon25d.source_watcher import SourceWatcher

DEFAULT_PORT = 8725
POLL_SECONDS = 0.25  # how often the server checks FILE (SourceWatcher debounces the saves)
HEAD_SECONDS = 5.0  # a request's line and headers must all arrive within this: a slow or idle client holds nothing longer
SEND_SECONDS = 30.0  # a response must be taken within this (a 512 MiB .glb takes a second over loopback)
MAX_HEAD_BYTES = 16 * 2**10  # a request's line and headers (a browser's are under 2 KiB)
MAX_CONNECTIONS = 256  # open at once (file descriptors); a new client past it closes the oldest
LINGER_SECONDS = 1.0  # after a response, what the client still sends is read (and dropped) this long at most


class PortUnavailable(OSError):
    """The server cannot listen on the port asked for (in use, or not allowed)."""

    code = "port-unavailable"

    def __init__(self, port: int, reason: str):
        super().__init__(f"cannot serve on 127.0.0.1:{port}: {reason}")
        self.port, self.reason = port, reason


def check_output_folder(path: str) -> None:
    """Raise `InputError` unless the output's folder exists."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise InputError(f"cannot write {path}: no folder {folder}")


def write_bytes_atomically(path: str, data: bytes) -> None:
    """Write bytes atomically (`toon25d.runtime.atomic_files.write_atomic`); a failure becomes
    `InputError` with the writer's reason."""
    try:
        write_atomic(path, data)
    except WriteError as e:
        raise InputError(e.reason) from None


@dataclass(frozen=True)
class Glb:
    """One version of FILE, ready to serve: the `.glb` bytes and what the terminal says of it."""

    data: bytes
    name: str
    part_count: int


def glb_of(path: "str | os.PathLike", advise: Optional[Callable] = None) -> "Glb":
    """The `Glb` of FILE: a `.glb` read and checked by the runtime's loader, or a source model or
    drawing read (`toon25d.source_files.read_source`, its words through `advise` if given) and
    exported in memory.

    Raises
    ------
    toon25d.errors.InputError
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    if is_source(path):
        model = read_source(path) if advise is None else read_source(path, advise=advise)
        try:
            data, _ = export_bytes(model)
        except (ValueError, OSError) as e:
            raise InputError(f"{path}: {e}") from None
        return Glb(data, model.name, len(model.parts))
    try:
        # Stat'ed first and opened non-blocking: a FIFO or a device is refused, never read.
        data = read_regular(path, MAX_FILE_BYTES)
    except NotARegularFile as e:
        raise InputError(f"{path}: {e}") from None
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror or e}") from None
    try:
        # From bytes, as the page reads it: no side files (the page can read none).
        character = load_bytes(data)
    except LoadError as e:
        hint = ""
        if e.code == "external-needs-folder":
            hint = " (the page reads the .glb alone: toon25d export writes one file with everything in it)"
        raise InputError(f"{path}: {e}{hint}") from None
    return Glb(data, character.name, character.part_count)


# ---- writing a page -------------------------------------------------------------------------

def write_page(glb: "Glb", output: str, embed: bool = False, view: tuple = (0.0, 0.0, 0.0), mode: str = "smooth",
               time_: float = 0.0, source: Optional[str] = None) -> list:
    """Write the page (and, unless embedded, the `.glb` and its ``.glb.js`` beside it), atomically.

    Returns
    -------
    paths : list of str
        What was written, the page first.
    """
    check_output_folder(output)
    folder = os.path.dirname(os.path.abspath(output))
    base = model_stem(output)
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

    def __init__(self, glb: "Glb", glb_name: str, view: tuple, mode: str, time_: float):
        self.lock = threading.Lock()
        self.glb, self.version, self.error = glb, 1, None
        self.glb_name, self.view, self.mode, self.time = glb_name, view, mode, time_
        self._page = None

    def update(self, result: "Glb | list") -> None:
        with self.lock:
            if isinstance(result, Glb):
                self.glb, self.version, self.error, self._page = result, self.version + 1, None, None
            else:
                self.error = result

    def page(self) -> bytes:
        with self.lock:
            if self._page is None:
                self._page = page_html(self.glb.name, self.glb_name, serve_version=self.version, view=self.view,
                                       mode=self.mode, time=self.time).encode("utf-8")
            return self._page

    def snapshot(self) -> tuple:
        with self.lock:
            return self.glb, self.version, self.error


def _host_ok(headers):
    """Whether the request names a loopback host: a page elsewhere on the web must not reach this
    server through a name that resolves to 127.0.0.1 (DNS rebinding)."""
    host = (headers.get("host") or "").rsplit(":", 1)[0].strip("[]").lower()
    return host in ("127.0.0.1", "localhost", "::1")


def _parse_head(head):
    """(method, path, headers) of a request head, or None if it is not one.

    The path is the request target's, its query and fragment dropped and percent-decoded as
    `toon25d.runtime.preview_page.file_url` encodes it; header names are lower case.
    """
    lines = head.decode("latin-1").split("\r\n")  # latin-1 decodes any byte
    parts = lines[0].split(" ")
    if len(parts) != 3 or not parts[2].startswith("HTTP/") or not parts[1].startswith("/"):
        return None
    headers = {}
    for line in lines[1:]:
        if not line:
            continue
        name, sep, value = line.partition(":")
        if not sep or not name or name != name.strip():
            return None
        headers[name.lower()] = value.strip()
    target = parts[1].split("?", 1)[0].split("#", 1)[0]
    return parts[0], urllib.parse.unquote(target, errors="replace"), headers


class PreviewServer:
    """The `--serve` HTTP server: GET and HEAD of three paths, the page, the `.glb` and the state.

    It runs an asyncio event loop on a thread of its own, so a connection costs a socket and a
    coroutine, not a thread: clients that send slowly or not at all (Slowloris, a browser's spare
    connections) hold no slot another request needs. Each connection must send its whole request
    head within `head_seconds` and take its response within `send_seconds`, or it is closed; with
    `max_connections` open, a new client closes the oldest. Every response closes its connection
    (HTTP/1.0).

    Parameters
    ----------
    state : ServedState
    port : int
        On 127.0.0.1; 0 for any free one (`port` then says which).
    head_seconds, send_seconds : float
    max_connections : int

    Raises
    ------
    OSError
        The port cannot be bound.
    """

    def __init__(self, state: ServedState, port: int, head_seconds: float = HEAD_SECONDS, send_seconds: float = SEND_SECONDS,
                 max_connections: int = MAX_CONNECTIONS):
        self.state = state
        self.head_seconds, self.send_seconds, self.max_connections = head_seconds, send_seconds, max_connections
        self._open = {}  # the connections' tasks (the values unused), oldest first
        self.loop = asyncio.new_event_loop()
        try:
            self._server = self.loop.run_until_complete(asyncio.start_server(
                self._client, "127.0.0.1", port, limit=MAX_HEAD_BYTES, reuse_address=True))
        except BaseException:
            self.loop.close()
            raise
        self.port = self._server.sockets[0].getsockname()[1]
        self._thread = threading.Thread(target=self.loop.run_forever, name="toon25d-preview-server", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def close(self) -> None:
        """Stop serving: close the listening socket and every connection, end the thread."""
        if self.loop.is_closed():
            return
        if self._thread.is_alive():
            future = asyncio.run_coroutine_threadsafe(self._shutdown(), self.loop)
            future.result(timeout=10)
            self.loop.call_soon_threadsafe(self.loop.stop)
            self._thread.join(timeout=10)
        else:
            self.loop.run_until_complete(self._shutdown())
        self.loop.close()

    async def _shutdown(self):
        self._server.close()
        tasks = list(self._open)
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        await self._server.wait_closed()

    async def _client(self, reader, writer):
        task = asyncio.current_task()
        self._open[task] = None
        if len(self._open) > self.max_connections:  # always room for a new client: the oldest goes
            oldest = next(iter(self._open))
            self._open.pop(oldest)
            oldest.cancel()
        try:
            await self._answer(reader, writer)
            await self._close_gently(reader, writer)
        except (ConnectionError, TimeoutError):
            pass  # a browser that closed early (a reload during a transfer), or a client too slow
        finally:
            self._open.pop(task, None)
            writer.transport.abort()

    async def _answer(self, reader, writer):
        """Read one request head (bounded in time and size) and send its response."""
        try:
            head = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), self.head_seconds)
        except TimeoutError:
            await self._send(writer, 408, b"the request took too long to arrive\n")
            return
        except asyncio.LimitOverrunError:
            await self._send(writer, 431, b"the request's headers are too long\n")
            return
        except asyncio.IncompleteReadError:
            return  # closed before a whole request
        request = _parse_head(head)
        if request is None:
            await self._send(writer, 400, b"not an HTTP request\n")
            return
        method, path, headers = request
        bare = method == "HEAD"
        if method not in ("GET", "HEAD"):
            await self._send(writer, 501, b"only GET and HEAD are served\n")
        elif not _host_ok(headers):
            await self._send(writer, 403, b"forbidden host\n", bare=bare)
        elif path in ("/", "/index.html"):
            await self._send(writer, 200, self.state.page(), "text/html; charset=utf-8", bare)
        elif path == f"/{self.state.glb_name}":
            glb, _, _ = self.state.snapshot()
            await self._send(writer, 200, glb.data, "model/gltf-binary", bare)
        elif path == "/state":
            glb, version, error = self.state.snapshot()
            body = json.dumps({"version": version, "error": error, "model": glb.name}).encode("utf-8")
            await self._send(writer, 200, body, "application/json", bare)
        else:
            await self._send(writer, 404, b"not found\n", bare=bare)

    async def _send(self, writer, status, body, kind="text/plain; charset=utf-8", bare=False):
        """One response (the head alone for HEAD), handed to the socket within `send_seconds`."""
        head = (f"HTTP/1.0 {status} {http.HTTPStatus(status).phrase}\r\nServer: toon25d-preview\r\n"
                f"Content-Type: {kind}\r\nContent-Length: {len(body)}\r\nCache-Control: no-store\r\n"
                f"X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n").encode("latin-1")
        writer.write(head if bare else head + body)
        await asyncio.wait_for(self._flushed(writer), self.send_seconds)

    @staticmethod
    async def _flushed(writer):
        await writer.drain()
        # drain returns below the buffer's low-water mark: wait until the socket has taken it all.
        while writer.transport.get_write_buffer_size():
            await asyncio.sleep(0.005)

    @staticmethod
    async def _close_gently(reader, writer):
        """End the response and read what the client still sends until it closes, for at most
        `LINGER_SECONDS`: closing with unread data would reset the connection, and the client could
        lose the response (a 431 to headers it is still sending)."""
        if writer.can_write_eof():
            writer.write_eof()

        async def drop_the_rest():
            while await reader.read(65536):
                pass

        try:
            await asyncio.wait_for(drop_the_rest(), LINGER_SECONDS)
        except TimeoutError:
            pass


def serve(path: str, port: int = DEFAULT_PORT, view: tuple = (0.0, 0.0, 0.0), mode: str = "smooth", time_: float = 0.0,
          seconds: Optional[float] = None, log: Optional[TextIO] = None, advise: Optional[Callable] = None) -> int:
    """Serve FILE's page on 127.0.0.1:`port` until Ctrl+C (or `seconds`), reloading FILE on every save.

    The first version is loaded here (an error raises `toon25d.errors.InputError`, a port that
    cannot be had `PortUnavailable`); the later ones by the
    watcher's loader process, polled every `POLL_SECONDS`. `advise` words a drawing's problems
    (`glb_of`).

    Returns
    -------
    status : int
    """
    log = log or sys.stderr
    watcher = SourceWatcher(path, load=glb_of if advise is None else functools.partial(glb_of, advise=advise), log=log)
    if is_source(path):
        print(f"exporting {path} ...", file=log, flush=True)
    first = watcher.load_now()
    state = ServedState(first, f"{model_stem(path)}.glb", view, mode, time_)
    try:
        server = PreviewServer(state, port)
    except OSError as e:
        watcher.close()
        raise PortUnavailable(port, e.strerror or str(e)) from None
    server.start()
    url = f"http://127.0.0.1:{server.port}/"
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
        server.close()
    print("stopped", file=log, flush=True)
    return 0
