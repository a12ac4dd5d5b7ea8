"""shaders: the GLSL sources shipped as package data (runtime/shaders/*.glsl)."""
from importlib import resources

VERSION = "#version 330 core\n"


def source(name, defines=None):
    """The text of ``shaders/<name>``, with the GLSL version line and ``#define``s in front."""
    head = "".join(f"#define {k} {v}\n" for k, v in (defines or {}).items())
    return VERSION + head + resources.files(__package__).joinpath("shaders", name).read_text(encoding="utf-8")
