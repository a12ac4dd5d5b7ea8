"""`toon25d render FILE --view Y,P,R -o out.png`: headless renders of a `.glb` (or a source model).

One view to a PNG (``-o``), or a full yaw turn (``--turntable``) to an animated
GIF (``out.gif``) or a PNG sequence (a name with a ``%d`` field,
``turn_%03d.png``). Rendered offscreen through EGL, framed by the file's
orthographic camera (``--fit`` frames the view's parts instead). Every file is
written atomically.
"""
import argparse

from toon25d.cli.argtypes import MAX_SIDE, add_time_and_mode, finite_number, image_size, view_angles, whole_number
from toon25d.cli.errors import UserError
from toon25d.core.hex_color import parse_hex_color


# Multisampling beyond this gains nothing visible; contexts clamp to what they offer (llvmpipe: 4).
MAX_SAMPLES = 16
# The multisampled colour and depth buffers take 8 bytes a pixel a sample (RGBA8 and a 32-bit depth);
# the largest allowed is what the largest image takes at the default 4 samples, 2 GiB.
BYTES_PER_SAMPLE = 8
MAX_FRAMEBUFFER = MAX_SIDE * MAX_SIDE * 4 * BYTES_PER_SAMPLE
# The process's memory for one frame, measured with llvmpipe (peak resident size against pixels,
# 1024^2 to 4096^2): 68 bytes a pixel, plus 7 a pixel a sample; a turntable keeps every frame,
# 4 bytes a pixel (RGBA PNGs) or 9 (a GIF: the RGB frames, their copies and palettes).
FRAME_BYTES, SAMPLE_BYTES, KEPT_BYTES = 68, 8, {"png": 0, "pngs": 4, "gif": 9}


