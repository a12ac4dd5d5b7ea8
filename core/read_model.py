"""Reading and validating the source model format, version 1 (docs/source-format.md).

Every problem is collected with its JSON path (``views[right].parts.ear_l.vertices``)
before anything is raised, so one run reports everything that is wrong: a bad value stops
only the checks that need it. Views, poses and parts are written by name where they have a
unique one, by index otherwise; unknown names get the closest known one as a hint.
"""
import difflib
import json
import math
import os
import re
import stat
import sys
import unicodedata

import numpy as np

from .errors import ModelError, Problem
from .mesh_geometry import area_centroid, triangle_signed_areas
from .model import KeyView, Model, Part, Pose
from toon25d.file_format.named_views import NAMED_VIEWS

from .rotation import euler_to_matrix, matrix_to_euler, rotation_error
from .tol import tol

FORMAT = "toon25d/model"
VERSION = 1

_TOP_FIELDS = {"format", "version", "name", "base_view", "alpha", "parts", "views", "poses", "loop", "duration"}
_PART_FIELDS = {"name", "color", "depth_bias", "mesh", "line"}
_LINE_FIELDS = {"of", "width", "join", "cap", "miter_limit", "closed", "samples"}
_LINE_JOINS = ("miter", "round", "bevel")
_LINE_CAPS = ("butt", "round", "square")
_MESH_FIELDS = {"vertices", "triangles", "colors"}
_VIEW_FIELDS = {"name", "rotation", "parts"}
_ENTRY_FIELDS = {"vertices", "transform", "anchor", "color", "depth", "hidden", "line_width", "depth_offset", "mirrored"}
_TRANSFORM_FIELDS = {"translate", "rotate", "scale"}
_POSE_FIELDS = {"name", "time", "views"}
# Coordinates past this (model units) would overflow the areas and 2x2 maps of eq. (5).
MAX_COORDINATE = 1e9
# The farthest a coordinate (a vertex, an anchor) may be from the origin, in model heights (the
# base-view height): a .glb stores positions in float32, which rounds a value by up to 2^-24
# (6e-8) of itself, so at 1e4 heights the rounding is 6e-4 of the height, inside the exporter's
# 0.1% tolerance; at 1.7e4 heights rounding alone would use all of it.
MAX_HEIGHTS = 1e4
# Eq. (3) raises view distances as small as tol.key_view (1e-6) to the power alpha:
# (1e-6)^alpha stays under float64's 1.8e308 only while alpha >= -51.
MIN_ALPHA = -50.0
# Pose times and durations (seconds) are at most this in magnitude, so that spans and default
# loop durations stay finite and readable.
MAX_TIME = 1e9
# A .glb writes pose times with 9 significant digits: two times closer than this fraction of
# their size would be written equal (a file no player accepts), and so would a loop's duration
# and the poses' span.
TIME_SPACING = 1e-7
# How deep JSON may nest: the format's deepest value is 9 levels down
# (poses[].views[].parts.NAME.transform.scale[]), and Python's decoder recurses once a level.
MAX_NESTING = 32
# The largest integer a float64 holds (an integer past it cannot be a coordinate or a time).
_MAX_INT = int(sys.float_info.max)
# Source files bigger than this are refused before they are read: a character is kilobytes to a
# few megabytes (the largest sample is 0.5 MB, a million-vertex mesh 63 MB), and at 64 MiB the
# worst JSON ([{}, {}, ...]) decodes to under 2 GB of Python objects.
MAX_FILE_BYTES = 64 * 2**20


def read_model(path):
    """Read and validate a ``*.toon.json`` file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    model : Model

    Raises
    ------
    ModelError
        With every located problem; the file is never half-used.
    """
    path = str(path)
    try:
        raw = read_regular_file(path, MAX_FILE_BYTES)
    except OSError as e:
        raise ModelError([Problem("", f"cannot read file: {e.strerror or e}")], source=path) from None
    except NotARegularFile as e:
        raise ModelError([Problem("", str(e))], source=path) from None
    deep = _too_deep(raw)
    if deep is not None:
        raise ModelError([Problem("", deep)], source=path)
    try:
        data = json.loads(raw.decode("utf-8"), parse_constant=_reject_constant)
    except RecursionError:
        # Not expected past `_too_deep`; kept so that no nesting can crash the reader.
        raise ModelError([Problem("", f"invalid JSON: nested too deeply (at most {MAX_NESTING} levels)")],
                         source=path) from None
    except UnicodeDecodeError as e:
        raise ModelError([Problem("", f"not UTF-8 text (byte {e.start})")], source=path) from None
    except json.JSONDecodeError as e:
        raise ModelError([Problem("", f"invalid JSON at line {e.lineno} column {e.colno}: {e.msg}")], source=path) from None
    except ValueError as e:
        raise ModelError([Problem("", str(e))], source=path) from None
    return parse_model(data, source=path)


class NotARegularFile(ValueError):
    """`read_regular_file` refused a path: a folder, FIFO, device or socket, or a file over the limit."""


def file_kind(mode):
    """What a file of stat mode `mode` is, for messages: ``a folder``, ``a FIFO``, ``a device``, ``a socket``."""
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def read_regular_file(path, limit):
    """The bytes of a regular file of at most `limit` bytes, never blocking on or reading anything else.

    The path is stat'ed before it is opened (opening a FIFO would block, a device such as
    /dev/zero never ends), opened non-blocking, and checked again on the open descriptor (the
    path may have been swapped in between); at most ``limit + 1`` bytes are ever read.

    Parameters
    ----------
    path : str
    limit : int
        The largest size accepted (bytes).

    Returns
    -------
    data : bytes

    Raises
    ------
    NotARegularFile
        Not a regular file, or over `limit` bytes.
    OSError
        The file cannot be opened or read.
    """
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        raise NotARegularFile(f"is {file_kind(st.st_mode)}, not a regular file")
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    fd = os.open(path, flags)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise NotARegularFile(f"is {file_kind(st.st_mode)}, not a regular file")
        too_big = f"over the {limit}-byte limit (a source model is kilobytes to a few megabytes)"
        if st.st_size > limit:
            raise NotARegularFile(f"is {st.st_size} bytes, {too_big}")
        chunks, got = [], 0
        # Up to one byte past the limit: a file that grows while it is read is refused, not read on.
        while got <= limit:
            block = os.read(fd, min(limit + 1 - got, 2**24))
            if not block:
                break
            chunks.append(block)
            got += len(block)
        if got > limit:
            raise NotARegularFile(f"grew past {limit} bytes while it was read, {too_big}")
        return b"".join(chunks)
    finally:
        os.close(fd)


