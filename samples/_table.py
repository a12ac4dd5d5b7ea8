"""The table of samples in the top-level README, computed from the files.

``samples_table()`` reads every ``samples/*.toon.json`` (counts) and the first
line of its ``make_<name>.py`` docstring (who it is and what it shows);
``update_readme()`` puts the table, and a few contact sheets, between the
``<!-- samples:begin -->`` and ``<!-- samples:end -->`` lines of README.md.
"""
import ast
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
BEGIN = "<!-- samples:begin -->"
END = "<!-- samples:end -->"
README = os.path.join(REPO, "README.md")
# Sheets shown under the table (all are in docs/sheets/).
SHOWN_SHEETS = ("mouse", "parade", "robot", "ghost")


def sample_names(folder=HERE):
    """Names of the samples in a folder, smallest (fewest parts, then triangles) first.

    Returns
    -------
    names : list of str
    """
    names = [f[: -len(".toon.json")] for f in os.listdir(folder) if f.endswith(".toon.json")]
    def size(name):
        s = sample_stats(os.path.join(folder, f"{name}.toon.json"))
        return s["parts"], s["triangles"], name
    return sorted(names, key=size)


def sample_stats(path):
    """Counts of one model file.

    Returns
    -------
    stats : dict
        ``parts``, ``key_views`` (all poses together), ``poses`` (1 for a
        model without poses), ``triangles`` (all parts), ``max_part_triangles``.
    """
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    poses = doc["poses"] if "poses" in doc else [{"views": doc["views"]}]
    triangles = [len(p["mesh"]["triangles"]) for p in doc["parts"]]
    return {"parts": len(doc["parts"]), "key_views": sum(len(p["views"]) for p in poses),
            "poses": len(poses), "triangles": sum(triangles), "max_part_triangles": max(triangles)}


def sample_feature(name, folder=HERE):
    """(character, feature) from the first docstring line of ``make_<name>.py``: "Character: feature."."""
    with open(os.path.join(folder, f"make_{name}.py"), encoding="utf-8") as f:
        doc = ast.get_docstring(ast.parse(f.read())) or ""
    first = doc.split("\n")[0].rstrip(".")
    who, _, what = first.partition(": ")
    return who, what


def samples_table(folder=HERE):
    """A markdown table of the samples: sample, parts, key views, poses, triangles, feature.

    Returns
    -------
    table : str
        Lines joined by newlines, no trailing newline.
    """
    lines = ["| sample | parts | key views | poses | triangles | feature |",
             "| --- | ---: | ---: | ---: | ---: | --- |"]
    for name in sample_names(folder):
        s = sample_stats(os.path.join(folder, f"{name}.toon.json"))
        who, what = sample_feature(name, folder)
        poses = str(s["poses"]) if s["poses"] > 1 else "-"
        key_views = " + ".join([str(s["key_views"] // s["poses"])] * s["poses"]) if s["poses"] > 1 else str(s["key_views"])
        lines.append(f"| [`{name}`](samples/{name}.toon.json) ({who}) | {s['parts']} | {key_views} | {poses} | "
                     f"{s['triangles']:,} | {what} |")
    return "\n".join(lines)


def readme_block(folder=HERE):
    """What goes between the README's markers (without the marker lines).

    Returns
    -------
    block : str
    """
    sheets = "\n\n".join(f"![{n} contact sheet](docs/sheets/{n}.png)" for n in SHOWN_SHEETS)
    return "\n".join([
        "",
        "Source models in `samples/`, each made by its `samples/make_<name>.py`"
        " (`.venv/bin/python samples/make_all.py` rewrites them all, byte for byte);"
        " what each shows is in [samples/README.md](samples/README.md). `parade` is the largest:"
        " every performance figure is measured on it.",
        "",
        samples_table(folder),
        "",
        "Contact sheets (`toon25d sheet MODEL -o sheet.png`) of every sample are in"
        " [docs/sheets/](docs/sheets/): the six named views, every key view (blue labels) and"
        " four oblique views, drawn by the exact solver.",
        "",
        sheets,
        "",
    ])


def update_readme(path=README, folder=HERE):
    """Rewrite the block between the markers of README.md (creating the file or markers if missing).

    Returns
    -------
    path : str
    """
    text = open(path, encoding="utf-8").read() if os.path.exists(path) else ""
    if BEGIN not in text or END not in text:
        text = text + ("" if text.endswith("\n") or not text else "\n") + f"## Samples\n\n{BEGIN}\n{END}\n"
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    new = head + BEGIN + "\n" + readme_block(folder) + "\n" + END + tail
    with open(path, "w", encoding="utf-8") as f:
        f.write(new)
    return path


def readme_current_block(path=README):
    """The text now between the README's markers (None if they are missing)."""
    text = open(path, encoding="utf-8").read()
    if BEGIN not in text or END not in text:
        return None
    return text.split(BEGIN, 1)[1].split(END, 1)[0].strip("\n")
