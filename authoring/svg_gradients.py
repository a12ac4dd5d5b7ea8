"""SVG linear and radial gradients: an element's ``xlink:href`` chain read into one object, and its
colors evaluated at points (pure numpy).

Design notes
------------
* What is read (SVG 1.1, 13.2): ``linearGradient`` (``x1 y1 x2 y2``) and
  ``radialGradient`` (``cx cy r fx fy``), ``gradientUnits`` (``objectBoundingBox``,
  the default, or ``userSpaceOnUse``), ``gradientTransform``, ``spreadMethod``
  (``pad``, ``reflect``, ``repeat``) and the ``stop`` children (``offset`` as a
  number or a percentage, ``stop-color``, ``stop-opacity``, as attributes or in
  ``style``). Along an href chain (Inkscape writes one gradient with the stops
  and another, linked to it, with the geometry) each attribute comes from the
  first gradient of the chain that has it (the geometry's only from gradients
  of the same kind), and the stops from the first that has any, as SVG says.
* Colors are sRGB with straight alpha and are interpolated in sRGB between
  stops (SVG's ``color-interpolation: sRGB``), before opacity is applied, as
  cairo (Inkscape's renderer) does.
* A radial gradient's focus outside its circle is moved onto it (SVG 1.1), just
  inside by `FOCUS_INSIDE`: on the circle itself the colors are undefined
  beyond the tangent. SVG 2's focal radius ``fr`` is not read (Inkscape does not
  write it): the focus is a point.
* Points are in the user space of the element the gradient paints (its path's
  own coordinates, y down, before the element's transform).
"""
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Optional

import numpy as np
import svgelements as se

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"
GRADIENT_TAGS = {f"{{{SVG_NS}}}linearGradient": "linear", f"{{{SVG_NS}}}radialGradient": "radial"}
# A focus past this fraction of the radius is moved in to it (SVG 1.1 moves it onto the circle, where
# the gradient degenerates: 0.999 keeps the colors defined and differs from the circle by 0.1%).
FOCUS_INSIDE = 0.999
# Stops one gradient may hold (editors write 2 to 10): each is a Python step of the reading.
MAX_STOPS = 1_000
# Lengths in CSS units, in user units (px) as SVG defines them at 96 per inch.
UNIT_LENGTHS = {"": 1.0, "px": 1.0, "pt": 96.0 / 72.0, "pc": 16.0, "mm": 96.0 / 25.4, "cm": 96.0 / 2.54,
                "in": 96.0}
_LENGTH = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(%|px|pt|pc|mm|cm|in)?\s*")
_URL = re.compile(r"url\(\s*['\"]?#([^'\")]+)['\"]?\s*\)")
_LINEAR_KEYS = ("x1", "y1", "x2", "y2")
_RADIAL_KEYS = ("cx", "cy", "r", "fx", "fy")


class GradientError(ValueError):
    """A gradient that cannot be read; the message says what is wrong (`chain_too_long` for an over-long chain)."""

    def __init__(self, message: str, chain_too_long: bool = False) -> None:
        super().__init__(message)
        self.chain_too_long = chain_too_long


