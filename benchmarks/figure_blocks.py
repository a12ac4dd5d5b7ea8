"""Benchmark figures kept in marked blocks of README.md and docs/*.md, written by the benchmarks.

A figure block is the text between two marker lines::

    <!-- bench:player:begin -->
    | figure | measured | goal |
    ...
    <!-- bench:player:end -->

Each benchmark owns the blocks named after it and rewrites them with ``--write-docs``
(`publish`): every file that shows a block holds the same text, so a figure cannot read one
value in the README and another in a doc page. The prose around a block is written by hand and
names no figure of its own. ``tests/test_docs_figures.py`` checks that every block is well formed
and that the copies of one block are identical.
"""
from __future__ import annotations

import glob
import os
import re
import tempfile
from dataclasses import dataclass

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
MARKER = re.compile(r"^<!-- bench:(?P<name>[^:\s]*):(?P<end>begin|end) -->$")
NAME = re.compile(r"^[a-z0-9][a-z0-9_-]*$")
# Marker-like lines that MARKER misses (spacing, case, a stray colon) are refused rather than
# ignored, so a mistyped marker cannot hide a block from the consistency check.
LOOSE_MARKER = re.compile(r"<!--\s*bench\s*:", re.IGNORECASE)


class BlockError(ValueError):
    """A malformed figure block: a marker without its partner, nested blocks, a bad name."""


@dataclass(frozen=True)
class Block:
    """One figure block of a text: its name, its body (the lines between the markers, joined by
    newlines, no trailing newline) and the 1-based line number of its begin marker."""

    name: str
    body: str
    line: int


def begin_marker(name: str) -> str:
    """The line that opens block `name`."""
    return f"<!-- bench:{name}:begin -->"


def end_marker(name: str) -> str:
    """The line that closes block `name`."""
    return f"<!-- bench:{name}:end -->"


def find_blocks(text: str, where: str = "text") -> list[Block]:
    """Every figure block of a text, in order.

    Parameters
    ----------
    text : str
        A markdown file's contents.
    where : str
        The file's name, for the messages.

    Returns
    -------
    blocks : list of Block

    Raises
    ------
    BlockError
        A marker line that is not exactly a begin or end marker, a name that is not lower-case
        letters, digits, ``-`` and ``_``, an end without its begin (or of another block), a block
        opened inside another, or a block left open at the end.
    """
    blocks, open_name, open_line, body = [], None, 0, []
    for number, line in enumerate(text.split("\n"), 1):
        m = MARKER.match(line)
        if m is None:
            if LOOSE_MARKER.search(line):
                raise BlockError(f"{where}:{number}: not a figure marker line: {line.strip()!r}"
                                 f" (expected {begin_marker('NAME')!r} or {end_marker('NAME')!r} alone on a line)")
            if open_name is not None:
                body.append(line)
            continue
        name = m.group("name")
        if not NAME.match(name):
            raise BlockError(f"{where}:{number}: bad block name {name!r} (lower-case letters, digits, '-', '_')")
        if m.group("end") == "begin":
            if open_name is not None:
                raise BlockError(f"{where}:{number}: block {name!r} begins inside block {open_name!r}"
                                 f" (opened at line {open_line})")
            open_name, open_line, body = name, number, []
        else:
            if open_name != name:
                raise BlockError(f"{where}:{number}: end of block {name!r} without its begin"
                                 + (f" (block {open_name!r} is open)" if open_name else ""))
            blocks.append(Block(name, "\n".join(body), open_line))
            open_name = None
    if open_name is not None:
        raise BlockError(f"{where}:{open_line}: block {open_name!r} is never closed")
    return blocks


def replace_block(text: str, name: str, body: str) -> str:
    """The text with every block `name` holding `body` instead (the markers and the rest kept).

    Raises
    ------
    BlockError
        The text is malformed (`find_blocks`), has no block `name`, or `body` holds a marker.
    """
    if not NAME.match(name):
        raise BlockError(f"bad block name {name!r} (lower-case letters, digits, '-', '_')")
    body = body.rstrip("\n")
    if any(MARKER.match(line) or LOOSE_MARKER.search(line) for line in body.split("\n")):
        raise BlockError(f"the body of block {name!r} holds a figure marker")
    if name not in {b.name for b in find_blocks(text)}:
        raise BlockError(f"no block {name!r}")
    out, inside = [], False
    for line in text.split("\n"):
        if line == begin_marker(name):
            out += [line] + ([body] if body else [])
            inside = True
        elif line == end_marker(name):
            out.append(line)
            inside = False
        elif not inside:
            out.append(line)
    return "\n".join(out)


def write_text_atomic(path: str, text: str) -> None:
    """Write `text` to `path` whole or not at all: a temporary file beside it, then a rename (a
    reader never sees half a file; the file's permission bits are kept)."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".figures-", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        if os.path.exists(path):
            os.chmod(tmp, os.stat(path).st_mode & 0o7777)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def write_block(path: str, name: str, body: str) -> bool:
    """Rewrite block `name` of the file at `path` with `body`, atomically; True if the file changed."""
    with open(path, encoding="utf-8", newline="") as f:
        text = f.read()
    new = replace_block(text, name, body)
    if new == text:
        return False
    write_text_atomic(path, new)
    return True


def doc_files(repo: str = REPO) -> list[str]:
    """The files that may show figure blocks: README.md and docs/*.md."""
    paths = [os.path.join(repo, "README.md")] + sorted(glob.glob(os.path.join(repo, "docs", "*.md")))
    return [p for p in paths if os.path.isfile(p)]


def publish(name: str, body: str, repo: str = REPO) -> list[str]:
    """Write block `name` with `body` into every doc file that shows it.

    Returns
    -------
    written : list of str
        The files that changed, relative to `repo`.

    Raises
    ------
    BlockError
        No doc file shows block `name`, or one is malformed (nothing is written then).
    """
    shown = []
    for path in doc_files(repo):
        with open(path, encoding="utf-8", newline="") as f:
            text = f.read()
        if name in {b.name for b in find_blocks(text, os.path.relpath(path, repo))}:
            shown.append(path)
    if not shown:
        raise BlockError(f"no doc file shows block {name!r} (add {begin_marker(name)!r} and {end_marker(name)!r})")
    return [os.path.relpath(p, repo) for p in shown if write_block(p, name, body)]


def table(header: tuple[str, ...], rows: list[tuple[str, ...]], right: bool = False) -> str:
    """A markdown table: a header row, its rule (columns right-aligned with `right`), the rows."""
    rule = "---:" if right else "---"
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(rule for _ in header) + " |"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def figure(x: float, unit: str = "") -> str:
    """A measured value to three significant figures, thousands grouped (``0.71 s``, ``4,051 us``)."""
    text = f"{x:.3g}" if abs(x) < 1000 else f"{round(x):,}"
    return f"{text} {unit}".rstrip()


def conditions(load_average: float | None, extra: str = "") -> str:
    """The caption line under a block's table: where and under what load the figures were taken
    (they follow the load of a shared machine)."""
    load = "quiet (load average not recorded)" if load_average is None else f"load average {load_average:.1f}"
    return f"*The project's 2-core machine, {load}{'; ' + extra if extra else ''}.*"
