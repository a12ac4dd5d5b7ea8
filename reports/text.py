"""How the paper report writes numbers: weights, percentages of the model height, views."""
from decimal import ROUND_HALF_UP, Decimal
from typing import Sequence


def fmt_w(w: Sequence[float]) -> str:
    """Weights to six places: ``(0.014505, 0.492747, 0.492747)``."""
    return "(" + ", ".join(f"{x:.6f}" for x in w) + ")"


def fmt_w4(w: Sequence[float]) -> str:
    """Weights to four places."""
    return "(" + ", ".join(f"{x:.4f}" for x in w) + ")"


def pct(x: float) -> str:
    """A percentage of the model height, readable from 1e-14 to 100."""
    x = float(x)
    if x == 0:
        return "0"
    if abs(x) < 1e-3:
        return f"{x:.1e}"
    return f"{x:.3g}"


def round_half_up(x: float, places: int) -> Decimal:
    """`x` rounded to `places` decimals, halves up (as the paper rounds), as a Decimal."""
    return Decimal(str(x)).quantize(Decimal(1).scaleb(-places), rounding=ROUND_HALF_UP)


def _angle(a: float) -> str:
    """An angle in degrees: whole degrees without a decimal, else to one place."""
    return f"{a:.0f}" if abs(a - round(a)) < 1e-9 else f"{a:.1f}"


def view_label(yaw: float, pitch: float, roll: float) -> str:
    """``yaw 45, pitch 20`` (and ``, roll R`` when the roll is not 0)."""
    return f"yaw {_angle(yaw)}, pitch {_angle(pitch)}" + (f", roll {_angle(roll)}" if abs(roll) > 1e-9 else "")
