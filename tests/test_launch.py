"""huhr_bringup/launch/huhr.launch.xml, tested by its structure (ROS 2 launch is not on PyPI).

- the checked-in file is what huhr_bringup.launch_xml writes from huhr_core.stack (one source);
- it parses, and uses only the launch XML this file reads (an unknown tag, attribute or
  substitution fails here instead of in ``ros2 launch``);
- every package/executable pair is an installed console script, where ``ros2 run`` finds it;
- the default params file resolves to the installed parameter file, which loads;
- with driver sim it starts the processes ``huhr run`` starts, in the same namespace, with the same
  parameters and no remapping; with driver none, the controllers only, on the driver's clock.

What is not run here: ``ros2 launch`` itself (docs/launch.md says how to, on an apt install).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import pytest
import yaml
from ament_index_python.packages import get_package_prefix, get_package_share_directory

from huhr_bringup import launch_xml, run
from huhr_core import stack
from huhr_core.graph import BRIDGE, CONTROLLERS, RECORDER_MODULE
from huhr_core.params import default_params_file, load_params
from huhr_core.scenario import load_scenario
from huhr_ros.processes import controller_params

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "src/huhr_bringup/launch/huhr.launch.xml"

ALLOWED = {  # tag -> attributes: the launch XML subset the file may use
    "launch": set(),
    "arg": {"name", "default", "description"},
    "choice": {"value"},
    "group": {"if"},
    "push-ros-namespace": {"namespace"},
    "node": {"pkg", "exec", "output", "if"},
    "param": {"name", "value", "from"},
}
SUBSTITUTION = re.compile(r"\$\(([a-z-]+)((?: [^()$ ]+)*)\)")


@dataclass
class Started:
    """A node the launch file starts: package, executable, namespace, params files and parameters."""

    pkg: str
    exec: str
    namespace: str
    params_files: list[str] = field(default_factory=list)
    parameters: dict[str, Any] = field(default_factory=dict)


def substitute(text: str, args: dict[str, str]) -> str:
    """Resolve ``$(var X)``, ``$(equals A B)`` and ``$(find-pkg-share P)``, innermost first, as launch does."""
    while True:
        m = SUBSTITUTION.search(text)
        if m is None:
            assert "$(" not in text, f"unresolved substitution in {text!r}"
            return text
        kind, operands = m.group(1), m.group(2).split()
        if kind == "var":
            assert operands[0] in args, f"$(var {operands[0]}) names no argument declared before it"
            value = args[operands[0]]
        elif kind == "equals":
            assert len(operands) == 2, m.group(0)
            value = "true" if operands[0] == operands[1] else "false"
        elif kind == "find-pkg-share":
            value = get_package_share_directory(operands[0])
        else:
            raise AssertionError(f"substitution $({kind} ...) is not one this test reads")
        text = text[: m.start()] + value + text[m.end():]


def parse_value(text: str) -> Any:
    """A ``<param value>`` as launch_ros reads it: YAML."""
    return yaml.safe_load(text)


def evaluate(root: ET.Element, given: dict[str, str]) -> list[Started]:
    """What the launch file starts with the arguments ``given`` (the others at their defaults)."""
    args: dict[str, str] = {}
    for arg in root.findall("arg"):
        name = arg.get("name")
        args[name] = given[name] if name in given else substitute(arg.get("default", ""), args)
        choices = [c.get("value") for c in arg.findall("choice")]
        assert not choices or args[name] in choices, f"argument {name}={args[name]!r} is not one of {choices}"
    unknown = set(given) - set(args)
    assert not unknown, f"arguments not declared: {unknown}"
    started: list[Started] = []

    def walk(element: ET.Element, namespace: str) -> None:
        for child in element:
            if child.tag == "push-ros-namespace":
                namespace = "/" + substitute(child.get("namespace"), args).strip("/")
            elif child.tag == "group":
                if substitute(child.get("if", "true"), args) == "true":
                    walk(child, namespace)
            elif child.tag == "node":
                if substitute(child.get("if", "true"), args) != "true":
                    continue
                node = Started(child.get("pkg"), child.get("exec"), namespace)
                for param in child.findall("param"):
                    if param.get("from") is not None:
                        node.params_files.append(substitute(param.get("from"), args))
                    else:
                        node.parameters[param.get("name")] = parse_value(substitute(param.get("value"), args))
                started.append(node)

    walk(root, "/")
    return started


@pytest.fixture(scope="module")
def root() -> ET.Element:
    return ET.parse(LAUNCH).getroot()


def test_the_file_is_generated_from_the_stack() -> None:
    assert LAUNCH.read_text() == launch_xml.build_launch_xml(), (
        "huhr.launch.xml differs from huhr_core.stack: regenerate it with "
        "`python -m huhr_bringup.launch_xml > src/huhr_bringup/launch/huhr.launch.xml`")


def test_it_uses_only_the_launch_xml_read_here(root: ET.Element) -> None:
    assert root.tag == "launch"
    for element in root.iter():
        assert element.tag in ALLOWED, f"<{element.tag}> is not a tag this test reads"
        extra = set(element.attrib) - ALLOWED[element.tag]
        assert not extra, f"<{element.tag}> has attributes {extra} this test does not read"
    names = [a.get("name") for a in root.findall("arg")]
    assert names == [a.name for a in stack.ARGUMENTS]
    assert {"namespace", "params_file", "use_sim_time", "scenario", "driver"} <= set(names)


def test_a_driver_params_file_goes_to_the_controllers_before_their_parameters(root: ET.Element) -> None:
    started = evaluate(root, {"driver": "none", "driver_params": "/robot/mapping.yaml", "record": "false"})
    assert all(n.params_files == ["/robot/mapping.yaml"] for n in started)
    assert all(n.parameters["params_file"].endswith("huhr.params.yaml") for n in started)
    for node in root.iter("node"):
        tags = [p.get("from") is not None for p in node.findall("param")]
        assert tags == sorted(tags, reverse=True), "a <param from> after a <param>: the file would win over the named ones"


def test_it_is_installed_with_the_package() -> None:
    installed = Path(get_package_share_directory("huhr_bringup")) / "launch" / "huhr.launch.xml"
    assert installed.is_file(), "huhr.launch.xml is not installed (setup.py data_files; run `make build`)"
    assert installed.read_text() == LAUNCH.read_text()


@pytest.mark.parametrize("driver", stack.DRIVERS)
def test_every_executable_is_an_installed_entry_point(root: ET.Element, driver: str) -> None:
    for node in evaluate(root, {"driver": driver}):
        scripts = {ep.name: ep.value for ep in metadata.distribution(node.pkg).entry_points if ep.group == "console_scripts"}
        assert node.exec in scripts, f"{node.pkg} installs no console script {node.exec} (has {sorted(scripts)})"
        where = Path(get_package_prefix(node.pkg)) / "lib" / node.pkg / node.exec
        assert where.is_file(), f"`ros2 run {node.pkg} {node.exec}` looks for {where}: missing (setup.cfg script_dir)"


def test_the_default_params_file_resolves_to_the_parameter_file(root: ET.Element) -> None:
    started = evaluate(root, {})
    files = {f for node in started for f in node.params_files} | {node.parameters["params_file"] for node in started}
    assert len(files) == 1, files
    (path,) = files
    assert Path(path).is_file() and Path(path).read_text() == default_params_file().read_text()
    assert load_params(path).cpg.omega > 0


def _huhr_run_processes(tmp_path: Path) -> tuple[dict[str, dict[str, Any]], dict[str, Any]]:
    """What huhr run gives each process (module -> parameters, the same functions it calls), and its arguments."""
    params, scenario = load_params(default_params_file()), load_scenario("paper")
    args = run.launch_args(params, scenario, tmp_path, "/huhr")
    out = {BRIDGE.module: run.bridge_params(args, scenario, None), RECORDER_MODULE: run.recorder_params(args)}
    for node in CONTROLLERS:
        out[node.module] = controller_params({"params_file": params.source, "scenario": scenario.source})
    return out, args


def test_with_the_sim_driver_it_starts_what_huhr_run_starts(root: ET.Element, tmp_path: Path) -> None:
    ours, args = _huhr_run_processes(tmp_path)
    given = {"namespace": "huhr", "params_file": str(args["params_file"]), "scenario": str(args["scenario"]), "bag": args["bag"]}
    started = evaluate(root, given)
    modules = {stack.launched(m).node.executable: m for m in ours}
    assert sorted(n.exec for n in started) == sorted(modules), "not the processes huhr run starts"
    for node in started:
        module = modules[node.exec]
        assert node.namespace == args["namespace"], node
        run_params = dict(ours[module])
        if module == BRIDGE.module:  # huhr run's supervisor sets more (run.RUN_ONLY_BRIDGE_PARAMETERS)
            run_params = {k: v for k, v in run_params.items() if k not in run.RUN_ONLY_BRIDGE_PARAMETERS}
        assert node.parameters == run_params, f"{node.exec}: launch {node.parameters} != huhr run {run_params}"
        from_file = [str(args["driver_params"])] if stack.launched(module).params_from_file else []
        assert node.params_files == from_file, node


def test_with_no_driver_it_starts_the_controllers_only_on_the_drivers_clock(root: ET.Element) -> None:
    started = evaluate(root, {"driver": "none", "record": "false"})
    assert sorted(n.exec for n in started) == sorted(n.executable for n in CONTROLLERS)
    for node in started:
        assert node.parameters["use_sim_time"] is False, node
        assert "join_timeout" not in node.parameters, "the lockstep join_timeout is for the simulator only"
    recorded = evaluate(root, {"driver": "none"})
    assert [n.exec for n in recorded if n.pkg == "huhr_bag"] == ["recorder"]


def test_a_driver_outside_the_choices_is_refused(root: ET.Element) -> None:
    with pytest.raises(AssertionError, match="is not one of"):
        evaluate(root, {"driver": "gazebo"})
