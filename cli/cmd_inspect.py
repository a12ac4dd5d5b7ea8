"""`toon25d inspect FILE.glb [--json]`: what an exported file holds, read through its format.

Reads the file through the player's own loader (`toon25d.runtime.load_character`,
the one GLB reader of the project: every field checked, external buffers only
from the file's folder and only regular files, the work bounded), never through
the solver, and describes what it returns: model, grid, parts, morph targets,
poses, fidelity, size, and the Khronos glTF-Validator's verdict when Node and
the validator are installed. A file the loader refuses is one located line,
``toon25d inspect: FILE: where: what``, and exit status 1.
"""
import json
import os

from toon25d.cli.errors import UserError


def add_parser(sub):
    p = sub.add_parser("inspect", help="describe an exported .glb (grid, parts, targets, poses, fidelity, validator)")
    p.add_argument("file", metavar="FILE.glb")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--no-validator", action="store_true", help="skip the glTF-Validator")
    p.set_defaults(run=run)


def describe(path, validator=True):
    """The JSON-ready description that `toon25d inspect --json` prints.

    Raises
    ------
    UserError
        The file cannot be read or the loader refuses it (the loader's located message).
    """
    from toon25d.runtime import LoadError, load_character

    try:
        c = load_character(path)
    except LoadError as e:
        raise UserError(str(e)) from None
    ext = c.extension
    out = {
        "file": os.fspath(path),
        "size": c.file_size,
        "format": {"extension": "TOON25D_view_grid", "version": ext["version"], "generator": ext["generator"]},
        "model": c.name,
        "modelScale": c.model_scale,
        "height": c.height,
        "grid": {"axes": ext["axes"], "cellOrder": ext["cellOrder"], "cellCount": c.cell_count,
                 "cellDuration": ext["cellDuration"], "sampleOffset": ext["sampleOffset"], "rollMode": ext["rollMode"],
                 "eulerOrder": ext["eulerOrder"], "alpha": ext["alpha"], "layering": ext["layering"]},
        "keyViews": ext["keyViews"],
        "poses": [{"name": p.name, "time": p.time, "animation": p.animation, "animationName": p.animation_name}
                  for p in c.poses],
        "loop": c.loop,
        "duration": c.duration,
        "parts": [{
            "name": part.name,
            "vertices": int(len(part.rest)),
            "triangles": int(len(part.triangles)),
            "keyTargets": part.info["keyTargets"],
            "correctives": part.info["correctives"],
            "targetNames": list(part.target_names),
            "alphaMode": part.alpha_mode,
            "colorAnimated": part.info["colorAnimated"],
            "fidelity": part.info["fidelity"],
        } for part in c.parts],
        "morphTargets": int(sum(len(p.targets) for p in c.parts)),
        # Blender and Unity clamp morph weights to [0, 1]: a file outside it plays wrong there.
        "weightRange": _weight_range(c),
        "triangles": int(c.triangle_count),
        "fidelity": c.fidelity,
        "extensionsUsed": list(c.extensions_used),
        "extensionsRequired": list(c.extensions_required),
    }
    if validator:
        from toon25d.exporter import ValidatorUnavailable, validate_glb

        try:
            report = validate_glb(path)
            issues = report.get("issues", {})
            out["validator"] = {"available": True, "version": report.get("validatorVersion"),
                                "errors": issues.get("numErrors"), "warnings": issues.get("numWarnings"),
                                "infos": issues.get("numInfos"), "hints": issues.get("numHints"),
                                "messages": [m for m in issues.get("messages", []) if m.get("severity", 3) <= 1]}
        except (ValidatorUnavailable, RuntimeError) as e:
            out["validator"] = {"available": False, "reason": str(e)}
    return out


def _weight_range(c):
    """[lowest, highest] morph weight over every cell of every pose and the meshes' defaults.

    The loader's weight tables are padded with zeros past each part's own targets: only a
    part's own columns count.
    """
    values = [pose.weights[:, i, :len(part.targets)] for pose in c.poses for i, part in enumerate(c.parts)
              if len(part.targets)]
    values += [part.base_weights for part in c.parts if len(part.base_weights)]
    if not values:
        return [0.0, 0.0]
    return [float(min(v.min() for v in values)), float(max(v.max() for v in values))]


