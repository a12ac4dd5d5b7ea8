"""shaders: the GLSL sources shipped as package data (runtime/shaders/*.glsl)."""
from importlib import resources
from typing import Optional

VERSION = "#version 330 core\n"


def source(name: str, defines: Optional[dict] = None) -> str:
    """The text of ``shaders/<name>``, with the GLSL version line and ``#define``s in front."""
    head = "".join(f"#define {k} {v}\n" for k, v in (defines or {}).items())
    return VERSION + head + resources.files(__package__).joinpath("shaders", name).read_text(encoding="utf-8")
