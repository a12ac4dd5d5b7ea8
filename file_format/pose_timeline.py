"""pose_timeline: which baked poses a time reads, and with what weights (file-format.md 5).

Pure Python over floats: a frame calls this once.
"""
import math
from collections.abc import Sequence


def pose_shares(t: float, times: Sequence[float], loop: bool, duration: float) -> list[tuple[int, float]]:
    """The poses around time `t` and their linear blend weights.

    Parameters
    ----------
    t : float
        Seconds.
    times : sequence of float
        Pose times, increasing.
    loop : bool
        Whether the last pose blends back into the first over
        ``times[0] + duration - times[-1]``.
    duration : float
        Length of one loop (seconds).

    Returns
    -------
    shares : list of (int, float)
        One or two (pose index, weight), weights summing to 1.
    """
    n = len(times)
    if n == 1:
        return [(0, 1.0)]
    if loop and duration > 0:
        t = times[0] + math.fmod(t - times[0], duration)
        if t < times[0]:
            t += duration
        if t >= times[n - 1]:
            gap = times[0] + duration - times[n - 1]
            u = (t - times[n - 1]) / gap if gap > 0 else 0.0
            return [(n - 1, 1.0 - u), (0, u)]
    if t <= times[0]:
        return [(0, 1.0)]
    if t >= times[n - 1]:
        return [(n - 1, 1.0)]
    p = 0
    while p + 1 < n and times[p + 1] <= t:
        p += 1
    u = (t - times[p]) / (times[p + 1] - times[p])
    return [(p, 1.0 - u), (p + 1, u)]