def _reject_constant(name):
    raise ValueError(f"invalid JSON: {name} is not a number in JSON")


_JSON_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"')


def _too_deep(raw, limit=MAX_NESTING):
    """The problem of JSON bytes nested deeper than `limit` (with its line and column), else None.

    Brackets inside strings do not count; the strings are blanked out, keeping every offset.
    """
    if raw.count(b"[") + raw.count(b"{") <= limit:
        return None
    blank = _JSON_STRING.sub(lambda m: b'"' + b"." * (len(m.group()) - 2) + b'"', raw)
    a = np.frombuffer(blank, dtype=np.uint8)
    opens = (a == ord("[")) | (a == ord("{"))
    where = np.flatnonzero(opens | (a == ord("]")) | (a == ord("}")))
    depth = np.cumsum(np.where(opens[where], 1, -1).astype(np.int32))
    over = np.flatnonzero(depth > limit)
    if not len(over):
        return None
    pos = int(where[over[0]])
    start = raw.rfind(b"\n", 0, pos) + 1
    line = raw.count(b"\n", 0, pos) + 1
    column = len(raw[start:pos].decode("utf-8", "replace")) + 1
    return (f"invalid JSON: nested deeper than {limit} levels at line {line} column {column} "
            f"(a source model nests at most 9)")


# The view and pose labels of a drawing (`toon25d export-svg` writes them, `toon25d import` reads
# them back): a view's name is the first word of its layer's label, a pose's the second.
_VIEW_LABEL = "'NAME yaw=Y pitch=P roll=R'"
_POSE_LABEL = "'pose NAME t=T'"
# What a few characters are called in messages; the others by their Unicode name.
_CHARACTER_NAMES = {0x00: "NUL", 0x09: "a tab", 0x0A: "a line break", 0x0D: "a carriage return",
                    0x20: "a space", 0x85: "a next-line break", 0x2028: "a line separator",
                    0x2029: "a paragraph separator"}


def name_problem(name, kind, top_level=True):
    """Why `name` cannot name a model, part, view or pose, or None when it can.

    Every name must come back unchanged from the drawing ``toon25d export-svg`` writes
    (``toon25d import`` of it) and print on one line: it is one line of text that UTF-8 and
    XML can hold (no control characters, line or paragraph separators, lone surrogates,
    U+FFFE or U+FFFF), with no space at either end (a drawing's labels are trimmed). A view's or
    a pose's name is one word of its layer label (``NAME yaw=Y pitch=P roll=R``,
    ``pose NAME t=T``): no spaces; a view's name has no ``=`` (an angle), does not start with
    ``#`` (a layer the importer skips), and in ``views`` is not ``pose`` (a pose group).

    Parameters
    ----------
    name : str
    kind : {"model", "part", "view", "pose"}
    top_level : bool
        For a view: whether it is in the model's ``views`` (rather than a pose's).

    Returns
    -------
    problem : str or None
        What is wrong and what to use instead.
    """
    for k, ch in enumerate(name):
        category = unicodedata.category(ch)
        at = f"{_character(ch)} at character {k + 1}"
        if category == "Cs":
            return f"{name!r} holds {at}, which is not text (UTF-8 cannot encode it): remove it"
        if category in ("Cc", "Zl", "Zp"):
            return f"{name!r} holds {at}: a name is one line of printable text; remove it"
        if ch in "\ufffe\uffff":
            return (f"{name!r} holds {at}, a noncharacter that XML (the drawing toon25d export-svg writes) "
                    f"cannot hold: remove it")
    for end, ch in (("starts", name[:1]), ("ends", name[-1:])):
        if ch.isspace():
            return (f"{name!r} {end} with {_character(ch)}: a name has no space at either end (a drawing's "
                    f"labels are trimmed: toon25d export-svg, then import, would drop it); remove it")
    if kind in ("view", "pose"):
        label = _VIEW_LABEL if kind == "view" else _POSE_LABEL
        space = next((ch for ch in name if ch.isspace()), None)
        if space is not None:
            one_word = "_".join(name.split())
            return (f"{name!r} holds {_character(space)}: a {kind}'s name is one word of its drawing layer's "
                    f"label ({label}); use '_' or '-' instead, e.g. {one_word!r}")
    if kind == "view":
        if "=" in name:
            return (f"{name!r} holds '=': in a drawing layer's label ({_VIEW_LABEL}) KEY=VALUE is an angle; "
                    f"use '-' or '_' instead, e.g. {name.replace('=', '-')!r}")
        if name.startswith("#"):
            return (f"{name!r} starts with '#': a drawing layer labelled '#...' is a note that toon25d import "
                    f"skips; remove the '#', e.g. {name.lstrip('#') or 'view'!r}")
        if top_level and name == "pose":
            return (f"'pose' cannot name a view in 'views': a drawing layer labelled 'pose ...' is a pose group "
                    f"({_POSE_LABEL}); use another name, e.g. 'pose_view'")
    return None


def _character(ch):
    """A character as messages write it: ``a tab (U+0009)``, ``U+00A0 (no-break space)``."""
    code = ord(ch)
    if code in _CHARACTER_NAMES:
        return f"{_CHARACTER_NAMES[code]} (U+{code:04X})"
    category = unicodedata.category(ch)
    if category == "Cs":
        return f"a lone surrogate (U+{code:04X})"
    if category == "Cc":
        return f"the control character U+{code:04X}"
    name = unicodedata.name(ch, "")
    return f"U+{code:04X} ({name.lower()})" if name else f"U+{code:04X}"


def parse_model(data, source=""):
    """Validate a decoded JSON document and build a `Model`.

    Parameters
    ----------
    data : object
        What ``json.load`` returned.
    source : str
        Where it came from, for messages.

    Returns
    -------
    model : Model

    Raises
    ------
    ModelError
    """
    checker = _Checker()
    model = checker.model(data, source)
    if checker.problems:
        raise ModelError(checker.problems, source=source or None)
    return model


