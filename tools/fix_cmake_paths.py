#!/usr/bin/env python3
"""Rewrite interpreter paths hard-coded in the ROS 2 wheels' CMake export files.

The ros-jazzy-* wheels are built on manylinux machines and their
``share/<pkg>/cmake/*.cmake`` files reference that machine's interpreter, e.g.
``/opt/python/cp311-cp311/include/python3.11`` and
``/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include``.
CMake's generate step then fails with "Imported target ... includes
non-existent path". This script replaces those paths with the include
directory of the running interpreter and ``numpy.get_include()``.

Run it with the venv's interpreter. It is idempotent: a second run finds
nothing to change.

    .venv/bin/python tools/fix_cmake_paths.py [--prefix PREFIX] [--check]
"""

from __future__ import annotations

import argparse
import re
import sys
import sysconfig
from pathlib import Path

# /opt/python/cp311-cp311[t]/lib/python3.11[t]/site-packages/numpy/{_core,core}/include
NUMPY_RE = re.compile(
    r"/opt/python/cp3\d+-cp3\d+t?/lib/python3\.\d+t?/site-packages/numpy/(?:_core|core)/include"
)
# /opt/python/cp311-cp311[t]/include/python3.11[t]
PYINC_RE = re.compile(r"/opt/python/cp3\d+-cp3\d+t?/include/python3\.\d+t?")


def fix_text(text: str, py_include: str, np_include: str) -> str:
    # numpy first: its pattern is longer and does not overlap the include one.
    text = NUMPY_RE.sub(lambda _m: np_include, text)
    return PYINC_RE.sub(lambda _m: py_include, text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--prefix",
        default=sys.prefix,
        help="ament prefix whose share/*/cmake/*.cmake to fix (default: this interpreter's venv)",
    )
    parser.add_argument(
        "--check", action="store_true", help="only report; exit 1 if anything needs fixing"
    )
    args = parser.parse_args(argv)

    import numpy  # the venv must have numpy; the generator_py targets need its headers

    py_include = sysconfig.get_paths()["include"]
    np_include = numpy.get_include()
    for path in (py_include, np_include):
        if not Path(path).is_dir():
            print(f"fix_cmake_paths: {path} does not exist", file=sys.stderr)
            return 2

    share = Path(args.prefix) / "share"
    changed = 0
    for cmake_file in sorted(share.glob("*/cmake/*.cmake")):
        try:
            text = cmake_file.read_text()
        except (OSError, UnicodeDecodeError):
            continue
        if "/opt/python/" not in text:
            continue
        new = fix_text(text, py_include, np_include)
        if new == text:
            continue
        changed += 1
        if not args.check:
            cmake_file.write_text(new)
    verb = "need fixing" if args.check else "fixed"
    print(f"fix_cmake_paths: {changed} file(s) {verb} under {share}")
    if args.check and changed:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
