"""The preview page: one self-contained HTML file that plays a `.glb` in a browser.

The player is JavaScript shipped with the runtime (``toon25d/runtime/web/``: ``load.js``, the
loader; ``player.js``, the per-frame math; ``scene.js``, the three.js scene; ``page.js``, the
page) with three.js vendored from its npm package (``web/vendor/``). Every module goes into the
page as a ``data:`` URL in an import map, so the page needs no server and requests nothing:
browsers refuse to load module files from ``file://``, but not modules written into the page.

The `.glb` is embedded (base64) or beside the page. Beside, a page opened over http(s) fetches
``NAME.glb`` from its own folder; a page opened from ``file://`` (where a page may read no file)
loads ``NAME.glb.js`` instead, a classic script holding the same bytes, the one kind of file a
``file://`` page may still load.
"""
import base64
import functools
import html
import json
import re
import urllib.parse
from importlib import resources
from typing import Optional, Sequence, Union

from toon25d import __version__

# Bare module names (the import map's keys) and their files under toon25d/runtime/web/.
MODULES = (
    ("three", "vendor/three.module.min.js"),
    ("toon25d-load", "load.js"),
    # The loader's modules, each the port of one Python loader module (load.js imports them).
    ("toon25d-errors", "errors.js"),
    ("toon25d-python-builtins", "python_builtins.js"),
    ("toon25d-json-at", "json_at.js"),
    ("toon25d-glb-container", "glb_container.js"),
    ("toon25d-gltf-data", "gltf_data.js"),
    ("toon25d-grid-axis", "grid_axis.js"),
    ("toon25d-player", "player.js"),
    ("toon25d-scene", "scene.js"),
    ("toon25d-page", "page.js"),
)


def web_file(name: str) -> bytes:
    """The bytes of a file of the page (``page.html``, ``load.js``, ``vendor/...``)."""
    return resources.files("toon25d.runtime").joinpath("web", *name.split("/")).read_bytes()


def _data_url(data, kind="text/javascript"):
    return f"data:{kind};base64,{base64.b64encode(data).decode('ascii')}"


@functools.lru_cache(maxsize=1)
def import_map() -> str:
    """The page's import map (JSON text): every module as a data: URL."""
    return json.dumps({"imports": {name: _data_url(web_file(path)) for name, path in MODULES}}, indent=1)


# The template's places, filled in one pass: a value is never read again as template text (a
# model named "@CONFIG@" stays a name).
_PLACEHOLDER = re.compile(r"@(GENERATOR|TITLE|IMPORTMAP|CONFIG|EMBED)@")


def _script_json(value):
    """JSON safe inside a <script> element and in a classic script.

    ``<``, ``>`` and ``&`` are escaped, so no ``</script>`` or ``<!--`` can close or change the
    element; ``ensure_ascii`` escapes everything else outside ASCII, U+2028 and U+2029 (line ends
    to older JavaScript) included.
    """
    text = json.dumps(value, ensure_ascii=True)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def file_url(name: str) -> str:
    """The relative URL of a file beside the page: every character but letters, digits and
    ``_.-~`` percent-encoded (UTF-8), so ``my drawing.glb``, ``a#b.glb`` or ``q?x.glb`` reach the file
    (a server decodes the path with `urllib.parse.unquote`)."""
    return urllib.parse.quote(name, safe="")


def page_html(title: str, glb_name: str, glb: Optional[Union[bytes, memoryview]] = None, script: Optional[str] = None,
              serve_version: Optional[int] = None, view: Sequence[float] = (0.0, 0.0, 0.0), mode: str = "smooth",
              time: float = 0.0) -> str:
    """The page's HTML.

    Parameters
    ----------
    title : str
        The model's name, for the title.
    glb_name : str
        The `.glb`'s file name (shown with errors; fetched over http(s) when not embedded). The
        config holds it, and `script`, as URLs (`file_url`); the page shows them decoded.
    glb : bytes, optional
        Embed these bytes (base64) instead of reading a file beside the page.
    script : str, optional
        The classic script beside the page that holds the bytes for ``file://`` (``NAME.glb.js``).
    serve_version : int, optional
        Served by ``toon25d preview --serve``: the version of FILE the page shows; the page asks
        the server for ``state`` and reloads when it changes.
    view : (float, float, float)
        The starting yaw, pitch and roll (degrees); the URL's ``#view=Y,P,R`` overrides it.
    mode : {"smooth", "limited"}
    time : float

    Returns
    -------
    text : str
    """
    config = {"glb": file_url(glb_name), "script": None if script is None else file_url(script),
              "serve": serve_version is not None,
              "version": serve_version, "view": [float(a) for a in view], "mode": mode, "time": float(time)}
    embed = ""
    if glb is not None:
        embed = (f'<script type="application/octet-stream" id="toon25d-glb">'
                 f'{base64.b64encode(bytes(glb)).decode("ascii")}</script>\n')
    values = {"GENERATOR": html.escape(f"toon25d {__version__}"), "TITLE": html.escape(f"{title}: toon25d preview"),
              "IMPORTMAP": import_map(), "CONFIG": _script_json(config), "EMBED": embed}
    return _PLACEHOLDER.sub(lambda m: values[m.group(1)], web_file("page.html").decode("utf-8"))


def side_script(glb: Union[bytes, memoryview], glb_name: str) -> str:
    """``NAME.glb.js``: the bytes of a `.glb` as a classic script, for a page opened from ``file://``."""
    payload = base64.b64encode(bytes(glb)).decode("ascii")
    # The comment names the file as its JSON string does (ASCII, as the file is written), with no
    # "*/" that would end the comment early.
    shown = _script_json(glb_name)[1:-1].replace("*/", "*\\/")
    return (f"/* toon25d preview: the bytes of {shown} for a page opened from file:// */\n"
            f"globalThis.TOON25D_GLB = {{\"name\": {_script_json(glb_name)}, \"base64\": \"{payload}\"}};\n")