@dataclass(frozen=True)
class Gradient:
    """One gradient, its href chain resolved.

    Attributes
    ----------
    kind : {"linear", "radial"}
    ident : str
        The id the fill names (for messages).
    units : {"objectBoundingBox", "userSpaceOnUse"}
    transform : (2, 3) array
        ``gradientTransform``: gradient space to the units' space (user space,
        or the unit bounding box).
    geometry : dict
        ``x1 y1 x2 y2`` (linear) or ``cx cy r fx fy`` (radial), floats in the
        units' space (percentages resolved).
    spread : {"pad", "reflect", "repeat"}
    offsets : (k,) array
        Stop offsets, in [0, 1] and non-decreasing (each at least the one before, as SVG says).
    colors : (k, 4) array
        Stop colors: sRGB, straight alpha (``stop-opacity`` in alpha), 0..1.
    """

    kind: str
    ident: str
    units: str
    transform: np.ndarray
    geometry: dict
    spread: str
    offsets: np.ndarray
    colors: np.ndarray

    def colors_at(self, points: np.ndarray, bbox: Optional[np.ndarray] = None) -> np.ndarray:
        """The gradient's colors at points of the painted element's user space.

        Parameters
        ----------
        points : (n, 2) array
            User-space points (the element's own coordinates, y down).
        bbox : (4,) array, optional
            The element's bounding box in user space, ``(x_min, y_min, x_max, y_max)``;
            needed for ``objectBoundingBox`` units.

        Returns
        -------
        colors : (n, 4) array
            sRGB, straight alpha, 0..1.
        """
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        to_units = _affine(self.transform)
        if self.units == "objectBoundingBox":
            if bbox is None:
                raise ValueError(f"gradient {self.ident!r}: objectBoundingBox units need the element's bounding box")
            x0, y0, x1, y1 = (float(v) for v in bbox)
            w, h = x1 - x0, y1 - y0
            if not (w > 0 and h > 0):
                # SVG 1.1 13.2.2: with objectBoundingBox units, a box without area is not painted with the
                # gradient; a part always has an area, so this is a line-like shape: its last stop's color.
                return np.repeat(self.colors[-1:], len(p), axis=0)
            to_units = np.array([[w, 0.0, x0], [0.0, h, y0], [0.0, 0.0, 1.0]]) @ to_units
        try:
            inverse = np.linalg.inv(to_units)
        except np.linalg.LinAlgError:
            inverse = None
        if inverse is None or not np.all(np.isfinite(inverse)):
            # A singular gradientTransform paints nothing in SVG; the last stop's color keeps the part drawn.
            return np.repeat(self.colors[-1:], len(p), axis=0)
        q = p @ inverse[:2, :2].T + inverse[:2, 2]
        return self.colors_of(_spread(self.parameter(q), self.spread))

    def parameter(self, q: np.ndarray) -> np.ndarray:
        """The gradient parameter t (before the spread method) at points of gradient space: (n, 2) -> (n,)."""
        g = self.geometry
        if self.kind == "linear":
            start = np.array([g["x1"], g["y1"]])
            axis = np.array([g["x2"], g["y2"]]) - start
            length2 = float(axis @ axis)
            if length2 == 0.0:
                # SVG 1.1 13.2.2: x1 = x2 and y1 = y2 paint the last stop's color.
                return np.ones(len(q))
            return (q - start) @ axis / length2
        center = np.array([g["cx"], g["cy"]])
        radius = g["r"]
        if not radius > 0:
            # SVG 1.1 13.2.3: r = 0 paints the last stop's color.
            return np.ones(len(q))
        focus = np.array([g["fx"], g["fy"]])
        off = focus - center
        distance = float(np.hypot(*off))
        if distance > FOCUS_INSIDE * radius:
            focus = center + off * (FOCUS_INSIDE * radius / distance)
        # The point lies on the circle of centre focus + t (center - focus) and radius t r:
        # |d - t e|^2 = (t r)^2, with d = q - focus and e = center - focus; a < 0 as the focus is inside.
        d = q - focus
        e = center - focus
        a = float(e @ e) - radius * radius
        b = d @ e
        c = np.einsum("ij,ij->i", d, d)
        return (b - np.sqrt(np.maximum(b * b - a * c, 0.0))) / a

    def colors_of(self, t: np.ndarray) -> np.ndarray:
        """Stop colors at parameters t in [0, 1] (piecewise linear in sRGB, straight alpha): (n,) -> (n, 4)."""
        t = np.asarray(t, dtype=float)
        offsets, colors = self.offsets, self.colors
        if len(offsets) == 1:
            return np.repeat(colors, len(t), axis=0)
        # The stop at or before t (the last of equal offsets: a sharp edge takes the later stop's color).
        hi = np.clip(np.searchsorted(offsets, t, side="right"), 1, len(offsets) - 1)
        lo = hi - 1
        span = offsets[hi] - offsets[lo]
        u = np.where(span > 0, (t - offsets[lo]) / np.where(span > 0, span, 1.0), 1.0)
        u = np.clip(u, 0.0, 1.0)[:, None]
        return colors[lo] * (1.0 - u) + colors[hi] * u


