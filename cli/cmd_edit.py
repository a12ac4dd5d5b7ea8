"""`toon25d edit MODEL`: the editor: turn the character, fix any key view, add key views, Calc, save (docs/editor.md).

MODEL is a ``*.toon.json`` source model, or an SVG drawing (imported, then saved
as ``NAME.toon.json`` beside it unless ``--save-svg`` writes the drawing back).
Ctrl+S validates and writes atomically: a model with problems is not written
and its located errors show in the window. A copy of unsaved work is kept in
``NAME.autosave.toon.json`` beside the file a few seconds after every edit.
"""
import json
import os
import sys

from toon25d.cli.errors import UserError
from toon25d.cli.output_paths import check_not_inputs, same_file


def add_parser(sub):
    from toon25d.cli.argtypes import image_size, view_angles

    p = sub.add_parser("edit", help="the editor: fix any view of a model or drawing, add key views, save",
                       description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("model", metavar="MODEL", help="a source model (*.toon.json) or an SVG drawing")
    p.add_argument("--save-svg", action="store_true", help="save a drawing back as SVG (default: NAME.toon.json)")
    p.add_argument("--view", type=view_angles, default=(0.0, 0.0, 0.0), metavar="Y,P,R",
                   help="starting yaw,pitch,roll in degrees (default 0,0,0)")
    p.add_argument("--size", type=image_size, default=(900, 800), metavar="WxH", help="window size (default 900x800)")
    p.add_argument("--samples", type=int, default=4, metavar="N", help="multisampling where available (default 4)")
    p.add_argument("--max-fps", type=float, default=60.0, metavar="N", help="redraw rate cap (default 60)")
    p.add_argument("--screenshot-dir", default=".", metavar="DIR", help="where F12 saves PNGs (default .)")
    p.add_argument("--trace", metavar="FILE", help="append the editor's state as JSON lines (for tests and scripts)")
    p.add_argument("--frames", type=int, default=None, metavar="N", help="close after N frames")
    p.set_defaults(run=run)


AUTOSAVE = ".autosave.toon.json"


def save_paths(model_path, save_svg=False):
    """(where Ctrl+S writes, where the autosave copy goes) for a model or drawing path.

    Opening an autosave copy (``NAME.autosave.toon.json``, or the ``NAME.autosave-previous.toon.json``
    an earlier session's copy is kept in) saves to the model it is a copy of.
    """
    import re

    m = re.fullmatch(r"(.*)\.autosave(-previous)?\.toon\.json", model_path)
    if m:
        return m.group(1) + ".toon.json", m.group(1) + AUTOSAVE
    base = model_path
    for suffix in (".toon.json", ".json", ".svg"):
        if base.lower().endswith(suffix):
            base = base[: -len(suffix)]
            break
    target = model_path if (save_svg or not model_path.lower().endswith(".svg")) else base + ".toon.json"
    return target, base + AUTOSAVE


def open_session(path):
    """An `EditSession` of a model or drawing; errors become UserError."""
    from toon25d.authoring.edit_session import EditSession
    from toon25d.core import ModelError

    if not os.path.isfile(path):
        raise UserError(f"{path}: no such file")
    if path.lower().endswith(".svg"):
        from toon25d.authoring import DrawingError, import_drawing
        from toon25d.cli.advice import advised
        from toon25d.source_files import print_warnings

        try:
            result = import_drawing(path)
        except DrawingError as e:
            # What the import saw before it failed may be the cause: print it first.
            print_warnings([advised(w) for w in e.warnings], f"toon25d edit: {path}: ")
            raise UserError("\n".join(str(advised(p)) for p in e.problems)) from None
        print_warnings([advised(w) for w in result.warnings], f"toon25d edit: {path}: ")
        document = result.document
    else:
        try:
            with open(path, "rb") as f:
                document = json.loads(f.read().decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise UserError(f"{path}: not a JSON model ({e})") from None
    try:
        session, flipped = EditSession.recover(document, source=path)
    except ModelError as e:
        raise UserError("\n".join(f"{path}: {p}" for p in e.problems)) from None
    if flipped:
        print(f"toon25d edit: {path}: opened with {len(flipped)} flipped drawing{'s' if len(flipped) != 1 else ''} "
              f"({', '.join(flipped[:3])}): fix them before saving", file=sys.stderr)
    return session


def make_save(target, autosave_path, as_svg):
    """The Ctrl+S action: validate, write atomically, drop the autosave copy."""
    from toon25d.cli.atomic_text import write_bytes_atomically
    from toon25d.core.document_json import document_json

    def save(session):
        problems = session.validate()
        if problems:
            shown = "; ".join(str(p) for p in problems[:3])
            more = f" (and {len(problems) - 3} more)" if len(problems) > 3 else ""
            raise ValueError(f"{len(problems)} problem{'s' if len(problems) != 1 else ''}: {shown}{more}")
        if as_svg:
            from toon25d.authoring import export_svg
            data = export_svg(session.model())
        else:
            data = document_json(session.document()).encode("utf-8")
        try:
            write_bytes_atomically(target, data)
        except UserError as e:
            raise ValueError(str(e)) from None
        if os.path.exists(autosave_path):
            os.remove(autosave_path)
        return f"saved {target}"

    return save


def make_autosave(autosave_path):
    from toon25d.cli.atomic_text import write_bytes_atomically
    from toon25d.core.document_json import document_json

    def autosave(session):
        write_bytes_atomically(autosave_path, document_json(session.document()).encode("utf-8"))

    return autosave


def run(args):
    if not os.path.isdir(args.screenshot_dir):
        raise UserError(f"--screenshot-dir {args.screenshot_dir}: no such folder")
    target, autosave_path = save_paths(args.model, args.save_svg)
    if args.trace is not None:
        # The trace is appended to: onto the model (or the file it saves to) it would corrupt it.
        check_not_inputs([args.trace], [args.model], "--trace")
        if same_file(args.trace, target):
            raise UserError(f"{target}: --trace {args.trace} is the file the editor saves to; give another trace path")
    session = open_session(args.model)
    try:
        import pyglet  # noqa: F401
    except ImportError as e:
        raise UserError(f"the editor needs pyglet ({e}); pip install 'toon25d[runtime]'") from None
    from toon25d.authoring.editor_controls import EditorControls
    from toon25d.authoring.editor_window import open_editor
    from toon25d.runtime import RenderError

    controls = EditorControls(session, size=args.size, start=args.view,
                              save=make_save(target, autosave_path, args.save_svg and args.model.lower().endswith(".svg")))
    if os.path.exists(autosave_path) and autosave_path != args.model:
        # An earlier session's unsaved work: kept aside, never overwritten by this session's autosaves.
        kept = autosave_path[: -len(AUTOSAVE)] + ".autosave-previous.toon.json"
        os.replace(autosave_path, kept)
        note = f"unsaved work from an earlier session was kept in {kept} (toon25d edit it to go on)"
        print(f"toon25d edit: {note}", file=sys.stderr)
        controls.message = note
    try:
        open_editor(controls, size=args.size, title=f"toon25d edit: {session.name}", trace=args.trace,
                    screenshot_dir=args.screenshot_dir, max_frames=args.frames, max_fps=args.max_fps,
                    samples=args.samples, autosave=make_autosave(autosave_path))
    except RenderError as e:
        raise UserError(str(e)) from None
    except Exception as e:  # pyglet's display errors have no common base class
        if type(e).__module__.startswith("pyglet"):
            raise UserError(f"cannot open a window: {e} (set DISPLAY)") from None
        raise
    return 0
