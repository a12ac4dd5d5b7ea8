"""What may name a model, part, view or pose, and how a JSON path writes each item of a named list.

A name must survive the drawing round trip (``toon25d export-svg`` then ``toon25d import``)
and print on one line; paths name items by their name where it is unique and readable, by
their index otherwise.
"""
import unicodedata

# The view and pose labels of a drawing (`toon25d export-svg` writes them, `toon25d import` reads
# them back): a view's name is the first word of its layer's label, a pose's the second.
_VIEW_LABEL = "'NAME yaw=Y pitch=P roll=R'"
_POSE_LABEL = "'pose NAME t=T'"
# What a few characters are called in messages; the others by their Unicode name.
_CHARACTER_NAMES = {0x00: "NUL", 0x09: "a tab", 0x0A: "a line break", 0x0D: "a carriage return",
                    0x20: "a space", 0x85: "a next-line break", 0x2028: "a line separator",
                    0x2029: "a paragraph separator"}


def name_problem(name: str, kind: str, top_level: bool = True) -> str | None:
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


def name_of(item: object) -> str | None:
    """An item's ``name`` when it is a non-empty string, else None."""
    name = item.get("name") if isinstance(item, dict) else None
    return name if isinstance(name, str) and name else None


def path_labels(items: list, kind: str, top_level: bool = True) -> list[str]:
    """How each item of a named list is written in paths: its name, or its index.

    The index stands in where the name is missing, duplicated, would be misread in a path
    (all digits, brackets, control characters, surrounding spaces), or cannot name a `kind`
    (`name_problem`: the problem is then reported at ``LIST[INDEX].name``).
    """
    names = [name_of(item) for item in items]
    count = {}
    for name in names:
        count[name] = count.get(name, 0) + 1
    return [name if name is not None and count[name] == 1 and not name.isdigit() and name.isprintable()
            and name == name.strip() and "[" not in name and "]" not in name
            and name_problem(name, kind, top_level) is None else str(i)
            for i, name in enumerate(names)]
