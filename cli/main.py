"""The `toon25d` command line: one subcommand per module, each a thin wrapper
that validates its arguments and makes one library call.

Errors the user can fix are printed as ``toon25d COMMAND: message`` (no
traceback) and exit with status 1; bad arguments exit with status 2. SIGINT
(Ctrl-C) and SIGTERM stop a command the same way: as an exception, so files
being written are removed and workers stopped, then ``toon25d COMMAND:
interrupted`` (status 130) or ``toon25d COMMAND: terminated (SIGTERM)``
(status 143, 128 + 15).
"""
import argparse
import importlib
import signal
import sys
import threading

from toon25d import __version__
from toon25d.cli.errors import Terminated, UserError
from toon25d.errors import InputError

# Each module defines `add_parser(subparsers)` and `run(args) -> int`.
COMMANDS = [
    "toon25d.cli.cmd_validate",
    "toon25d.cli.cmd_import",
    "toon25d.cli.cmd_export_svg",
    "toon25d.cli.cmd_edit",
    "toon25d.cli.cmd_solve",
    "toon25d.cli.cmd_export",
    "toon25d.cli.cmd_inspect",
    "toon25d.cli.cmd_sheet",
    "toon25d.cli.cmd_paper",
    "toon25d.cli.cmd_view",
    "toon25d.cli.cmd_render",
    "toon25d.cli.cmd_godot_addon",
    "toon25d.cli.cmd_bench",
    "toon25d.cli.cmd_preview",
]


def build_parser():
    parser = argparse.ArgumentParser(prog="toon25d", description=__doc__.split("\n\n")[0])
    parser.add_argument("--version", action="version", version=f"toon25d {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(name).add_parser(sub)
    return parser


def _terminate(signum, frame):
    raise Terminated()


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    # Signal handlers live in the main thread; a SIGTERM ignored from the start stays ignored (as
    # Python leaves an ignored SIGINT).
    handled = (threading.current_thread() is threading.main_thread()
               and signal.getsignal(signal.SIGTERM) is not signal.SIG_IGN)
    if handled:
        previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return int(args.run(args) or 0)
    except (UserError, InputError) as e:
        print(f"toon25d {args.command}: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"toon25d {args.command}: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print(f"toon25d {args.command}: terminated (SIGTERM)", file=sys.stderr)
        return 128 + signal.SIGTERM
    except BrokenPipeError:
        return 1
    finally:
        if handled:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


if __name__ == "__main__":
    sys.exit(main())