def validate_model(data):
    """Every located problem of a decoded document; empty when it is valid.

    Returns
    -------
    problems : list of Problem
    """
    checker = _Checker()
    checker.model(data, "")
    return checker.problems


# Per list, individual problems after this many are summed up in one line, so one bad list
# (a thousand NaN points) does not bury the rest of the report.
_MAX_PER_LIST = 5
# A part counts as drawn mirrored when at least this share of its triangles is clockwise.
_MIRRORED_SHARE = 0.9
# `base_view` was given but is not a name: no view is treated as the base.
_UNKNOWN = object()


class _Invalid(Exception):
    """Stops checking one value; the problem is already recorded."""


class _Parts:
    """What the views' checks need to know of the top-level parts, even when some are invalid.

    Attributes
    ----------
    names : list of str
        Every valid part name, once, in order.
    complete : bool
        Whether every part has a valid name, so a name in a view that is not among them is
        really unknown rather than a part whose own name was wrong.
    meshes : dict
        Part name to its `Part`, or to None where its mesh is invalid.
    """

    def __init__(self):
        self.names, self.complete, self.meshes = [], True, {}


class _Entry:
    """A view's entry for one part, as far as it could be checked; None marks what was invalid."""

    def __init__(self, shape, where, anchor, color, depth, hidden, mirrored=False):
        self.shape, self.where, self.anchor = shape, where, anchor
        self.color, self.depth, self.hidden = color, depth, hidden
        self.mirrored = mirrored  # drawn turned over: every triangle clockwise, on purpose


