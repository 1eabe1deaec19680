"""``hingeline`` command line: a thin layer over the public API.

Each sub-command lives in its own module under :mod:`hingeline.commands` and defines
``register(subparsers)``; modules are discovered, so adding a command touches no other file.
Bad input is reported as one line on stderr with exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import pkgutil
import sys
import warnings

from . import __version__, commands
from .errors import HingelineError, warning_kind


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hingeline",
        description="Compare SHA, EMA and EHA flight-control actuation architectures "
        "by flying them inside JSBSim.",
    )
    parser.add_argument("--version", action="version", version=f"hingeline {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        importlib.import_module(f"{commands.__name__}.{info.name}").register(sub)
    return parser


def _install_warning_printer() -> None:
    """Print each kind of model warning once, as one line (e.g. 7 pumps extrapolated)."""
    seen: set[str] = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = str(message)
        kind = warning_kind(text)
        if kind in seen:
            return
        seen.add(kind)
        print(f"hingeline: warning: {text}", file=sys.stderr)

    warnings.showwarning = show


def main(argv: list[str] | None = None) -> int:
    _install_warning_printer()
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        rc = args.func(args)
    except HingelineError as e:
        print(f"hingeline {args.command}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # a file or folder the system refused (permissions, disk full, …)
        name = f"{e.filename}: " if e.filename else ""
        print(f"hingeline {args.command}: error: {name}{e.strerror or e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"hingeline {args.command}: interrupted; finished results are kept", file=sys.stderr)
        return 130
    return int(rc or 0)


def run() -> int:
    """The ``hingeline`` command: :func:`main`, then an exit without the interpreter's final
    garbage collections over every object alive (numba's compiler state above all): they
    took ≈ 0.4 s of every command that flew or replayed, measured from the last output to the
    process's end (0.42 s → 0.05 s). Objects are still released, files closed and exit
    handlers run; only the cyclic collector skips what exists now."""
    rc = main()
    gc.freeze()
    return rc


if __name__ == "__main__":
    sys.exit(run())