def _axis_text(name, a):
    """One axis, e.g. ``yaw -180..170 step 10 (36, wraps)``; a refined axis also says its extra nodes."""
    if a["count"] == 1:
        return f"{name} held at {a['start']:g}"
    values = a.get("values")
    if values is None:
        end = a["start"] + a["step"] * (a["count"] - 1)
        return f"{name} {a['start']:g}..{end:g} step {a['step']:g} ({a['count']}{', wraps' if a['wrap'] else ''})"
    # The loader has checked the values (every coarse node among them, increasing).
    coarse = round(360.0 / a["step"]) if a["wrap"] else round((values[-1] - a["start"]) / a["step"]) + 1
    end = a["start"] + a["step"] * (coarse - 1)  # the last coarse node, as for a uniform axis
    gaps = [b - v for v, b in zip(values, values[1:] + ([a["start"] + 360.0] if a["wrap"] else []))]
    return (f"{name} {a['start']:g}..{end:g} step {a['step']:g} ({a['count']} cells, refined: "
            f"{a['count'] - coarse} extra, finest {min(gaps):g}{', wraps' if a['wrap'] else ''})")


def text_lines(d):
    """The human-readable form of `describe`'s dict."""
    g = d["grid"]
    lines = [f"{d['file']}: toon25d view grid v{d['format']['version']} ({d['format']['generator']}), "
             f"model {d['model']!r}, {d['size'] / 1e6:.2f} MB, {len(d['parts'])} parts, {d['triangles']} triangles"]
    axes = " x ".join(_axis_text(n, g["axes"][n]) for n in g["cellOrder"])
    lines.append(f"grid: {axes}: {g['cellCount']} cells, roll mode {g['rollMode']}, "
                 f"cell {g['cellDuration']:g} s (sample at (k + {d['grid']['sampleOffset']:g}) s), "
                 f"layering {g['layering']['mode']} x {g['layering']['spacing']:g}")
    keys = ", ".join(f"{k['name']} ({k['yaw']:g}, {k['pitch']:g}, {k['roll']:g})" for k in d["keyViews"])
    lines.append(f"key views ({len(d['keyViews'])}): {keys}")
    poses = ", ".join(f"{p['name']} t={p['time']:g} -> animation {p['animation']} {p['animationName']!r}" for p in d["poses"])
    lines.append(f"poses ({len(d['poses'])}{', loop' if d['loop'] else ''}"
                 f"{', duration %g' % d['duration'] if len(d['poses']) > 1 else ''}): {poses}")
    lo, hi = d["weightRange"]
    lines.append(f"morph targets: {d['morphTargets']} in all, weights {lo:.4g}..{hi:.4g}"
                 f"{'' if 0.0 <= lo and hi <= 1.0 else ' (outside 0..1: Blender and Unity clamp them)'}")
    width = max(len(p["name"]) for p in d["parts"])
    lines.append(f"  {'part':<{width}}  verts  tris  targets        alpha   color   max err")
    for p in d["parts"]:
        lines.append(f"  {p['name']:<{width}}  {p['vertices']:5d} {p['triangles']:5d}  "
                     f"{p['keyTargets']:2d} + {p['correctives']} corr  {p['alphaMode']:<6s}  "
                     f"{'varies' if p['colorAnimated'] else 'fixed ':6s}  {100 * p['fidelity']['maxError']:.4f}%")
    fid = d["fidelity"]
    lines.append(f"fidelity: max {100 * fid['maxError']:.4f}% mean {100 * fid['meanError']:.4f}% of height over "
                 f"{fid['cells']} cells (tolerance {100 * fid['tolerance']:.3g}%)")
    bc = fid.get("betweenCells")
    if bc:
        lines.append(f"between cells (smooth mode, {bc['views']} views): max {100 * bc['maxError']:.2f}% "
                     f"(part {bc['worstPart']} near view {', '.join(f'{x:g}' for x in bc['worstView'])}), "
                     f"95th percentile {100 * bc['p95Error']:.2f}% of height")
    lines.append(f"extensions used: {', '.join(d['extensionsUsed'])}; required: {', '.join(d['extensionsRequired']) or 'none'}")
    v = d.get("validator")
    if v is not None:
        if v["available"]:
            lines.append(f"glTF-Validator {v['version']}: {v['errors']} errors, {v['warnings']} warnings, "
                         f"{v['infos']} infos, {v['hints']} hints")
            for m in v["messages"]:
                lines.append(f"  {m.get('code')}: {m.get('message')} at {m.get('pointer')}")
        else:
            lines.append(f"glTF-Validator: not run ({v['reason']})")
    return lines


def run(args):
    d = describe(args.file, validator=not args.no_validator)
    if args.json:
        print(json.dumps(d, indent=2))
    else:
        print("\n".join(text_lines(d)))
    v = d.get("validator")
    return 1 if v and v.get("available") and (v["errors"] or 0) > 0 else 0