class _Checker:
    """Records every problem it finds; one bad value stops only the checks that need that value."""

    def __init__(self):
        self.problems = []
        # The whole-mesh-clockwise problems, summed up when every part has one.
        self.mirrored_meshes = []
        # The model's base-view height, once every part's mesh is valid: coordinates are then
        # checked against MAX_HEIGHTS of it.
        self.height = None

    # -- primitives -------------------------------------------------------
    def fail(self, path, message):
        self.note(path, message)
        raise _Invalid

    def note(self, path, message):
        self.problems.append(Problem(path, message))

    def _try(self, fn, *args):
        try:
            return fn(*args)
        except _Invalid:
            return None

    def quiet(self, fn, *args):
        """`fn`'s result, or None, recording nothing: for a value that is checked again elsewhere."""
        start = len(self.problems)
        got = self._try(fn, *args)
        del self.problems[start:]
        return got

    def clean_since(self, start):
        return len(self.problems) == start

    def cap(self, start, path):
        """Keep the first few problems recorded since `start`, and sum up the rest at `path`."""
        extra = len(self.problems) - start - _MAX_PER_LIST
        if extra > 0:
            del self.problems[start + _MAX_PER_LIST:]
            self.note(path, f"and {extra} more problems in this list")

    def obj(self, value, path, allowed, required=(), what="field"):
        """Check that `value` is an object; unknown and missing fields are recorded, not raised."""
        if not isinstance(value, dict):
            self.fail(path, f"expected an object, got {_kind(value)}")
        for key in sorted(set(value) - set(allowed), key=str):
            self.note(_join(path, key), _unknown(what, key, allowed))
        for key in required:
            if key not in value:
                self.note(path, f"missing field '{key}'")
        return value

    def number(self, value, path, limit=None, what="in magnitude"):
        """A finite number as a float; with `limit`, at most that in magnitude."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(path, f"expected a number, got {_kind(value)}")
        if isinstance(value, int) and abs(value) > _MAX_INT:
            self.fail(path, f"number too large: an integer of {len(str(abs(value)))} digits "
                            f"(a float64 holds at most {sys.float_info.max:.3g})")
        if not math.isfinite(value):
            self.fail(path, f"expected a finite number, got {value}")
        if limit is not None and abs(value) > limit:
            self.fail(path, f"expected at most {limit:g} {what}, got {float(value):g}")
        return float(value)

    def string(self, value, path):
        if not isinstance(value, str) or not value:
            self.fail(path, f"expected a non-empty string, got {_kind(value)}")
        return value

    def name(self, value, path, kind, top_level=True):
        """A non-empty string that can name a `kind` (`name_problem`)."""
        name = self.string(value, path)
        problem = name_problem(name, kind, top_level)
        if problem is not None:
            self.fail(path, problem)
        return name

    def list(self, value, path):
        if not isinstance(value, list) or not value:
            self.fail(path, f"expected a non-empty list, got {_kind(value)}")
        return value

    def far(self, points, path, index=None, verb=None):
        """Note where (n, 2) `points` go past `MAX_HEIGHTS` model heights from the origin (what a float32
        file cannot hold within the tolerance); True when they do. `index`: the path names the point
        (``path[k]``); `verb`: the path names what put it there (a transform)."""
        if self.height is None or points is None or not len(points):
            return False
        reach = np.abs(points).max(axis=1)
        k = int(np.argmax(reach))
        ratio = float(reach[k]) / self.height
        if not ratio > MAX_HEIGHTS:
            return False
        x, y = (float(c) for c in points[k])
        where = f"{path}[{k}]" if index else path
        what = f"{verb} vertex {k} to ({x:.6g}, {y:.6g})" if verb else f"({x:.6g}, {y:.6g}) is"
        self.note(where, f"{what} {ratio:.3g} model heights from the origin (the height is {self.height:.6g}): "
                         f"a .glb's float32 rounds it there by up to {100 * ratio * 2.0 ** -24:.3g}% of the height; "
                         f"a model stays within {MAX_HEIGHTS:g} heights of the origin, where that rounding is "
                         f"inside the 0.1% tolerance")
        return True

    def point(self, value, path):
        if not isinstance(value, list) or len(value) != 2:
            self.fail(path, f"expected [x, y], got {_kind(value)}")
        xy = [self._try(self.number, value[k], f"{path}[{k}]") for k in (0, 1)]
        if None in xy:
            raise _Invalid
        if max(abs(xy[0]), abs(xy[1])) > MAX_COORDINATE:
            self.fail(path, f"coordinate too large (over {MAX_COORDINATE:g} in magnitude): {value}")
        return np.array(xy)

    def points(self, value, path, count=None):
        if not isinstance(value, list):
            self.fail(path, f"expected a list of [x, y] points, got {_kind(value)}")
        start = len(self.problems)
        if count is not None and len(value) != count:
            self.note(path, f"expected {count} points, got {len(value)}")
        out = np.empty((len(value), 2))
        for k, p in enumerate(value):
            xy = self._try(self.point, p, f"{path}[{k}]")
            if xy is not None:
                out[k] = xy
        self.cap(start, path)
        if not self.clean_since(start):
            raise _Invalid
        return out

    def color(self, value, path):
        if isinstance(value, str):
            text = value[1:] if value.startswith("#") else None
            if text is None or len(text) not in (6, 8) or any(c not in "0123456789abcdefABCDEF" for c in text):
                self.fail(path, f"expected '#rrggbb' or '#rrggbbaa', got {value!r}")
            rgba = [int(text[i:i + 2], 16) / 255.0 for i in range(0, len(text), 2)]
            return np.array(rgba + [1.0] * (4 - len(rgba)))
        if isinstance(value, list) and len(value) == 4:
            rgba = [self._try(self.number, c, f"{path}[{k}]") for k, c in enumerate(value)]
            if None in rgba:
                raise _Invalid
            rgba = np.array(rgba)
            if np.any(rgba < 0) or np.any(rgba > 1):
                self.fail(path, f"expected components in 0..1, got {value}")
            return rgba
        self.fail(path, f"expected '#rrggbb', '#rrggbbaa' or [r, g, b, a] in 0..1, got {_kind(value)}")

    def rotation(self, value, path):
        self.obj(value, path, {"preset", "yaw", "pitch", "roll", "matrix"})
        kinds = [k for k in ("preset", "matrix") if k in value]
        euler = [k for k in ("yaw", "pitch", "roll") if k in value]
        if len(kinds) + bool(euler) != 1:
            self.fail(path, "expected exactly one of {'preset': NAME}, {'yaw', 'pitch', 'roll'} or {'matrix': 3x3}")
        if "preset" in value:
            name = value["preset"]
            if not isinstance(name, str) or name not in NAMED_VIEWS:
                hint = _did_you_mean(name, NAMED_VIEWS) if isinstance(name, str) else ""
                self.fail(_join(path, "preset"), f"unknown preset {name!r}{hint} (expected one of: {', '.join(NAMED_VIEWS)})")
            return euler_to_matrix(*NAMED_VIEWS[name])
        if "matrix" in value:
            m = value["matrix"]
            mpath = _join(path, "matrix")
            if not isinstance(m, list) or len(m) != 3 or any(not isinstance(r, list) or len(r) != 3 for r in m):
                self.fail(mpath, "expected a 3x3 list of rows")
            R = [[self._try(self.number, x, f"{mpath}[{i}][{k}]") for k, x in enumerate(row)] for i, row in enumerate(m)]
            if any(x is None for row in R for x in row):
                raise _Invalid
            R = np.array(R)
            err = float(rotation_error(R))
            if err > tol.rotation:
                self.fail(mpath, f"not a rotation matrix (||R^T R - I|| or |det R - 1| is {err:.3g}, expected under {tol.rotation:g})")
            return R
        angles = [self._try(self.number, value.get(k, 0.0), _join(path, k)) for k in ("yaw", "pitch", "roll")]
        if None in angles:
            raise _Invalid
        return euler_to_matrix(*angles)

    # -- the document -----------------------------------------------------
    def model(self, data, source):
        if not isinstance(data, dict):
            self.note("", f"expected an object, got {_kind(data)}")
            return None
        self.obj(data, "", _TOP_FIELDS, required=("format", "version", "name", "parts"))
        if "format" in data and data["format"] != FORMAT:
            self.note("format", f"expected {FORMAT!r}, got {data['format']!r}")
        if "version" in data and (data["version"] != VERSION or isinstance(data["version"], bool)):
            self.note("version", f"expected {VERSION}, got {data['version']!r} (this toon25d reads version {VERSION})")
        name = self._try(self.name, data["name"], "name", "model") if "name" in data else None
        alpha = -4.0
        if "alpha" in data:
            alpha = self._try(self.number, data["alpha"], "alpha")
            if alpha is not None and not alpha < 0:
                self.note("alpha", f"expected a negative number (eq. 3 weights near views more), got {alpha:g}")
            elif alpha is not None and alpha < MIN_ALPHA:
                self.note("alpha", f"expected {MIN_ALPHA:g} or more, got {alpha:g}: eq. 3 raises view distances "
                                   f"down to {tol.key_view:g} to this power, which overflows float64 under -51")
        base_view = None
        if "base_view" in data:
            base_view = self._try(self.string, data["base_view"], "base_view")
            base_view = _UNKNOWN if base_view is None else base_view
        has_views, has_poses = "views" in data, "poses" in data
        if has_views == has_poses:
            self.note("", "expected exactly one of 'views' or 'poses'")
        # Without a usable parts list the views are still checked, all but their parts.
        parts = self.parts(data["parts"]) if "parts" in data else None

        poses, loop, duration = None, False, 0.0
        if has_views:
            view_list = self._try(self.list, data["views"], "views")
            if view_list is not None:
                if base_view is None:
                    base_view = _name_of(view_list[0])
                views = self.views(view_list, "views", parts, base_view, base_path="base_view" if "base_view" in data else "views")
                poses = None if views is None else [Pose(name="default", time=0.0, views=views)]
            if not has_poses:
                for key in ("loop", "duration"):
                    if key in data:
                        self.note(key, "only meaningful with 'poses'")
        if has_poses:
            pose_list = self._try(self.list, data["poses"], "poses")
            checked = []
            if pose_list is not None:
                if base_view is None:
                    first_views = pose_list[0].get("views") if isinstance(pose_list[0], dict) else None
                    base_view = _name_of(first_views[0]) if isinstance(first_views, list) and first_views else None
                checked = self.poses(pose_list, parts, base_view)
            loop = data.get("loop", False)
            if not isinstance(loop, bool):
                self.note("loop", f"expected true or false, got {_kind(loop)}")
                loop = False
            times = [t for _, t, _ in checked if t is not None]
            if "duration" in data:
                duration = self._try(self.number, data["duration"], "duration", MAX_TIME, "seconds")
                if duration is not None and loop and times and not duration > times[-1] - times[0]:
                    self.note("duration", f"a looping animation needs a duration over {times[-1] - times[0]:g} (the last pose's time minus the first's), got {duration:g}")
                elif duration is not None and loop and times and not _apart(times[-1] - times[0], duration):
                    self.note("duration", f"{duration:.10g} is too close to the poses' span ({times[-1] - times[0]:.10g}): "
                                          f"a .glb writes them with 9 significant digits, so the duration must be "
                                          f"over the span by at least {TIME_SPACING:g} of it")
                if duration is not None and not loop:
                    self.note("duration", "only meaningful with 'loop': true")
            elif loop and times:
                # Default period: the poses evenly spaced, the last one to the first taking one mean step.
                span = times[-1] - times[0]
                duration = span + (span / (len(times) - 1) if len(times) > 1 else 1.0)
            elif times:
                duration = times[-1] - times[0]
            if not self.problems:
                poses = [Pose(name=n, time=t, views=v) for n, t, v in checked]
        if self.problems:
            return None
        return Model(name=name, alpha=alpha, parts=[parts.meshes[n] for n in parts.names], poses=poses,
                     base_view=base_view, loop=loop, duration=float(duration), posed=has_poses, source=source)

    def parts(self, value):
        """Check the top-level parts; the result is None only where the list itself is unusable."""
        parts_list = self._try(self.list, value, "parts")
        if parts_list is None:
            return None
        out = _Parts()
        labels = _labels(parts_list, "part")
        meshes = []
        for i, p in enumerate(parts_list):
            path = f"parts[{labels[i]}]"
            if self._try(self.obj, p, path, _PART_FIELDS, ("name", "mesh")) is None:
                out.complete = False
                continue
            name = self._try(self.name, p["name"], _join(path, "name"), "part") if "name" in p else None
            if name is None:
                out.complete = False
            elif name in out.meshes:
                self.note(_join(path, "name"), f"duplicate part name {name!r}")
                name = None
            color = self._try(self.color, p.get("color", "#ffffffff"), _join(path, "color"))
            bias = self._try(self.number, p.get("depth_bias", 0.0), _join(path, "depth_bias"), MAX_COORDINATE,
                             "in magnitude (model units)")
            mesh = self._try(self.mesh, p["mesh"], _join(path, "mesh")) if "mesh" in p else None
            line = self._try(self.line, p["line"], _join(path, "line")) if "line" in p else None
            meshes.append((_join(path, "mesh.vertices"), None if mesh is None else mesh[0]))
            if name is not None:
                out.names.append(name)
                out.meshes[name] = None if mesh is None else Part(
                    name=name, color=np.ones(4) if color is None else color, depth_bias=bias or 0.0,
                    vertices=mesh[0], triangles=mesh[1], vertex_colors=mesh[2], line=line)
        # The height is known only when every mesh is: a part left out could be the tallest.
        if meshes and len(meshes) == len(parts_list) and all(v is not None for _, v in meshes):
            ys = np.concatenate([v[:, 1] for _, v in meshes])
            height = float(ys.max() - ys.min())
            self.height = height if height > 0 else None
            for vpath, v in meshes:
                self.far(v, vpath, index=True)
        # A model drawn in screen coordinates has every mesh clockwise: say so once.
        if len(parts_list) >= 2 and len(self.mirrored_meshes) == len(parts_list):
            summed = {id(p) for p in self.mirrored_meshes}
            self.problems = [p for p in self.problems if id(p) not in summed]
            self.note("parts", "every part's mesh is clockwise: was the model drawn with y down "
                               "(SVG/screen coordinates) or flipped? Source models use y up")
        return out

    def line(self, value, path):
        """A part's ``line`` record (line art: what export-svg writes back as a stroke), as a dict."""
        self.obj(value, path, _LINE_FIELDS, required=("width",))
        out = {"width": self.number(value["width"], _join(path, "width"), MAX_COORDINATE, "(model units)")}
        if not out["width"] > 0:
            self.fail(_join(path, "width"), f"expected a positive width, got {out['width']}")
        if "of" in value:
            out["of"] = self.string(value["of"], _join(path, "of"))
        for key, allowed, default in (("join", _LINE_JOINS, "miter"), ("cap", _LINE_CAPS, "butt")):
            got = value.get(key, default)
            if got not in allowed:
                self.fail(_join(path, key), f"expected one of {', '.join(allowed)}, got {got!r}")
            out[key] = got
        out["miter_limit"] = self.number(value.get("miter_limit", 4.0), _join(path, "miter_limit"), 1e6, "")
        for key, kind in (("closed", bool), ("samples", int)):
            if key in value:
                items = value[key]
                if not isinstance(items, list) or not all(isinstance(v, kind) and not (kind is int and
                                                                                  isinstance(v, bool))
                                                          for v in items):
                    self.fail(_join(path, key), f"expected a list of {kind.__name__}s, got {_kind(items)}")
                out[key] = list(items)
        return out

    def mesh(self, value, path):
        start = len(self.problems)
        self.obj(value, path, _MESH_FIELDS, required=("vertices", "triangles"))
        vpath, tpath = _join(path, "vertices"), _join(path, "triangles")
        vertices = self._try(self.points, value["vertices"], vpath) if "vertices" in value else None
        if vertices is not None and len(vertices) < 3:
            self.note(vpath, f"expected at least 3 points, got {len(vertices)}")
            vertices = None
        # Without the vertices the triangles' indices cannot be checked, only their form.
        n = None if vertices is None else len(vertices)
        triangles = self._try(self.triangles, value["triangles"], tpath, n) if "triangles" in value else None
        if vertices is not None and triangles is not None:
            self.base_orientation(vertices, triangles, tpath)
        colors = self._try(self.vertex_colors, value["colors"], _join(path, "colors"), n) if "colors" in value \
            else None
        if not self.clean_since(start):
            raise _Invalid
        return vertices, triangles, colors

    def vertex_colors(self, value, path, n):
        """A mesh's ``colors``: one color a vertex (as a part's color is written), as (n, 4) sRGB straight alpha."""
        if not isinstance(value, list):
            self.fail(path, f"expected a list of colors, one a vertex, got {_kind(value)}")
        if n is not None and len(value) != n:
            self.fail(path, f"expected {n} colors (one a vertex of mesh.vertices), got {len(value)}")
        start = len(self.problems)
        out = np.ones((len(value), 4))
        for k, c in enumerate(value):
            rgba = self._try(self.color, c, f"{path}[{k}]")
            if rgba is not None:
                out[k] = rgba
        self.cap(start, path)
        if not self.clean_since(start):
            raise _Invalid
        return out

    def triangles(self, value, path, n):
        if not isinstance(value, list) or not value:
            self.fail(path, f"expected a non-empty list of [i, j, k], got {_kind(value)}")
        start = len(self.problems)
        out = np.zeros((len(value), 3), dtype=np.int64)
        for k, t in enumerate(value):
            if not isinstance(t, list) or len(t) != 3 or any(isinstance(i, bool) or not isinstance(i, int) for i in t):
                self.note(f"{path}[{k}]", f"expected three vertex indices, got {t!r}")
            elif n is not None and any(i < 0 or i >= n for i in t):
                self.note(f"{path}[{k}]", f"vertex index out of range 0..{n - 1}: {t}")
            elif len(set(t)) != 3:
                self.note(f"{path}[{k}]", f"repeats a vertex: {t}")
            else:
                out[k] = t
        if self.clean_since(start):
            self.repeated_triangles(out, path)
        self.cap(start, path)
        if not self.clean_since(start):
            raise _Invalid
        if n is not None:
            used = np.zeros(n, dtype=bool)
            used[out.ravel()] = True
            unused = np.flatnonzero(~used)
            if len(unused) == 1:
                self.fail(path, f"vertex {int(unused[0])} is in no triangle (every vertex must be)")
            if len(unused):
                self.fail(path, f"vertices {_some(unused)} are in no triangle (every vertex must be)")
        return out

    def repeated_triangles(self, triangles, path):
        """Note every triangle on the same three vertices as an earlier one (in any order: a copy,
        rotated or turned over); the mesh would hold the same area twice."""
        corners = np.sort(triangles, axis=1)
        _, first, group = np.unique(corners, axis=0, return_index=True, return_inverse=True)
        original = first[group.ravel()]
        for k in np.flatnonzero(original != np.arange(len(triangles))):
            self.note(f"{path}[{k}]", f"the same triangle as triangles[{original[k]}] "
                                      f"({triangles[k].tolist()} and {triangles[original[k]].tolist()}): "
                                      f"give each triangle once")

    def base_orientation(self, vertices, triangles, path):
        areas = triangle_signed_areas(vertices, triangles)
        extent = np.ptp(vertices, axis=0)
        floor = tol.degenerate_area * float(extent @ extent)
        degenerate = np.abs(areas) <= floor
        clockwise = (areas < 0) & ~degenerate
        start = len(self.problems)
        for k in np.flatnonzero(degenerate):
            self.note(f"{path}[{k}]", f"degenerate triangle (area {areas[k]:.3g})")
        if clockwise.sum() >= _MIRRORED_SHARE * len(areas):
            self.note(path, f"{_share(clockwise)}: drawn with y pointing down (SVG/screen coordinates) "
                            "or flipped left-right? Source models use y up, triangles counter-clockwise")
            self.mirrored_meshes.append(self.problems[-1])
        else:
            for k in np.flatnonzero(clockwise):
                self.note(f"{path}[{k}]", "clockwise in the base view (triangles must be counter-clockwise)")
        self.cap(start, path)

    def poses(self, pose_list, parts, base_view):
        """Check every pose; returns (name, time, views) for each pose that is an object."""
        out, last, seen = [], None, set()
        labels = _labels(pose_list, "pose")
        for i, p in enumerate(pose_list):
            path = f"poses[{labels[i]}]"
            if self._try(self.obj, p, path, _POSE_FIELDS, ("name", "time", "views")) is None:
                continue
            name = self._try(self.name, p["name"], _join(path, "name"), "pose") if "name" in p else None
            if name is not None and name in seen:
                self.note(_join(path, "name"), f"duplicate pose name {name!r}")
            seen.add(name)
            time = self._try(self.number, p["time"], _join(path, "time"), MAX_TIME, "seconds in magnitude") \
                if "time" in p else None
            if time is not None:
                if last is not None and not time > last:
                    self.note(_join(path, "time"), f"pose times must increase: {time:g} after {last:g}")
                elif last is not None and not _apart(last, time):
                    self.note(_join(path, "time"), f"{time:.10g} is only {time - last:.3g} after the pose before: "
                                                   f"a .glb writes times with 9 significant digits, so poses must be "
                                                   f"at least {TIME_SPACING:g} of their time apart")
                last = time if last is None else max(last, time)
            views = None
            vpath = _join(path, "views")
            view_list = self._try(self.list, p["views"], vpath) if "views" in p else None
            if view_list is not None:
                views = self.views(view_list, vpath, parts, base_view, first_pose=(i == 0), in_pose=True)
            out.append((name, time, views))
        return out

    def views(self, view_list, vpath, parts, base_view, first_pose=True, base_path=None, in_pose=False):
        """Check one list of key views; returns the views, or None when anything so far is wrong.

        `base_view` is the base view's name (None: the first view; `_UNKNOWN`: no view is the
        base); a name that is missing is reported at `base_path` (default `vpath`). `in_pose`:
        the views are a pose's (where a view may be named 'pose').
        """
        names = [_name_of(v) for v in view_list]
        base_index = None
        if base_view is None:
            base_index = 0
        elif base_view is not _UNKNOWN:
            if base_view in names:
                base_index = names.index(base_view)
            else:
                known = [n for n in names if n is not None and name_problem(n, "view", not in_pose) is None]
                self.note(base_path or vpath, f"no view named {base_view!r}{_did_you_mean(base_view, known)} "
                                              f"(views: {', '.join(known)})")
        labels = _labels(view_list, "view", not in_pose)
        raw, seen = [], set()
        for j, v in enumerate(view_list):
            path = f"{vpath}[{labels[j]}]"
            if self._try(self.obj, v, path, _VIEW_FIELDS, ("name", "rotation", "parts")) is None:
                raw.append(None)
                continue
            name = self._try(self.name, v["name"], _join(path, "name"), "view", not in_pose) \
                if "name" in v else None
            if name is not None and name in seen:
                self.note(_join(path, "name"), f"duplicate view name {name!r}")
            seen.add(name)
            # A bad rotation leaves out only the same-rotation check: the parts are still checked.
            R = self._try(self.rotation, v["rotation"], _join(path, "rotation")) if "rotation" in v else None
            entries = self._try(self.part_map, v["parts"], _join(path, "parts"), parts) if "parts" in v else None
            raw.append((name, R, entries, path))
        for a in range(len(raw)):
            for b in range(a):
                if raw[a] and raw[b] and raw[a][1] is not None and raw[b][1] is not None \
                        and np.linalg.norm(raw[a][1] - raw[b][1]) < tol.same_rotation:
                    other = repr(raw[b][0]) if raw[b][0] is not None else raw[b][3]
                    self.note(_join(raw[a][3], "rotation"), f"same rotation as view {other} (key views must differ)")
        if parts is None:
            return None

        # The base anchors: transforms in every view are applied about them.
        base_entries = raw[base_index][2] if base_index is not None and raw[base_index] else None
        base_anchor = {}
        for pname in parts.names:
            part = parts.meshes[pname]
            if part is None:
                continue
            entry = (base_entries or {}).get(pname)
            anchor = None
            if isinstance(entry, dict) and "anchor" in entry:
                # Reported where the base view's entry is checked.
                anchor = self.quiet(self.point, entry["anchor"], "")
            base_anchor[pname] = area_centroid(part.vertices, part.triangles) if anchor is None else anchor

        checked = []
        depth_given = {}
        for j, r in enumerate(raw):
            got = {}
            checked.append(got)
            if r is None or r[2] is None:
                continue
            name, R, entries, path = r
            is_base = first_pose and j == base_index
            for pname in parts.names:
                if pname in entries:
                    epath = _join(path, f"parts.{pname}")
                    e = self._try(self.entry, entries[pname], epath, parts.meshes[pname], base_anchor.get(pname), is_base)
                    if e is not None:
                        got[pname] = e
                        depth_given.setdefault(pname, []).append(("depth" in entries[pname], epath))
            if not is_base:
                self.orientation(path, parts, got)
        for part_name, flags in depth_given.items():
            given = [f for f, _ in flags]
            if any(given) and not all(given):
                missing = next(p for f, p in flags if not f)
                self.note(_join(missing, "depth"), f"part {part_name!r} gives 'depth' in some views, so every view must give it")
        if self.problems:
            return None

        views = []
        for (name, R, _, _), got in zip(raw, checked):
            meshes = [parts.meshes[n] for n in parts.names]
            entries = [got[n] for n in parts.names]
            colors = np.array([p.color if e.color is None else e.color for p, e in zip(meshes, entries)])
            hidden = np.array([e.hidden for e in entries], dtype=bool)
            colors[hidden, 3] = 0.0
            yaw, pitch, roll = matrix_to_euler(R)
            views.append(KeyView(
                name=name, rotation=R, yaw=yaw, pitch=pitch, roll=roll, shapes=[e.shape for e in entries],
                anchors=np.array([area_centroid(e.shape, p.triangles) if e.anchor is None else e.anchor
                                  for p, e in zip(meshes, entries)]),
                colors=colors, depths=np.array([np.nan if e.depth is None else e.depth for e in entries]),
                line_widths=np.array([np.nan if getattr(e, "line_width", None) is None else e.line_width
                                      for e in entries]),
                depth_offsets=np.array([getattr(e, "depth_offset", None) or 0.0 for e in entries]),
                hidden=hidden))
        return views

    def part_map(self, value, path, parts):
        """A view's ``parts``: an entry for every part, and only for parts."""
        if not isinstance(value, dict):
            self.fail(path, f"expected an object, got {_kind(value)}")
        if parts is None:
            return value
        # Names that match no part are only reported when every part's own name is valid.
        allowed = parts.names if parts.complete else set(value) | set(parts.names)
        self.obj(value, path, allowed, what="part name")
        for pname in parts.names:
            if pname not in value:
                self.note(path, f"missing part '{pname}' (every view needs an entry for every part: "
                                "{} keeps the base shape)")
        return value

    def entry(self, entry, path, part, base_anchor, is_base):
        """Check one part's entry in one view; `part` is None where the part's mesh is invalid."""
        self.obj(entry, path, _ENTRY_FIELDS)
        n = None if part is None else len(part.vertices)
        has_v, has_t = "vertices" in entry, "transform" in entry
        if has_v and has_t:
            self.note(path, "give either 'vertices' or 'transform', not both")
        where = _join(path, "vertices" if has_v else "transform")
        shape = None
        if has_v:
            shape = self._try(self.points, entry["vertices"], _join(path, "vertices"), n)
            self.far(shape, _join(path, "vertices"), index=True)
        if has_t:
            shape = self._try(self.transform, entry["transform"], _join(path, "transform"), part, base_anchor)
        if has_v and has_t or part is None:
            shape = None
        elif not has_v and not has_t:
            shape = part.vertices.copy()
        if is_base and shape is not None and not np.array_equal(shape, part.vertices):
            self.note(where, "the base view's shape is the part's mesh (parts[].mesh); leave this out")
        anchor = self._try(self.point, entry["anchor"], _join(path, "anchor")) if "anchor" in entry else None
        if anchor is not None:
            self.far(anchor[None], _join(path, "anchor"))
        color = self._try(self.color, entry["color"], _join(path, "color")) if "color" in entry else None
        depth = self._try(self.number, entry["depth"], _join(path, "depth"), MAX_COORDINATE,
                          "in magnitude (model units)") if "depth" in entry else None
        offset = self._try(self.number, entry["depth_offset"], _join(path, "depth_offset"), MAX_COORDINATE,
                           "in magnitude (model units)") if "depth_offset" in entry else None
        width = self._try(self.number, entry["line_width"], _join(path, "line_width"), MAX_COORDINATE,
                          "(model units)") if "line_width" in entry else None
        hide = entry.get("hidden", False)
        if not isinstance(hide, bool):
            self.note(_join(path, "hidden"), f"expected true or false, got {_kind(hide)}")
            hide = False
        mirrored = entry.get("mirrored", False)
        if not isinstance(mirrored, bool):
            self.note(_join(path, "mirrored"), f"expected true or false, got {_kind(mirrored)}")
            mirrored = False
        if mirrored and is_base:
            self.note(_join(path, "mirrored"), "the base view's shape is the part's mesh, never mirrored; leave this out")
            mirrored = False
        e = _Entry(shape, where, anchor, color, depth, hide, mirrored)
        e.line_width, e.depth_offset = width, offset
        return e

    def orientation(self, path, parts, got):
        """Report flipped triangles of one non-base view: per triangle, per part, or for the whole view."""
        flips = {}
        for pname, e in got.items():
            part = parts.meshes[pname]
            if e.shape is None or part is None:
                continue
            areas = triangle_signed_areas(e.shape, part.triangles)
            if e.mirrored:
                # Turned over on purpose: every triangle must be clockwise, none left as drawn.
                unturned = np.flatnonzero(areas >= 0)
                if len(unturned):
                    k = unturned[0]
                    more = f", and {len(unturned) - 1} more: {_some(unturned[1:])}" if len(unturned) > 1 else ""
                    self.note(e.where, f"the shape is marked mirrored but triangle {k} "
                                       f"{part.triangles[k].tolist()} is not (a mirrored shape has every triangle "
                                       f"clockwise){more}")
                continue
            clockwise = areas < 0
            flips[pname] = (np.flatnonzero(areas <= 0), clockwise.sum() >= _MIRRORED_SHARE * len(areas), clockwise)
        # A view drawn in screen coordinates mirrors every part: say so once, not once per part.
        if len(parts.names) >= 2 and len(flips) == len(parts.names) and all(m for _, m, _ in flips.values()):
            self.note(path, "every part is mirrored in this view: was it drawn with y down "
                            "(SVG/screen coordinates) or flipped? Source models use y up")
            return
        for pname, (flipped, mirrored, clockwise) in flips.items():
            where = got[pname].where
            if mirrored:
                self.note(where, f"the whole shape is mirrored ({_share(clockwise)}): "
                                 "drawn flipped left-right or with y pointing down?")
            elif len(flipped):
                k = flipped[0]
                more = f", and {len(flipped) - 1} more: {_some(flipped[1:])}" if len(flipped) > 1 else ""
                tri = parts.meshes[pname].triangles[k].tolist()
                self.note(where, f"triangle {k} {tri} is flipped in this view (det <= 0){more}")

    def transform(self, value, path, part, anchor):
        """The shape `value` makes of `part`; with `part` None only the fields are checked."""
        self.obj(value, path, _TRANSFORM_FIELDS)
        start = len(self.problems)
        t = self._try(self.point, value.get("translate", [0.0, 0.0]), _join(path, "translate"))
        angle = self._try(self.number, value.get("rotate", 0.0), _join(path, "rotate"))
        s = value.get("scale", 1.0)
        scale = None
        if isinstance(s, list):
            if len(s) != 2:
                self.note(_join(path, "scale"), f"expected a number or [sx, sy], got a list of {len(s)}")
            else:
                scale = [self._try(self.number, s[k], _join(path, f"scale[{k}]")) for k in (0, 1)]
                scale = None if None in scale else np.array(scale)
        else:
            scale = self._try(self.number, s, _join(path, "scale"))
            scale = None if scale is None else np.full(2, scale)
        if scale is not None and np.any(scale == 0):
            self.note(_join(path, "scale"), "a zero scale collapses the part")
        if not self.clean_since(start) or part is None or anchor is None:
            raise _Invalid
        c, s_ = math.cos(math.radians(angle)), math.sin(math.radians(angle))
        rot = np.array([[c, -s_], [s_, c]])
        # Scale, then rotate, then translate, about the base anchor.
        with np.errstate(over="ignore", invalid="ignore"):
            shape = anchor + t + ((part.vertices - anchor) * scale) @ rot.T
        # Each number may be in range while the shape they make is not (eq. 5 would overflow).
        if not np.all(np.abs(shape) <= MAX_COORDINATE):
            self.fail(path, f"moves the shape too far (coordinates over {MAX_COORDINATE:g} in magnitude)")
        self.far(shape, path, verb="moves")
        return shape