def _affine(m):
    """A (2, 3) transform as (3, 3)."""
    return np.vstack([np.asarray(m, dtype=float), [0.0, 0.0, 1.0]])


def _spread(t, method):
    """Parameters mapped into [0, 1] by a spread method."""
    if method == "repeat":
        return t - np.floor(t)
    if method == "reflect":
        m = np.mod(t, 2.0)
        return np.where(m > 1.0, 2.0 - m, m)
    return np.clip(t, 0.0, 1.0)


def gradient_id(fill: str) -> Optional[str]:
    """The id a ``url(#id)`` fill names, or None when it is not such a fill."""
    m = _URL.fullmatch(str(fill).strip())
    return m.group(1) if m else None


def read_gradient(ids: dict, ident: str, max_links: int, viewport: Optional[np.ndarray] = None,
                  parse_color: Optional[Callable[[str], Sequence[float]]] = None) -> Gradient:
    """A gradient and its href chain as one `Gradient`.

    Parameters
    ----------
    ids : dict
        id -> lxml element, for the whole document.
    ident : str
        The id the fill names.
    max_links : int
        The most gradients a chain may hold.
    viewport : (2,) array, optional
        The root's viewport size (user units), for percentages in
        ``userSpaceOnUse`` geometry.
    parse_color : callable, optional
        Color text -> (r, g, b, a) in 0..1, raising ValueError; default `parse_css_color`.

    Returns
    -------
    gradient : Gradient

    Raises
    ------
    GradientError
        The fill names no gradient, the chain has no stops, is longer than
        `max_links` (``chain_too_long``) or loops without stops, or a value does not parse.
    """
    parse_color = parse_css_color if parse_color is None else parse_color
    chain, seen, name = [], set(), ident
    while name is not None and name not in seen:
        if len(chain) >= max_links:
            raise GradientError(f"the gradient's href chain is longer than {max_links} links, the limit (editors "
                                "write one or two: a gradient with the stops, one that uses them)", chain_too_long=True)
        seen.add(name)
        element = ids.get(name)
        if element is None or element.tag not in GRADIENT_TAGS:
            if not chain:
                raise GradientError(f"url(#{ident}) names no gradient")
            break  # SVG: a link to something that is no gradient is ignored
        chain.append(element)
        href = element.get(f"{{{XLINK_NS}}}href") or element.get("href") or ""
        name = href.strip()[1:] if href.strip().startswith("#") else None
    kind = GRADIENT_TAGS[chain[0].tag]

    def first(attribute, kinds=("linear", "radial")):
        for element in chain:
            if GRADIENT_TAGS[element.tag] in kinds and element.get(attribute) is not None:
                return element.get(attribute).strip()
        return None

    units = first("gradientUnits") or "objectBoundingBox"
    if units not in ("objectBoundingBox", "userSpaceOnUse"):
        raise GradientError(f"gradient {ident!r}: gradientUnits={units!r} (expected objectBoundingBox or "
                            "userSpaceOnUse)")
    spread = first("spreadMethod") or "pad"
    if spread not in ("pad", "reflect", "repeat"):
        raise GradientError(f"gradient {ident!r}: spreadMethod={spread!r} (expected pad, reflect or repeat)")
    transform = parse_transform(first("gradientTransform"), ident)
    box = units == "objectBoundingBox"
    if viewport is None:
        viewport = (100.0, 100.0)
    size = {"x": float(viewport[0]), "y": float(viewport[1]),
            "r": math.sqrt((float(viewport[0]) ** 2 + float(viewport[1]) ** 2) / 2.0)}  # SVG's diagonal for radii
    if kind == "linear":
        defaults = {"x1": "0%", "y1": "0%", "x2": "100%", "y2": "0%"}
        geometry = {k: _length(first(k, ("linear",)) or defaults[k], box, size[k[0]], ident, k) for k in _LINEAR_KEYS}
    else:
        geometry = {}
        for k in ("cx", "cy", "r"):
            geometry[k] = _length(first(k, ("radial",)) or "50%", box, size["r" if k == "r" else k[1]], ident, k)
        if geometry["r"] < 0:
            raise GradientError(f"gradient {ident!r}: r={first('r', ('radial',))!r} is negative")
        for k in ("fx", "fy"):
            text = first(k, ("radial",))
            geometry[k] = geometry["c" + k[1]] if text is None else _length(text, box, size[k[1]], ident, k)
    stops = None
    for element in chain:
        found = [s for s in element if isinstance(s.tag, str) and s.tag == f"{{{SVG_NS}}}stop"]
        if found:
            stops = found
            break
    if stops is None:
        raise GradientError(f"gradient {ident!r} has no stops (along its href chain)")
    if len(stops) > MAX_STOPS:
        raise GradientError(f"gradient {ident!r} has {len(stops):,} stops, over the limit of {MAX_STOPS:,}")
    offsets, colors, last = [], [], 0.0
    for stop in stops:
        offset = _offset(stop.get("offset"), ident, stop.sourceline)
        last = max(last, offset)  # SVG: an offset under the previous one is taken as the previous
        offsets.append(last)
        text = _stop_property(stop, "stop-color") or "black"
        try:
            rgba = np.array(parse_color(text), dtype=float)
        except ValueError:
            raise GradientError(f"gradient {ident!r}: stop (line {stop.sourceline}) stop-color {text!r} is not a "
                                "color (expected #rrggbb, rgb() or a color name)") from None
        opacity_text = _stop_property(stop, "stop-opacity")
        try:
            opacity = 1.0 if opacity_text is None else min(1.0, max(0.0, float(opacity_text)))
        except ValueError:
            raise GradientError(f"gradient {ident!r}: stop (line {stop.sourceline}) stop-opacity "
                                f"{opacity_text!r} is not a number") from None
        rgba[3] *= opacity
        colors.append(rgba)
    return Gradient(kind, ident, units, transform, geometry, spread, np.array(offsets), np.array(colors))


