"""Reading and validating the source model format, version 1 (docs/source-format.md).

Every problem is collected with its JSON path (``views[right].parts.ear_l.vertices``)
before anything is raised, so one run reports everything that is wrong: a bad value stops
only the checks that need it. Views, poses and parts are written by name where they have a
unique one, by index otherwise; unknown names get the closest known one as a hint. Each
problem has a code (`errors.PROBLEM_CODES`) for code that reacts to it.

The rules live per section: `json_file` (reading the bytes), `json_checks` (typed, located
JSON values), `value_checks` (the format's value types), `part_checks` (``parts``),
`view_checks` (``views`` and ``poses``), `model_names` and `model_limits`; this module
holds the top level and the entry points.
"""
import json
import os

from .errors import ModelError, Problem
from .json_checks import kind_of
from .json_file import MAX_FILE_BYTES, MAX_NESTING, NotARegularFile, read_regular_file, reject_constant, too_deep
from .model import Model, Pose
from .model_limits import MAX_TIME, MIN_ALPHA, TIME_SPACING, times_apart
from .model_names import name_of
from .part_checks import PartChecks
from .tol import tol
from .view_checks import UNKNOWN_BASE, ViewChecks

FORMAT = "toon25d/model"
VERSION = 1

_TOP_FIELDS = {"format", "version", "name", "base_view", "alpha", "parts", "views", "poses", "loop", "duration"}


def read_model(path: str | os.PathLike) -> Model:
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
        raise ModelError([Problem("", f"cannot read file: {e.strerror or e}", "unreadable-file")], source=path) from None
    except NotARegularFile as e:
        raise ModelError([Problem("", str(e), "unreadable-file")], source=path) from None
    deep = too_deep(raw)
    if deep is not None:
        raise ModelError([Problem("", deep, "invalid-json")], source=path)
    try:
        data = json.loads(raw.decode("utf-8"), parse_constant=reject_constant)
    except RecursionError:
        # Not expected past `too_deep`; kept so that no nesting can crash the reader.
        message = f"invalid JSON: nested too deeply (at most {MAX_NESTING} levels)"
        raise ModelError([Problem("", message, "invalid-json")], source=path) from None
    except UnicodeDecodeError as e:
        raise ModelError([Problem("", f"not UTF-8 text (byte {e.start})", "invalid-json")], source=path) from None
    except json.JSONDecodeError as e:
        message = f"invalid JSON at line {e.lineno} column {e.colno}: {e.msg}"
        raise ModelError([Problem("", message, "invalid-json")], source=path) from None
    except ValueError as e:
        raise ModelError([Problem("", str(e), "invalid-json")], source=path) from None
    return parse_model(data, source=path)


def parse_model(data: object, source: str = "") -> Model:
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


def validate_model(data: object) -> list[Problem]:
    """Every located problem of a decoded document; empty when it is valid.

    Returns
    -------
    problems : list of Problem
    """
    checker = _Checker()
    checker.model(data, "")
    return checker.problems


class _Checker(PartChecks, ViewChecks):
    """The whole document: its top-level fields, then its parts and its views or poses."""

    def model(self, data, source):
        if not isinstance(data, dict):
            self.note("", f"expected an object, got {kind_of(data)}", "wrong-type")
            return None
        self.obj(data, "", _TOP_FIELDS, required=("format", "version", "name", "parts"))
        if "format" in data and data["format"] != FORMAT:
            self.note("format", f"expected {FORMAT!r}, got {data['format']!r}", "not-a-model")
        if "version" in data and (data["version"] != VERSION or isinstance(data["version"], bool)):
            self.note("version", f"expected {VERSION}, got {data['version']!r} (this toon25d reads version {VERSION})",
                      "unsupported-version")
        name = self._try(self.name, data["name"], "name", "model") if "name" in data else None
        alpha = -4.0
        if "alpha" in data:
            alpha = self._try(self.number, data["alpha"], "alpha")
            if alpha is not None and not alpha < 0:
                self.note("alpha", f"expected a negative number (eq. 3 weights near views more), got {alpha:g}", "out-of-range")
            elif alpha is not None and alpha < MIN_ALPHA:
                self.note("alpha", f"expected {MIN_ALPHA:g} or more, got {alpha:g}: eq. 3 raises view distances "
                                   f"down to {tol.key_view:g} to this power, which overflows float64 under -51", "out-of-range")
        base_view = None
        if "base_view" in data:
            base_view = self._try(self.string, data["base_view"], "base_view")
            base_view = UNKNOWN_BASE if base_view is None else base_view
        has_views, has_poses = "views" in data, "poses" in data
        if has_views == has_poses:
            self.note("", "expected exactly one of 'views' or 'poses'", "conflicting-keys")
        # Without a usable parts list the views are still checked, all but their parts.
        parts = self.parts(data["parts"]) if "parts" in data else None

        poses, loop, duration = None, False, 0.0
        if has_views:
            view_list = self._try(self.list, data["views"], "views")
            if view_list is not None:
                if base_view is None:
                    base_view = name_of(view_list[0])
                views = self.views(view_list, "views", parts, base_view,
                                   base_path="base_view" if "base_view" in data else "views")
                poses = None if views is None else [Pose(name="default", time=0.0, views=views)]
            if not has_poses:
                for key in ("loop", "duration"):
                    if key in data:
                        self.note(key, "only meaningful with 'poses'", "unused-key")
        if has_poses:
            pose_list = self._try(self.list, data["poses"], "poses")
            checked = []
            if pose_list is not None:
                if base_view is None:
                    first_views = pose_list[0].get("views") if isinstance(pose_list[0], dict) else None
                    base_view = name_of(first_views[0]) if isinstance(first_views, list) and first_views else None
                checked = self.poses(pose_list, parts, base_view)
            loop = data.get("loop", False)
            if not isinstance(loop, bool):
                self.note("loop", f"expected true or false, got {kind_of(loop)}", "wrong-type")
                loop = False
            times = [t for _, t, _ in checked if t is not None]
            if "duration" in data:
                duration = self._try(self.number, data["duration"], "duration", MAX_TIME, "seconds")
                if duration is not None and loop and times and not duration > times[-1] - times[0]:
                    self.note("duration", f"a looping animation needs a duration over {times[-1] - times[0]:g} "
                                          f"(the last pose's time minus the first's), got {duration:g}", "duration-too-short")
                elif duration is not None and loop and times and not times_apart(times[-1] - times[0], duration):
                    self.note("duration", f"{duration:.10g} is too close to the poses' span ({times[-1] - times[0]:.10g}): "
                                          f"a .glb writes them with 9 significant digits, so the duration must be "
                                          f"over the span by at least {TIME_SPACING:g} of it", "times-too-close")
                if duration is not None and not loop:
                    self.note("duration", "only meaningful with 'loop': true", "unused-key")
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
