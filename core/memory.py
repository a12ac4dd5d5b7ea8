"""How much memory a command may ask for: the limit the bake and the renderer check their estimates against.

The limit is `FRACTION` of the memory available now: Linux's ``MemAvailable``
(``/proc/meminfo``: free memory plus what the page cache can give back), or
``os.sysconf`` free pages elsewhere, lowered to what a cgroup (a container) still
allows. A fifth is left for the rest of the machine and for the estimates' own
error. ``TOON25D_MEMORY_LIMIT`` (bytes, or with a unit: ``512M``, ``8GiB``)
replaces it, for machines whose memory is shared in ways this cannot see, and for
tests that must give the same answer on any machine.
"""
import os
import re
from typing import Optional

FRACTION = 0.8
ENV = "TOON25D_MEMORY_LIMIT"
_UNITS = {"": 1, "k": 1 << 10, "m": 1 << 20, "g": 1 << 30, "t": 1 << 40}


def parse_bytes(text: str) -> int:
    """``"8G"``, ``"8GiB"``, ``"512 MB"``, ``"1000000"`` -> bytes (binary units); ValueError otherwise."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([kKmMgGtT]?)(?:i?[bB])?\s*", str(text))
    if not m:
        raise ValueError(f"expected a size in bytes such as 8G or 512MiB, got {text!r}")
    value = float(m.group(1)) * _UNITS[m.group(2).lower()]
    if not value > 0 or value == float("inf"):
        raise ValueError(f"expected a positive size in bytes, got {text!r}")
    return int(value)


def format_bytes(n: float) -> str:
    """Bytes as ``1.5 GiB``, ``300 MiB`` or ``12 KiB``."""
    n = float(n)
    for unit, size in (("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.3g} {unit}" if n / size < 1000 else f"{n / size:,.0f} {unit}"
    return f"{int(n)} bytes"


def _meminfo_available():
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _sysconf_available():
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _read_int(path):
    try:
        with open(path) as f:
            text = f.read().strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None


def _cgroup_room():
    """What the process's cgroup still allows (v2, then v1), or None when unlimited or unknown."""
    for limit, usage in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                         ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        cap, used = _read_int(limit), _read_int(usage)
        # v1 writes "no limit" as a number near 2^63.
        if cap is not None and cap < 1 << 60:
            return max(0, cap - (used or 0))
    return None


def available_memory() -> Optional[int]:
    """Bytes this process can still allocate without swapping, as well as can be told; None if unknown."""
    found = [m for m in (_meminfo_available() or _sysconf_available(), _cgroup_room()) if m is not None]
    return min(found) if found else None


def memory_limit() -> tuple[Optional[int], str]:
    """(bytes, how it was set) that one command may ask for: see the module notes.

    Returns
    -------
    limit : int or None
        None when nothing is known (then nothing is refused).
    source : str
        Said in messages: ``"80% of the 20.1 GiB available"`` or ``"TOON25D_MEMORY_LIMIT"``.

    Raises
    ------
    ValueError
        When ``TOON25D_MEMORY_LIMIT`` is set but is not a size.
    """
    text = os.environ.get(ENV, "").strip()
    if text:
        try:
            return parse_bytes(text), f"{ENV}={text}"
        except ValueError as e:
            raise ValueError(f"{ENV}: {e}") from None
    available = available_memory()
    if available is None:
        return None, "unknown"
    return int(FRACTION * available), f"{FRACTION:.0%} of the {format_bytes(available)} available"
