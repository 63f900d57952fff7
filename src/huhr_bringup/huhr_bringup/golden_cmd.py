"""``huhr golden list|check|regenerate``: the golden bags of bags/golden/ (huhr_eval.golden).

The command lives here, above the evaluation package, because ``regenerate`` records each
scenario on the stack that ``huhr run`` starts (huhr_bringup.run.run_stack).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from huhr_eval import golden
from huhr_eval.replay import add_comparison_options, tolerance_of


def _cmd(args: argparse.Namespace) -> int:
    root = Path(args.dir)
    if args.action == "list":
        return golden.list_bags(root, args.params)
    names = golden.golden_names(root, args.names)
    if args.action == "check":
        return golden.check(root, names, tolerance_of(args))
    from huhr_bringup.run import run_stack  # the whole stack's imports, only to record

    return golden.regenerate(root, names, run_stack, args.params)


def add_parser(sub: Any) -> None:
    """Register ``huhr golden``."""
    g = sub.add_parser("golden", help="the golden bags of bags/golden/: list, check (replay) or regenerate them",
                       description=golden.__doc__.split("\n\n")[0])
    g.add_argument("action", choices=("list", "check", "regenerate"))
    g.add_argument("names", nargs="*", help="golden bags (default: all)")
    g.add_argument("--dir", default=str(golden.DEFAULT_DIR), help="the golden directory (default: bags/golden, from the repository root)")
    g.add_argument("--params", default=None, help="list, regenerate: parameter file (default: the installed one)")
    add_comparison_options(g)
    g.set_defaults(func=_cmd)
