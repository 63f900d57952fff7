"""``huhr bag add-tf BAG``: a copy of a bag with its 3-D scene added (huhr_bag.scene).

    huhr bag add-tf BAG [--out DIR] [--params FILE] [--scenario NAME|FILE]

Every message of BAG is copied as ``huhr bag recover`` copies it (times, sequence, QoS, type hash),
and /robot_description, /tf_static, /tf, ``<ns>/planes`` and ``<ns>/thrust_markers`` are added, as
the recorder writes them with ``scene`` on. The parameter file and the scenario default to the
``params.yaml`` and ``scenario.yaml`` that ``huhr run`` leaves next to its bag (``OUT/bag``); else
the shipped parameter file, and no plane markers. A bag that already has a scene topic is refused
(its scene would be doubled).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rosbags.typesys import get_types_from_msg

from huhr_bag.doctor import RecoverResult, recover
from huhr_bag.errors import BagError
from huhr_bag.scan import diagnose
from huhr_bag.scene import Derived, Scene
from huhr_core.errors import HuhrError
from huhr_core.params import default_params_file, load_params
from huhr_core.scenario import load_scenario

DEFAULT_NAMESPACE = "/huhr"


def _beside(bag: Path, name: str) -> Path | None:
    """``name`` next to the bag directory (huhr run's OUT/), if it is there."""
    candidate = (bag if bag.is_dir() else bag.parent).resolve().parent / name
    return candidate if candidate.is_file() else None


def _namespace(topics: dict[str, str]) -> str:
    """The robot's namespace: the prefix of the bag's joint_states topic."""
    for name in topics:
        if name.endswith("/joint_states"):
            return name[: -len("/joint_states")] or "/"
    return DEFAULT_NAMESPACE


class _Deriver:
    """recover's ``derive`` hook: the scene's topics, its static messages before the first message, and
    the derived messages after each one."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.started = False

    def topics(self) -> list[tuple[str, str, str, list[dict[str, Any]]]]:
        return self.scene.topics()

    def __call__(self, topic: str, typename: str, msgdef: str, data: bytes, log_ns: int) -> list[Derived]:
        out = [] if self.started else self.scene.static(log_ns)
        self.started = True
        if typename.startswith("huhr_msgs/") and typename not in self.scene.store.fielddefs:
            self.scene.register(get_types_from_msg(msgdef, typename))
        return out + self.scene.derive(topic, data)


def add_scene(
    bag: Path, out: Path | None = None, params_file: str | None = None, scenario: str | None = None,
) -> tuple[RecoverResult, list[str]]:
    """Write the copy of ``bag`` with its scene (module docstring); the result and lines saying what it used."""
    bag = Path(bag)
    topics = diagnose(bag).topic_types()  # NotABagError before anything is written
    scene_topics = {name for name, *_ in Scene(load_params(default_params_file()), None, _namespace(topics)).topics()}
    already = sorted(scene_topics & set(topics))
    if already:
        raise BagError(f"{bag}: already has {', '.join(already)}; its scene would be doubled")
    params_path = params_file or _beside(bag, "params.yaml") or default_params_file()
    scenario_path = scenario or _beside(bag, "scenario.yaml")
    params = load_params(params_path)
    sc = load_scenario(str(scenario_path)) if scenario_path is not None else None
    scene = Scene(params, sc, _namespace(topics))
    result = recover(bag, out if out is not None else _default_out(bag), derive=_Deriver(scene), library="huhr bag add-tf")
    used = [f"  robot: {params_path}", f"  planes: {scenario_path if scenario_path is not None else 'none (no scenario)'}"]
    return result, used


def _default_out(bag: Path) -> Path:
    base = bag if bag.is_dir() else bag.with_suffix("")
    return base.with_name(base.name + "_scene")


def _cmd_add_tf(args: argparse.Namespace) -> int:
    try:
        result, used = add_scene(Path(args.bag), Path(args.out) if args.out else None, args.params, args.scenario)
    except (BagError, HuhrError) as exc:
        print(f"huhr bag add-tf: {exc}")
        return 2
    added = {t: n for t, n in result.counts.items() if t in result.derived}
    print(f"huhr bag add-tf: wrote {result.out} ({sum(result.counts.values())} messages; added "
          + ", ".join(f"{t}: {n}" for t, n in sorted(added.items())) + ")")
    print("\n".join(used))
    return 0


def add_parser(bag_sub: Any) -> None:
    """Add ``huhr bag add-tf`` to the ``huhr bag`` subparsers."""
    a = bag_sub.add_parser("add-tf", help="copy a bag, adding /tf, /tf_static, /robot_description and markers (Foxglove's 3-D scene)")
    a.add_argument("bag", help="bag directory or .mcap file")
    a.add_argument("--out", default=None, help="output bag directory (default: BAG_scene next to BAG)")
    a.add_argument("--params", default=None, help="robot parameter file (default: params.yaml next to the bag, else the shipped one)")
    a.add_argument("--scenario", default=None, help="scenario name or file for the plane markers (default: scenario.yaml next to the bag)")
    a.set_defaults(func=_cmd_add_tf)
