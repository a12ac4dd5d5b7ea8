"""`toon25d godot-addon PROJECT_DIR`: install (copy) the Godot 4 addon into a Godot project.

The addon (the `Toon25DCharacter` node and the import plugin that reads a toon25d
file's view tables) is copied to ``PROJECT_DIR/addons/toon25d/``. Files there that
differ from this toon25d's copy are only replaced with ``--force``; files of your
own in that folder are left alone. ``--enable`` also turns the plugin on in
``project.godot`` (it must be on before the ``.glb`` files are imported, or they
must be reimported).
"""
import importlib.util
import re
import sys
from pathlib import Path

from toon25d.cli.errors import UserError

ADDON = "toon25d"
PLUGIN_CFG = f"res://addons/{ADDON}/plugin.cfg"


def addon_source():
    """The addon folder shipped with this toon25d: ``runtime/godot/addons/toon25d`` of the
    source tree (editable installs) or of the installed ``toon25d.runtime`` package. Found
    without importing the runtime (which needs numpy); files only, no subfolders."""
    spec = importlib.util.find_spec("toon25d.runtime")
    places = list(spec.submodule_search_locations or []) if spec is not None else []
    for place in places:
        src = Path(place) / "godot" / "addons" / ADDON
        if (src / "plugin.cfg").is_file():
            return src
    raise UserError(f"this toon25d installation has no Godot addon (looked in {', '.join(places) or 'nothing'}: "
                    f"godot/addons/{ADDON}/plugin.cfg)")


def addon_files():
    """{file name: bytes} of the addon."""
    src = addon_source()
    files = {f.name: f.read_bytes() for f in src.iterdir()
             if f.is_file() and not f.name.startswith(".") and not f.name.endswith((".import", ".uid"))}
    if not files:
        raise UserError(f"the Godot addon in {src} is empty")
    return files


def add_parser(sub):
    p = sub.add_parser("godot-addon", help="install the Godot 4 addon (Toon25DCharacter) into a Godot project",
                       description=__doc__.split("\n\n", 1)[1])
    p.add_argument("project", metavar="PROJECT_DIR", help="a Godot 4 project folder (with project.godot)")
    p.add_argument("--force", action="store_true", help="replace addon files that differ from this version's")
    p.add_argument("--enable", action="store_true", help="also enable the plugin in project.godot")
    p.set_defaults(run=run)


_SECTION = re.compile(r"^\[(?P<name>[^\]]+)\]\s*$")
_ENABLED = re.compile(r"^enabled\s*=\s*PackedStringArray\((?P<items>.*)\)\s*$")


def enable_plugin(text):
    """project.godot's text with the plugin in ``[editor_plugins] enabled``; None if it already is.

    Raises UserError when the existing entry is not in the form Godot writes.
    """
    lines = text.splitlines()
    section, start = None, None
    for i, line in enumerate(lines):
        m = _SECTION.match(line.strip())
        if m:
            section = m["name"]
            if section == "editor_plugins":
                start = i
            continue
        if section == "editor_plugins" and line.strip().startswith("enabled"):
            m = _ENABLED.match(line.strip())
            if not m:
                raise UserError(f"project.godot line {i + 1}: [editor_plugins] enabled is not a PackedStringArray(...); "
                                "enable the plugin in Project > Project Settings > Plugins")
            items = re.findall(r'"((?:[^"\\]|\\.)*)"', m["items"])
            if PLUGIN_CFG in items:
                return None
            items.append(PLUGIN_CFG)
            lines[i] = "enabled=PackedStringArray(" + ", ".join(f'"{s}"' for s in items) + ")"
            return "\n".join(lines) + "\n"
    entry = f'enabled=PackedStringArray("{PLUGIN_CFG}")'
    if start is not None:
        lines.insert(start + 1, entry)
    else:
        if lines and lines[-1].strip():
            lines.append("")
        lines += ["[editor_plugins]", "", entry]
    return "\n".join(lines) + "\n"


def run(args):
    from toon25d.cli.atomic_text import write_bytes_atomically

    project = Path(args.project)
    if not project.exists():
        raise UserError(f"{project}: no such directory")
    if not project.is_dir():
        raise UserError(f"{project}: not a directory")
    config = project / "project.godot"
    if not config.is_file():
        raise UserError(f"{project}: no project.godot, so not a Godot project (create the project in Godot first, "
                        "or give the folder that holds project.godot)")
    files = addon_files()
    dest = project / "addons" / ADDON
    if dest.exists() and not dest.is_dir():
        raise UserError(f"{dest}: exists and is not a directory")
    differ = sorted(n for n, data in files.items() if (dest / n).exists() and (dest / n).read_bytes() != data)
    blocked = sorted(n for n in files if (dest / n).exists() and not (dest / n).is_file())
    if blocked:
        raise UserError(f"{dest}: {', '.join(blocked)} exist and are not files")
    if differ and not args.force:
        raise UserError(f"{dest}: {len(differ)} file(s) differ from this toon25d's addon ({', '.join(differ)}); "
                        "nothing was written. Use --force to replace them")
    try:
        new_config = enable_plugin(config.read_text(encoding="utf-8"))
        enabled = new_config is None
    except UserError:
        if args.enable:
            raise
        new_config, enabled = None, False
    dest.mkdir(parents=True, exist_ok=True)
    added = replaced = same = 0
    for name, data in sorted(files.items()):
        target = dest / name
        if target.exists():
            if target.read_bytes() == data:
                same += 1
                continue
            replaced += 1
        else:
            added += 1
        write_bytes_atomically(target, data, name_the_file=True)
    print(f"toon25d addon in {dest}: {added} added, {replaced} replaced, {same} unchanged")
    if args.enable and new_config is not None:
        write_bytes_atomically(config, new_config.encode("utf-8"), name_the_file=True)
        print(f"enabled the plugin in {config}")
    elif enabled:
        print(f"the plugin is enabled in {config}")
    else:
        print("next: enable it in Project > Project Settings > Plugins (or run again with --enable), "
              "then import (or reimport) your toon25d .glb files", file=sys.stderr)
    return 0
