"""atomic_write: the exporter's name for toon25d's one atomic writer, `toon25d.runtime.atomic_files`:
a file appears whole or not at all.

The bytes go to a temporary file ``.<name>.toon25d-<pid>-<12 hex digits>.tmp`` in the target's
folder, are fsynced, and `os.replace` puts the file in place; on any exception the temporary file is
removed and the target left as it was. A hard kill can leave a temporary file, never a partial
target; `remove_stale_temporaries` removes those (see `toon25d.runtime.atomic_files`).
"""
from toon25d.runtime.atomic_files import TEMP_NAME, WriteError, remove_stale_temporaries, write_atomic

__all__ = ["TEMP_NAME", "WriteError", "remove_stale_temporaries", "write_atomic"]
