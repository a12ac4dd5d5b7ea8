"""How fast the player plays a file, against its quality bars and against solving per frame.

`bench_file` times, offscreen (EGL), the player's frames per second (each frame a new view of a
turntable in smooth mode: the update, the upload and the draws), the rate of drawing the same
triangles statically (placed once on the CPU, same passes, nothing per frame) as its limit, the
per-frame update alone in microseconds, and the cost of solving the view per frame with the core
solver instead. The player and the static baseline are timed in alternating bursts, so a shared
machine's load hits both alike: FPS is the best burst (with the median), the player / static
fraction the median of the back-to-back pairs.
"""
import os
import time
from typing import Optional, Sequence

from toon25d.core import ModelError, euler_to_matrix, model_precompute, read_model
from toon25d.errors import InputError
from toon25d.runtime import Character, Offscreen, Player, bench

# The player's quality bars.
GOALS = {"fps": 300.0, "static_fraction": 0.80, "update_us": 50.0, "solver_ratio": 100.0}


def solver_cost(model_path: str, views: Sequence[tuple], repeats: int = 3) -> float:
    """Microseconds to solve one view with the core solver (one view per call, as a per-frame player would)."""
    try:
        model = read_model(model_path)
    except ModelError as e:
        raise InputError("\n".join(f"{model_path}: {p}" for p in e.problems)) from None
    solver = model_precompute(model)
    Rs = [euler_to_matrix(y, p, r)[None] for y, p, r in views]
    solver.evaluate(Rs[0])
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for R in Rs:
            solver.evaluate(R)
        best = min(best, (time.perf_counter() - t0) / len(Rs) * 1e6)
    return best


def bench_file(character: Character, model_path: Optional[str] = None, size: tuple = (512, 512), samples: int = 0,
               bursts: int = 12, frames: int = 60) -> dict:
    """Every figure for one loaded file (a `Character`), as a dict (see `report_lines` for what they
    mean); `model_path`, its source model, for the cost of solving instead. Raises
    `toon25d.runtime.RenderError` where no GL context can be made."""
    player = Player(character)
    off = Offscreen(character, size, samples)
    views = bench.turntable_views()
    frames_static = [player.update(*v).copy() for v in views]
    static = bench.StaticDrawer(off, frames_static)
    rates = bench.interleaved_rates({"player": bench.player_step(off, player, views), "static": static.draw},
                                    off.ctx.finish, frames=frames, bursts=bursts)
    static.release()
    update_smooth = bench.update_cost(player, mode="smooth")
    update_limited = bench.update_cost(player, mode="limited")
    info = off.ctx.info
    result = {
        "file": None, "model": character.name, "parts": character.part_count,
        "triangles": character.triangle_count, "vertices": character.vertex_count,
        "morph_targets": sum(len(p.targets) for p in character.parts), "cells": character.cell_count,
        "poses": len(character.poses), "size": list(size), "samples": off.samples,
        "renderer": info.get("GL_RENDERER"), "cpus": os.cpu_count(), "load_average": list(os.getloadavg()),
        "fps": rates["player"]["best"], "fps_median": rates["player"]["median"],
        "static_fps": rates["static"]["best"], "static_fps_median": rates["static"]["median"],
        "static_fraction": bench.paired_ratio(rates, "player", "static"),
        "static_fraction_best": rates["player"]["best"] / rates["static"]["best"],
        "update_us": update_smooth, "update_limited_us": update_limited,
        "solve_us": None, "solver_ratio": None, "goals": GOALS,
    }
    off.release()
    if model_path:
        solve = solver_cost(model_path, views[:24])
        result["solve_us"] = solve
        result["solver_ratio"] = solve / update_smooth
    result["met"] = {
        "fps": result["fps"] >= GOALS["fps"],
        "static_fraction": result["static_fraction"] >= GOALS["static_fraction"],
        "update_us": result["update_us"] < GOALS["update_us"],
        "solver_ratio": None if result["solver_ratio"] is None else result["solver_ratio"] >= GOALS["solver_ratio"],
    }
    return result


def report_lines(r: dict) -> list:
    """The figures as a small table, one line each, with the goal and whether it is met."""
    def ok(met):
        return "n/a" if met is None else ("ok" if met else "MISSED")

    w, h = r["size"]
    lines = [
        f"{r['model']}: {r['parts']} parts, {r['triangles']} triangles, {r['vertices']} vertices, "
        f"{r['morph_targets']} morph targets, {r['cells']} cells x {r['poses']} poses",
        f"{r['renderer']}, {r['cpus']} CPUs, load average {r['load_average'][0]:.2f}; {w}x{h}, "
        f"{r['samples'] or 'no'} multisampling",
        f"player FPS             {r['fps']:9.0f}   (median {r['fps_median']:.0f})   goal >= {GOALS['fps']:.0f}"
        f"   {ok(r['met']['fps'])}",
        f"static FPS (limit)     {r['static_fps']:9.0f}   (median {r['static_fps_median']:.0f})",
        f"player / static        {100 * r['static_fraction']:8.1f}%   (best / best {100 * r['static_fraction_best']:.1f}%)"
        f"   goal >= {100 * GOALS['static_fraction']:.0f}%   {ok(r['met']['static_fraction'])}",
        f"update (smooth)        {r['update_us']:8.1f} us   (limited {r['update_limited_us']:.1f} us)"
        f"   goal < {GOALS['update_us']:.0f} us   {ok(r['met']['update_us'])}",
    ]
    if r["solve_us"] is None:
        lines.append("solver per frame       n/a (no source model given)")
    else:
        lines.append(f"solver per frame       {r['solve_us']:8.0f} us   = {r['solver_ratio']:.0f}x the update"
                     f"   goal >= {GOALS['solver_ratio']:.0f}x   {ok(r['met']['solver_ratio'])}")
    return lines