def _stop_property(stop, name):
    for item in (stop.get("style") or "").split(";"):
        key, _, value = item.partition(":")
        if key.strip() == name and value.strip():
            return value.strip()
    value = stop.get(name)
    return value.strip() if value is not None and value.strip() else None


def _offset(text, ident, line):
    if text is None:
        return 0.0
    t = text.strip()
    try:
        value = float(t[:-1]) / 100.0 if t.endswith("%") else float(t)
    except ValueError:
        raise GradientError(f"gradient {ident!r}: stop (line {line}) offset={text!r} is not a number or a "
                            "percentage") from None
    if not math.isfinite(value):
        raise GradientError(f"gradient {ident!r}: stop (line {line}) offset={text!r} is not finite")
    return min(1.0, max(0.0, value))


def _length(text, box, size, ident, key):
    """A gradient coordinate: a number (or a percentage: of 1 in bounding-box units, of `size` in user space)."""
    m = _LENGTH.fullmatch(text)
    if m is None:
        raise GradientError(f"gradient {ident!r}: {key}={text!r} is not a number or a percentage")
    value, unit = float(m.group(1)), m.group(2) or ""
    if not math.isfinite(value):
        raise GradientError(f"gradient {ident!r}: {key}={text!r} is not finite")
    if unit == "%":
        return value / 100.0 * (1.0 if box else size)
    return value * (1.0 if box else UNIT_LENGTHS[unit])