def _apart(a, b):
    """Whether b is far enough over a to stay over it when both are written with 9 significant digits."""
    return b - a > TIME_SPACING * max(abs(a), abs(b))


def _join(path, key):
    return f"{path}.{key}" if path else str(key)


def _name_of(item):
    """An item's ``name`` when it is a non-empty string, else None."""
    name = item.get("name") if isinstance(item, dict) else None
    return name if isinstance(name, str) and name else None


def _labels(items, kind, top_level=True):
    """How each item of a named list is written in paths: its name, or its index.

    The index stands in where the name is missing, duplicated, would be misread in a path
    (all digits, brackets, control characters, surrounding spaces), or cannot name a `kind`
    (`name_problem`: the problem is then reported at ``LIST[INDEX].name``).
    """
    names = [_name_of(item) for item in items]
    count = {}
    for name in names:
        count[name] = count.get(name, 0) + 1
    return [name if name is not None and count[name] == 1 and not name.isdigit() and name.isprintable()
            and name == name.strip() and "[" not in name and "]" not in name
            and name_problem(name, kind, top_level) is None else str(i)
            for i, name in enumerate(names)]


def _did_you_mean(word, choices):
    """``"; did you mean 'x'?"`` for the closest of `choices` to `word`, or "" when none is close."""
    choices = [c for c in choices if isinstance(c, str)]
    lower = {c.lower(): c for c in choices}
    close = difflib.get_close_matches(str(word).lower(), list(lower), n=1, cutoff=0.6)
    return f"; did you mean {lower[close[0]]!r}?" if close else ""


def _unknown(what, word, allowed):
    return f"unknown {what}{_did_you_mean(word, allowed)} (expected one of: {', '.join(sorted(map(str, allowed)))})"


def _share(clockwise):
    n, k = len(clockwise), int(clockwise.sum())
    return "every triangle is clockwise" if k == n else f"{k} of {n} triangles are clockwise"


def _some(indices, most=10):
    """A few indices, comma separated, then how many more."""
    shown = ", ".join(str(int(i)) for i in indices[:most])
    return shown + (f" (and {len(indices) - most} more)" if len(indices) > most else "")


def _kind(value):
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return f"the number {value}"
    if isinstance(value, str):
        return f"the string {value!r}" if len(value) < 40 else "a string"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__
