"""toon25d.cli: the command line (``toon25d COMMAND ...``), one thin module per command.

Commands parse and check their arguments, make library calls and print; advice in terms of
flags (``--step``, ``--refine off``) is given here, from the library's error codes.
"""
