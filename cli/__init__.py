"""toon25d: view-dependent 2.5D cartoon characters, baked into glTF for games.

Subpackages: `toon25d.core` (the method), `toon25d.exporter` (glTF),
`toon25d.runtime` (the player; reads only the file).
"""
__version__ = "0.1.0"
