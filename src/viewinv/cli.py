"""The ``viewinv`` command line.

Each subcommand is a module in :mod:`viewinv.commands` that defines
``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``.
The modules are found by name, so adding a command means adding a module
(modules whose names start with ``_`` are helpers, not commands).

Errors that viewinv raises on purpose (:class:`~viewinv.errors.ViewinvError`)
and unreadable files become one line on stderr and exit status 2; no
traceback is shown for them.
"""

import argparse
import importlib
import os
import pkgutil
import sys

from viewinv import __version__, commands
from viewinv.errors import ViewinvError

__all__ = ["OneLineParser", "build_parser", "main"]

EXIT_BAD_INPUT = 2


def _command_modules():
    names = sorted(
        m.name
        for m in pkgutil.iter_modules(commands.__path__)
        if not m.ispkg and not m.name.startswith("_")
    )
    return {
        name.replace("_", "-"): importlib.import_module(f"viewinv.commands.{name}")
        for name in names
    }


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, like every other viewinv error.

    ``viewinv count: error: argument --points: must be a positive integer,
    got '0'`` and exit status 2; ``--help`` still prints the usage.
    """

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="viewinv",
        description="Machine-checked view invariants for an observer on a line "
        "(McKee, Derksen, Christian, JGCD 2022).",
    )
    parser.add_argument("--version", action="version", version=f"viewinv {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, module in _command_modules().items():
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run, _parser=p)
    return parser


def _refuse_unknown(parser, args, argv: list[str], unknown: list[str]):
    """Refuse unknown options, named by the parser they were given to.

    ``viewinv count line --bogus`` is the count command's error; ``viewinv
    --bogus count line`` is viewinv's own.
    """
    command_at = argv.index(args.command) if args.command in argv else len(argv)
    before = [token for token in unknown if token in argv[:command_at]]
    (parser if before else args._parser).error(f"unrecognized arguments: {' '.join(unknown)}")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:
        _refuse_unknown(parser, args, sys.argv[1:] if argv is None else list(argv), unknown)
    try:
        return int(args._run(args) or 0)
    except ViewinvError as exc:
        print(f"viewinv {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # The reader went away (e.g. `| head`): stop quietly, as Unix tools do.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except OSError as exc:
        print(f"viewinv {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"viewinv {args.command}: interrupted", file=sys.stderr)
        return 130
