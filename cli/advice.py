"""Advice in terms of command-line flags, from the library's error codes.

The library's errors say what is wrong and carry a ``code`` (and data); only the command line
knows its flags, so only it turns a code into "--step 15", "--refine off" or "--edge 12".
"""
from dataclasses import replace


def _import_hint(hint):
    """Advice that puts `hint` (a function of the data) in place of the library's own hint."""
    return lambda data: {"hint": hint(data)}


def _mirror_where(data):
    return f"--mirror {data['src']}:{data['dst']}" + (f" (pose {data['pose']!r})" if data.get("pose") else "")


def _bake_memory(data):
    """A bake over the memory limit (`toon25d.exporter.bake_limits`): the grid's flags, and the refinement's."""
    hint = data["hint"]
    if data["by_grid"]:
        hint = f"a coarser --step than {data['step']:g}{', --roll off' if data['roll_axis'] else ''} or fewer vertices lowers it"
    return {"hint": hint, "refine_hint": "--refine off drops them"}


# Code -> function(data) -> {"hint": text in place of data["hint"] (or another key: in place of that
# data text), "where": the problem's place}.
ADVICE = {
    "too-much-memory": _bake_memory,
    "too-many-cells": lambda d: {"hint": "a coarser --step" + (" or --roll off" if d["roll_axis"] else "") + " lowers it"},
    "mesh.edge_length": _import_hint(lambda d: f"a longer edge length: --edge {d['edge']} or more"),
    "import.model_vertices": _import_hint(lambda d: "a longer edge length with --edge, or fewer parts or views"),
    "import.mirror_unpaired": _import_hint(lambda d: f"draw a {d['dst']!r} layer, or --mirror {d['src']}:{d['dst']} "
                                                     "to mirror anyway"),
    "import.mirrored_side": _import_hint(lambda d: f"draw a {d['dst']!r} layer to draw it yourself, or --mirror none"),
    "import.stacked_as_drawn": _import_hint(lambda d: "--depth anchors stacks by the anchors alone"),
    "import.mirror_source": lambda d: {"where": _mirror_where(d)},
    "import.mirror_target": lambda d: {"where": _mirror_where(d), "hint": "delete its layer, or leave out --mirror"},
}


def advised(item):
    """A problem or warning as the command line says it: its hint (and place) in terms of its flags.

    Parameters
    ----------
    item : DrawingProblem, or str (a warning, a `DrawingWarning` where it has a code)
        Its ``code`` picks the advice; its ``data["hint"]`` is the library's hint, which the advice
        replaces (the last place it occurs in the message).

    Returns
    -------
    item : the same type
        Unchanged where its code has no advice.
    """
    code = getattr(item, "code", "")
    rule = ADVICE.get(code)
    if rule is None:
        return item
    data = item.data
    words = rule(data)
    message = str(item) if isinstance(item, str) else item.message
    for key, text in words.items():
        if key != "where" and data.get(key):
            at = message.rfind(data[key])
            if at >= 0:
                message = message[:at] + text + message[at + len(data[key]):]
    if isinstance(item, str):
        return message
    changes = {"message": message}
    if "where" in words:
        changes["where"] = words["where"]
    return replace(item, **changes)