def parse_transform(text: str, ident: str = "") -> np.ndarray:
    """An SVG transform list (``matrix``, ``translate``, ``scale``, ``rotate``, ``skewX``, ``skewY``) as (2, 3)."""
    m = np.eye(3)
    if not text:
        return m[:2]
    pos = 0
    pattern = re.compile(r"[\s,]*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^)]*)\)[\s,]*")
    while pos < len(text):
        found = pattern.match(text, pos)
        if found is None:
            raise GradientError(f"gradient {ident!r}: gradientTransform={text[:80]!r} does not parse")
        pos = found.end()
        name = found.group(1)
        try:
            v = [float(x) for x in re.split(r"[\s,]+", found.group(2).strip()) if x]
        except ValueError:
            raise GradientError(f"gradient {ident!r}: gradientTransform={text[:80]!r} does not parse") from None
        if not all(math.isfinite(x) for x in v):
            raise GradientError(f"gradient {ident!r}: gradientTransform={text[:80]!r} is not finite")
        step = _transform_step(name, v)
        if step is None:
            raise GradientError(f"gradient {ident!r}: gradientTransform {name}({found.group(2)}) has the wrong "
                                "number of values")
        m = m @ step
    return m[:2]


def _transform_step(name, v):
    if name == "matrix" and len(v) == 6:
        a, b, c, d, e, f = v
        return np.array([[a, c, e], [b, d, f], [0.0, 0.0, 1.0]])
    if name == "translate" and len(v) in (1, 2):
        return np.array([[1.0, 0.0, v[0]], [0.0, 1.0, v[1] if len(v) == 2 else 0.0], [0.0, 0.0, 1.0]])
    if name == "scale" and len(v) in (1, 2):
        return np.diag([v[0], v[1] if len(v) == 2 else v[0], 1.0])
    if name == "rotate" and len(v) in (1, 3):
        a = math.radians(v[0])
        r = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])
        if len(v) == 3:
            t = np.array([[1.0, 0.0, v[1]], [0.0, 1.0, v[2]], [0.0, 0.0, 1.0]])
            back = np.array([[1.0, 0.0, -v[1]], [0.0, 1.0, -v[2]], [0.0, 0.0, 1.0]])
            return t @ r @ back
        return r
    if name == "skewX" and len(v) == 1:
        return np.array([[1.0, math.tan(math.radians(v[0])), 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    if name == "skewY" and len(v) == 1:
        return np.array([[1.0, 0.0, 0.0], [math.tan(math.radians(v[0])), 1.0, 0.0], [0.0, 0.0, 1.0]])
    return None


def parse_css_color(text: str) -> tuple[float, float, float, float]:
    """A CSS color (svgelements' parser: #rgb, #rrggbb, rgb(), hsl(), names) as (r, g, b, a) in 0..1.

    Raises
    ------
    ValueError
        Not a color.
    """
    try:
        c = se.Color(text)
    except (ValueError, TypeError):
        raise ValueError(text) from None
    if c.value is None:
        raise ValueError(text)
    return c.red / 255.0, c.green / 255.0, c.blue / 255.0, c.alpha / 255.0


@dataclass(frozen=True)
class PlacedGradient:
    """A part's gradient fill with where it sits: what `read_svg` keeps on a `DrawnPart`.

    Attributes
    ----------
    gradient : Gradient
    matrix : (2, 3) array
        The painted element's transform from its user space to page units, y up
        (the part's ``data["matrix"]``).
    bbox : (4,) array
        The element's bounding box in its user space (x_min, y_min, x_max, y_max).
    fill_opacity : float
        The fill's ``fill-opacity`` (in the part's color, not in these colors).
    """

    gradient: Gradient
    matrix: np.ndarray
    bbox: np.ndarray
    fill_opacity: float = 1.0

    def colors(self, page_points: np.ndarray) -> np.ndarray:
        """Colors at page points (the drawing's user units, y up: `DrawnPart.loops`' space).

        Parameters
        ----------
        page_points : (n, 2) array

        Returns
        -------
        colors : (n, 4) array
            sRGB, straight alpha (stop opacities; not `fill_opacity`).
        """
        to_page = _affine(self.matrix)
        try:
            inverse = np.linalg.inv(to_page)
        except np.linalg.LinAlgError:
            return np.repeat(self.gradient.colors[-1:], len(page_points), axis=0)
        p = np.asarray(page_points, dtype=float).reshape(-1, 2)
        return self.gradient.colors_at(p @ inverse[:2, :2].T + inverse[:2, 2], self.bbox)
