"""Command line: ``sprayplan plan | batch | serve | resume | fit | pattern | upload | pump-guard | demo |
experiment``,
one module per command.

Errors in the input print one line, ``sprayplan: error: ...``, and exit with code 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import SprayplanError
from . import batch, demo, experiment, fit, guard, pattern, plan, resume, serve, upload

EXIT_USAGE = 2
COMMANDS = (plan, batch, serve, resume, fit, pattern, upload, guard, demo, experiment)


class _Version(argparse.Action):
    """``--version``, looked up only when asked for (``importlib.metadata`` takes 20 ms to
    import, a tenth of a small plan)."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        from importlib.metadata import version

        print(f"sprayplan {version('sprayplan')}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sprayplan", description="Coverage path planning for spraying drones."
    )
    parser.add_argument("--version", action=_Version, nargs=0, help="show the version and exit")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    commands = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except SprayplanError as exc:
        if args.debug:
            raise
        print(f"sprayplan: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        if args.debug:
            raise
        print(f"sprayplan: error: {exc.filename or ''}: {exc.strerror}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("sprayplan: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
