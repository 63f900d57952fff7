"""``huhr bag``: doctor, recover and info (huhr_bag.doctor), add-tf (huhr_bag.scene_cmd)."""

from __future__ import annotations

from typing import Any

from huhr_bag import doctor, scene_cmd


def add_parser(sub: Any) -> None:
    """Add ``huhr bag ...`` to the ``huhr`` command's subparsers."""
    b = sub.add_parser("bag", help="check (doctor), repair (recover), describe (info) a recorded bag, or add its 3-D scene (add-tf)")
    bs = b.add_subparsers(dest="bag_command", required=True)
    doctor.add_commands(bs)
    scene_cmd.add_parser(bs)
