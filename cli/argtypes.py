"""Argument types shared by the commands (argparse ``type=`` callables with located messages), and the
options several commands share."""
import argparse
import math
import re

# The largest image or window side (GL's renderbuffers reach 16384 on most drivers; 8192 is plenty).
MAX_SIDE = 8192


def positive_number(text):
    """A finite number above 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def whole_number(lo, hi=None, what="a whole number"):
    """An argparse type: an integer in [lo, hi] (no upper bound when hi is None)."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if value < lo or (hi is not None and value > hi):
            span = f"from {lo} to {hi}" if hi is not None else f"{lo} or more"
            raise argparse.ArgumentTypeError(f"expected {what}, {span}, got {value}")
        return value
    return parse


def finite_number(text, lo=None, what="a number"):
    """A finite number, over `lo` when given."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if not math.isfinite(v) or (lo is not None and v <= lo):
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return v


def view_angles(text):
    """``"Y,P,R"`` (or ``"Y,P"``, roll 0) degrees -> (yaw, pitch, roll); every command's ``--view``."""
    parts = text.split(",")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected YAW,PITCH,ROLL in degrees, got {text!r}") from None
    if len(values) == 2:
        values.append(0.0)
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected YAW,PITCH,ROLL in degrees, got {text!r}")
    return tuple(values)


def image_size(text):
    """``"WxH"`` or ``"N"`` -> (w, h) pixels, 1 to `MAX_SIDE`."""
    m = re.fullmatch(r"\s*(\d+)\s*(?:[xX]\s*(\d+)\s*)?", text)
    if not m:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, got {text!r}")
    w = int(m.group(1))
    h = int(m.group(2) or w)
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise argparse.ArgumentTypeError(f"size must be 1 to {MAX_SIDE} pixels a side, got {w}x{h}")
    return w, h


def add_time_and_mode(p):
    """``--time`` and ``--limited``/``--smooth``: what render, view and preview share."""
    p.add_argument("--time", type=finite_number, default=0.0, metavar="T", help="animation time in seconds (poses)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--limited", dest="mode", action="store_const", const="limited",
                      help="limited-style camera: the nearest baked cell (10 degree steps by default)")
    mode.add_argument("--smooth", dest="mode", action="store_const", const="smooth",
                      help="blend the surrounding cells (the default)")
    p.set_defaults(mode="smooth")
