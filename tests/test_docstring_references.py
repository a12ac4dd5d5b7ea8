"""Every module, test file and repository path that a docstring or comment of the package names exists.

Scanned: the docstrings (module, class, function) and the ``#`` comments of every ``*.py`` file in
the package's folders, and the comments of their JavaScript, GDScript and shader files (not the
vendored three.js). Checked:

* a backquoted dotted name ``toon25d.x.y`` is an importable module, or an attribute of one;
* a test file ``tests/test_*.py`` (or a bare ``test_*.py``) is in tests/;
* a path under one of the repository's top-level folders (``runtime/web/load.js``,
  ``exporter/bake.py``) is a file or folder of the repository; ``tests/export_models.big_doc``,
  a module's name, stands for ``tests/export_models.py``.

A failure lists every stale reference as ``file:line: reference: why``.
"""
import ast
import importlib
import io
import re
import tokenize
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PACKAGE_FOLDERS = ("core", "exporter", "runtime", "authoring", "reports", "cli", "api", "file_format")
TOP_FOLDERS = PACKAGE_FOLDERS + ("tests", "benchmarks", "samples", "tools", "docs", "requirements")

DOTTED = re.compile(r"`+(toon25d(?:\.[A-Za-z_]\w*)+)")
TEST_FILE = re.compile(r"(?<![\w/.-])(?:tests/)?(test_\w+\.py)\b")
# A repository path: a top-level folder, then at least one more component; not inside a URL or a
# longer path, and not a pattern (`samples/make_<name>.py`, `samples/*.toon.json`).
PATH = re.compile(r"(?<![\w/.:-])((?:%s)/[\w./-]*[\w/])(?![\w<*{])" % "|".join(TOP_FOLDERS))


def texts(path):
    """(line, text) of every docstring and comment of a Python file."""
    source = path.read_text(encoding="utf-8")
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                out.append((body[0].value.lineno, body[0].value.value))
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            out.append((tok.start[0], tok.string))
    return out


OTHER_SOURCES = {".js": "//", ".mjs": "//", ".glsl": "//", ".gdshaderinc": "//", ".gdshader": "//", ".gd": "#"}


def comment_texts(path):
    """(line, text) of every comment line of a JavaScript, GDScript or shader file: from the
    comment mark to the end of the line, and the lines of a ``/* ... */`` block."""
    mark = OTHER_SOURCES[path.suffix]
    out, in_block = [], False
    for number, line in enumerate(path.read_text(encoding="utf-8").split("\n"), 1):
        stripped = line.strip()
        if mark == "//" and (in_block or stripped.startswith("/*")):
            out.append((number, stripped))
            in_block = "*/" not in stripped
        elif mark in line:
            out.append((number, line[line.index(mark):]))
    return out


def sources():
    """(path, [(line, text)]) of every scanned file of the package's folders."""
    for folder in PACKAGE_FOLDERS:
        for path in sorted((REPO / folder).rglob("*")):
            if "vendor" in path.relative_to(REPO).parts or not path.is_file():
                continue
            if path.suffix == ".py":
                yield path, texts(path)
            elif path.suffix in OTHER_SOURCES:
                yield path, comment_texts(path)


def resolves(dotted):
    """Why `dotted` does not name a module or an attribute of one, or None if it does."""
    parts = dotted.split(".")
    for k in range(len(parts), 0, -1):
        module_name = ".".join(parts[:k])
        try:
            obj = importlib.import_module(module_name)
        except ModuleNotFoundError as e:
            if e.name is not None and not module_name.startswith(e.name):
                return f"importing {module_name} fails: {e}"
            continue
        except Exception as e:  # noqa: BLE001  a module that exists but fails to import is stale for the reader too
            return f"importing {module_name} fails: {type(e).__name__}: {e}"
        for attr in parts[k:]:
            if not hasattr(obj, attr):
                return f"{'.'.join(parts[:k])} has no attribute {'.'.join(parts[k:])!r}"
            obj = getattr(obj, attr)
        return None
    return "no such module"


def stale_references():
    """Every stale reference of the package's docstrings and comments, as 'file:line: ref: why'."""
    stale = []
    tests = {p.name for p in (REPO / "tests").glob("test_*.py")}
    for path, found in sources():
        rel = path.relative_to(REPO)
        for line, text in found:

            def at(m, rel=rel, line=line, text=text):
                """Where match `m` is: the file and the line of the text it is in."""
                return f"{rel}:{line + text.count(chr(10), 0, m.start())}"

            for m in DOTTED.finditer(text):
                why = resolves(m.group(1))
                if why:
                    stale.append(f"{at(m)}: `{m.group(1)}`: {why}")
            for m in TEST_FILE.finditer(text):
                if m.group(1) not in tests:
                    stale.append(f"{at(m)}: {m.group(0)}: no such test file")
            for m in PATH.finditer(text):
                ref = m.group(1).rstrip(".")
                if ref.startswith("tests/test_"):
                    continue  # checked as a test file above
                module, _, attr = ref.rpartition(".")
                if not (REPO / ref).exists() and not (attr.isidentifier() and (REPO / f"{module}.py").is_file()):
                    stale.append(f"{at(m)}: {ref}: no such file or folder")
    return stale


def test_references_in_docstrings_and_comments_exist():
    stale = stale_references()
    assert not stale, f"{len(stale)} stale references in docstrings and comments:\n" + "\n".join(stale)


def test_the_scanner_finds_each_kind(tmp_path):
    text = ("`toon25d.core.read_model` and ``toon25d.nothing_here``; tests/test_nowhere.py and "
            "runtime/web/nowhere.js; not https://example.org/docs/x, samples/make_<name>.py or samples/*.toon.json")
    assert DOTTED.findall(text) == ["toon25d.core.read_model", "toon25d.nothing_here"]
    assert [m.group(1) for m in TEST_FILE.finditer(text)] == ["test_nowhere.py"]
    assert [m.group(1) for m in PATH.finditer(text)] == ["tests/test_nowhere.py", "runtime/web/nowhere.js"]
    assert resolves("toon25d.core.read_model") is None
    assert resolves("toon25d.nothing_here") == "toon25d has no attribute 'nothing_here'"
    assert resolves("toon25d.core.no_such_name") == "toon25d.core has no attribute 'no_such_name'"
