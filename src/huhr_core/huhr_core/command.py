"""The ``huhr`` command's contract for every subcommand: a user mistake is one line and exit 2.

Each package adds its subcommands with an ``add_parser(subparsers)`` hook (the ``huhr.commands``
entry-point group, huhr_bringup.cli). ``dispatch`` runs a parsed command: a HuhrError (a bad
parameter, a missing file) prints ``huhr: error: ...`` on stderr and returns 2, with no traceback.
``main_with`` builds a parser from some hooks only, so that a package tests its own subcommands
without the command that gathers them all.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from huhr_core.errors import HuhrError

Hook = Callable[[Any], None]
"""``add_parser(subparsers)``: registers one package's subcommands."""


def dispatch(args: argparse.Namespace) -> int:
    """Run the subcommand ``args.func``; its status, or 2 after one line on a HuhrError."""
    try:
        return int(args.func(args))
    except HuhrError as exc:
        print(f"huhr: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `huhr bag info BAG | head`: the reader left; not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 0


def parser_with(hooks: Iterable[Hook], prog: str = "huhr", description: str | None = None) -> argparse.ArgumentParser:
    """A parser whose subcommands are those the ``hooks`` add."""
    parser = argparse.ArgumentParser(prog=prog, description=description)
    sub = parser.add_subparsers(dest="command", required=True)
    for hook in hooks:
        hook(sub)
    return parser


def main_with(hooks: Iterable[Hook], argv: Sequence[str]) -> int:
    """Parse ``argv`` with the ``hooks``' subcommands only and run it (``dispatch``)."""
    return dispatch(parser_with(hooks).parse_args(list(argv)))
