"""The tree is clean by the project's ruff configuration, and the library's public functions carry
type hints.

Ruff's rules and exceptions live in pyproject.toml (``[tool.ruff]``); an exception in the code is
a ``# noqa: RULE`` with its reason. The type-hint check is ours: ruff's annotation rules cannot
tell a public function from a private one, and only the public API is promised hints.
"""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# The library's layers (the package root is api/); the command line and scripts are not API.
LIBRARY = ("api", "file_format", "core", "exporter", "runtime", "authoring", "reports")


def test_ruff_finds_nothing():
    res = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "--output-format", "concise", "."],
                         cwd=REPO, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout[-6000:] + res.stderr[-2000:]


def _public_modules():
    for layer in LIBRARY:
        for path in sorted((REPO / layer).rglob("*.py")):
            parts = path.relative_to(REPO).parts
            if any(p.startswith("_") and p != "__init__.py" for p in parts):
                continue
            yield path


def _missing_hints(function, method):
    """The parameters (and "return") of a def that have no annotation."""
    args = function.args
    params = args.posonlyargs + args.args + args.kwonlyargs
    if method and params and params[0].arg in ("self", "cls"):
        params = params[1:]
    missing = [a.arg for a in params if a.annotation is None]
    missing += [f"*{a.arg}" for a in (args.vararg, args.kwarg) if a is not None and a.annotation is None]
    if function.returns is None and function.name != "__init__":
        missing.append("return")
    return missing


def public_functions_without_hints(path, root=REPO):
    """``module.py:LINE name (missing ...)`` for every public function or method of a public class
    in the module at `path` that lacks a type hint."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []

    def visit(body, owner):
        for node in body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                public = not node.name.startswith("_") or node.name == "__init__"
                decorated = {d.id if isinstance(d, ast.Name) else getattr(d, "attr", "") for d in node.decorator_list}
                if owner is not None and "__init__" == node.name and not node.args.args[1:] and not node.args.kwonlyargs:
                    continue
                if public and not decorated & {"overload"}:
                    missing = _missing_hints(node, owner is not None and "staticmethod" not in decorated)
                    if missing:
                        name = f"{owner}.{node.name}" if owner else node.name
                        found.append(f"{path.relative_to(root)}:{node.lineno} {name} (missing {', '.join(missing)})")
            elif isinstance(node, ast.ClassDef) and not node.name.startswith("_") and owner is None:
                visit(node.body, node.name)

    visit(tree.body, None)
    return found


def test_public_functions_have_type_hints():
    missing = [line for path in _public_modules() for line in public_functions_without_hints(path)]
    assert not missing, f"{len(missing)} public functions without full type hints:\n" + "\n".join(missing[:80])


@pytest.mark.parametrize("source, expected", [
    ("def f(a, b: int) -> int:\n    return 1\n", ["f (missing a)"]),
    ("def f(a: int):\n    pass\n", ["f (missing return)"]),
    ("def _f(a):\n    pass\n", []),
    ("class C:\n    def m(self, x) -> None:\n        pass\n    def _p(self, y):\n        pass\n", ["C.m (missing x)"]),
    ("class _C:\n    def m(self, x):\n        pass\n", []),
    ("def f(*args, **kw) -> None:\n    pass\n", ["f (missing *args, *kw)"]),
])
def test_the_hint_check_sees_what_is_missing(tmp_path, source, expected):
    """The check itself, on small modules: it names exactly the public defs that lack hints."""
    path = tmp_path / "probe.py"
    path.write_text(source, encoding="utf-8")
    found = [line.split(" ", 1)[1] for line in public_functions_without_hints(path, root=tmp_path)]
    assert found == expected
