"""toon25d.file_format: the rules of the .glb file shared by its writer and its readers.

A leaf: it imports numpy and the standard library only, never another toon25d layer.
"""
