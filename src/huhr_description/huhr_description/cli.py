"""``huhr urdf``: write the URDF of a parameter file.

    huhr urdf [--params FILE] [-o FILE]

The URDF goes to stdout, or to FILE with ``-o``. The parameter file defaults to the installed one
(or $HUHR_PARAMS). A parameter file that breaks a rule, or an output file that cannot be written,
is one line and exit 2 (huhr_core.command).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from huhr_core.errors import HuhrError
from huhr_core.params import load_params
from huhr_description.urdf import URDF_PATH, build_urdf


def write_urdf(params: str | None, out: str | None) -> int:
    """Write the URDF of ``params`` (None: the default file) to ``out`` (None: stdout); 0."""
    text = build_urdf(load_params(params))
    if out is None:
        sys.stdout.write(text)
        sys.stdout.flush()
        return 0
    try:
        Path(out).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise HuhrError(f"{out}: cannot be written: {exc.strerror}") from None
    return 0


def _cmd(args: argparse.Namespace) -> int:
    return write_urdf(args.params, args.output)


def add_parser(sub: Any) -> None:
    """Register ``huhr urdf``."""
    u = sub.add_parser("urdf", help="write the robot's URDF, generated from the parameter file",
                       description="Write the URDF of a parameter file (stdout, or FILE with -o).")
    u.add_argument("--params", default=None, metavar="FILE", help="parameter file (default: the installed one, or $HUHR_PARAMS)")
    u.add_argument("-o", "--output", default=None, metavar="FILE",
                   help=f"write the URDF here (default: stdout); the shipped one is {URDF_PATH}")
    u.set_defaults(func=_cmd)
