"""Files of the paper report (figures, the Markdown) written whole or not at all.

The project's one atomic writer (`toon25d.runtime.atomic_files.write_atomic`: a temporary
file of our own naming in the same folder, then a rename), under the name the report uses.
"""
from toon25d.runtime.atomic_files import write_atomic as write_atomically

__all__ = ["write_atomically"]
