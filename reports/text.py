"""How the paper report writes numbers: weights, percentages of the model height, views."""
from decimal import ROUND_HALF_UP, Decimal


def fmt_w(w):
    """Weights to six places: ``(0.014505, 0.492747, 0.492747)``."""
    return "(" + ", ".join(f"{x:.6f}" for x in w) + ")"


def fmt_w4(w):
    """Weights to four places."""
    return "(" + ", ".join(f"{x:.4f}" for x in w) + ")"


def pct(x):
    """A percentage of the model height, readable from 1e-14 to 100."""
    x = float(x)
    if x == 0:
        return "0"
    if abs(x) < 1e-3:
        return f"{x:.1e}"
    return f"{x:.3g}"


def round_half_up(x, places):
    """`x` rounded to `places` decimals, halves up (as the paper rounds), as a Decimal."""
    return Decimal(str(x)).quantize(Decimal(1).scaleb(-places), rounding=ROUND_HALF_UP)


def view_label(yaw, pitch, roll):
    """``yaw 45, pitch 20`` (and ``, roll R`` when the roll is not 0)."""
    f = lambda a: f"{a:.0f}" if abs(a - round(a)) < 1e-9 else f"{a:.1f}"
    return f"yaw {f(yaw)}, pitch {f(pitch)}" + (f", roll {f(roll)}" if abs(roll) > 1e-9 else "")