def parse_color(text):
    """``transparent``, ``#rrggbb``, ``#rrggbbaa`` -> straight sRGB RGBA 0..1."""
    if text.lower() in ("none", "transparent"):
        return (0.0, 0.0, 0.0, 0.0)
    try:
        # Here the '#' may be left out (a shell comment starts with one).
        rgba = parse_hex_color(text if text.startswith("#") else "#" + text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected #rrggbb, #rrggbbaa or transparent, got {text!r}") from None
    return tuple(float(v) for v in rgba)


def _positive(text):
    return finite_number(text, 0.0, "a positive number")


# A GIF stores each frame's delay in hundredths of a second, in 16 bits (at most 655.35 s),
# and Pillow rounds the delay in milliseconds: frame rates from 0.01 to 1000 are representable.
FPS_RANGE = (0.01, 1000.0)


def _fps(text):
    v = _positive(text)
    lo, hi = FPS_RANGE
    if not lo <= v <= hi:
        raise argparse.ArgumentTypeError(f"expected frames per second from {lo:g} to {hi:g}, got {text!r}")
    return v


_frames = whole_number(1, 3600, "a number of frames")
_samples = whole_number(0, MAX_SAMPLES, "a number of samples (0 for none)")


def add_parser(sub):
    p = sub.add_parser("render", help="render a .glb (or a source model) to a PNG, a turntable GIF or PNG frames",
                       description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("file", metavar="FILE", help="a .glb from toon25d export, a source model (*.toon.json) or an SVG drawing")
    p.add_argument("--view", type=view_angles, default=(0.0, 0.0, 0.0), metavar="Y,P,R",
                   help="yaw,pitch,roll in degrees (default 0,0,0; a negative yaw needs --view=-90,0,0)")
    add_time_and_mode(p)
    p.add_argument("--size", type=image_size, default=(512, 512), metavar="WxH", help="pixels (default 512x512)")
    p.add_argument("--samples", type=_samples, default=4, metavar="N",
                   help=f"multisampling, 0 for none, at most {MAX_SAMPLES} (default 4)")
    p.add_argument("--background", type=parse_color, default=None, metavar="COLOR",
                   help="#rrggbb[aa] or transparent (default: transparent PNG, #f6f4ef GIF)")
    p.add_argument("--fit", action="store_true", help="frame this view's parts instead of using the file's camera")
    p.add_argument("--zoom", type=_positive, default=1.0, help="magnify the file's camera (default 1)")
    out = p.add_mutually_exclusive_group(required=True)
    out.add_argument("-o", "--output", metavar="OUT.png", help="one view as a PNG")
    out.add_argument("--turntable", metavar="OUT", help="a full yaw turn: OUT.gif, or OUT_%%03d.png for PNG frames")
    p.add_argument("--frames", type=_frames, default=36, help="turntable frames (default 36)")
    p.add_argument("--fps", type=_fps, default=12.0, help="turntable frame rate, 0.01 to 1000 (default 12)")
    p.add_argument("--play", action="store_true", help="turntable: play the poses over the turn (time moves 1/fps a frame)")
    p.set_defaults(run=run)


def _check_output(args):
    if args.output is not None:
        if not args.output.lower().endswith(".png"):
            raise UserError(f"-o {args.output}: the output must be a .png")
        return "png"
    t = args.turntable
    if t.lower().endswith(".gif"):
        return "gif"
    if t.lower().endswith(".png"):
        try:
            t % 0
        except (TypeError, ValueError):
            raise UserError(f"--turntable {t}: a PNG sequence needs one %d field, e.g. turn_%03d.png") from None
        if (t % 0) == (t % 1):
            raise UserError(f"--turntable {t}: a PNG sequence needs one %d field, e.g. turn_%03d.png")
        return "pngs"
    raise UserError(f"--turntable {t}: give a .gif, or a .png name with a %d field")


def output_paths(args, kind):
    """(option, the files the render would write): the PNG, the GIF or every frame of a PNG sequence."""
    if kind == "png":
        return "-o", [args.output]
    if kind == "gif":
        return "--turntable", [args.turntable]
    return "--turntable", [args.turntable % k for k in range(args.frames)]


def check_memory(size, samples, kind, frames=1):
    """Refuse (UserError) a render whose framebuffer or whole memory would be over its limit."""
    from toon25d.core.memory import format_bytes, memory_limit

    w, h = size
    s = samples if samples > 1 else 1
    what = f"--size {w}x{h} --samples {samples}"
    fb = w * h * s * BYTES_PER_SAMPLE
    if fb > MAX_FRAMEBUFFER:
        raise UserError(f"{what}: the multisampled framebuffer needs {format_bytes(fb)} ({w} x {h} pixels x {s} samples "
                        f"x {BYTES_PER_SAMPLE} bytes), over the {format_bytes(MAX_FRAMEBUFFER)} limit; "
                        f"fewer --samples or a smaller --size")
    kept = frames if kind != "png" else 0
    need = w * h * (FRAME_BYTES + SAMPLE_BYTES * (s if s > 1 else 0) + kept * KEPT_BYTES[kind])
    try:
        limit, source = memory_limit()
    except ValueError as e:
        raise UserError(str(e)) from None
    if limit is not None and need > limit:
        frames_text = f" x {frames} frames kept" if kept else ""
        raise UserError(f"{what}{f' --frames {frames}' if kept else ''}: the render needs about {format_bytes(need)} "
                        f"({w} x {h} pixels{frames_text}), over the limit of {format_bytes(limit)} ({source}); "
                        f"a smaller --size, fewer --samples" + (" or fewer --frames" if kept else "") + " lowers it")


def run(args):
    from toon25d.cli.inputs import open_named_file
    from toon25d.cli.output_paths import check_not_inputs
    from toon25d.runtime import RenderError, RenderOptions
    from toon25d.runtime.atomic_files import WriteError, save_gif, save_png, save_png_sequence
    from toon25d.runtime.images import ImageRenderer

    kind = _check_output(args)
    background = args.background
    if background is None:
        background = (0.965, 0.957, 0.937, 1.0) if kind == "gif" else (0.0, 0.0, 0.0, 0.0)
    if args.samples < 0:
        raise UserError(f"--samples {args.samples}: must be 0 or more")
    check_memory(args.size, args.samples, kind, args.frames)
    option, outputs = output_paths(args, kind)
    check_not_inputs(outputs, [args.file], option)
    character = open_named_file(args.file)
    options = RenderOptions(size=args.size, mode=args.mode, samples=args.samples, background=background,
                            fit=args.fit, zoom=args.zoom)
    try:
        renderer = ImageRenderer(character, options)
    except RenderError as e:
        raise UserError(str(e)) from None
    y, p, r = args.view
    try:
        if kind == "png":
            save_png(renderer.render(y, p, r, args.time), args.output)
            print(args.output)
        else:
            images = renderer.turntable(args.frames, pitch=p, roll=r, start_yaw=y, time=args.time,
                                        fps=args.fps if args.play else None)
            if kind == "gif":
                save_gif(images, args.turntable, fps=args.fps)
                print(args.turntable)
            else:
                paths = save_png_sequence(images, args.turntable)
                print(f"{paths[0]} ... {paths[-1]} ({len(paths)} frames)")
    except WriteError as e:
        raise UserError(str(e)) from None
    finally:
        renderer.release()
    return 0
