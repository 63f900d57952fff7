"""Every rosdep key of every package.xml resolves for ROS 2 Jazzy on Ubuntu 24.04 (noble), against
the rosdistro snapshot in tests/data/rosdistro/ (its README names the commit it was cut from and how
tools/rosdistro_snapshot.py regenerates it). No network.

A key is good when it is a workspace package, a package released in Jazzy
(jazzy/distribution.yaml, read by rosdistro), or a rule of rosdep/base.yaml or rosdep/python.yaml
that rosdep's lookup turns into apt or pip packages for ubuntu noble.
"""

from __future__ import annotations

import importlib.util
import re
from functools import cache
from pathlib import Path
from types import ModuleType

import pytest
import yaml
from catkin_pkg.package import parse_package
from rosdep2.installers import PackageManagerInstaller
from rosdep2.lookup import ResolutionError, RosdepDefinition
from rosdep2.platforms.debian import AptInstaller
from rosdep2.platforms.pip import PipInstaller
from rosdistro.distribution_file import DistributionFile
from test_package_manifests import DOC, PACKAGES, PIP_KEYS, ROOT

SNAPSHOT = ROOT / "tests" / "data" / "rosdistro"
OS_NAME, OS_VERSION = "ubuntu", "noble"
# rosdep's installers for Ubuntu that this workspace accepts, the default first.
INSTALLERS: dict[str, PackageManagerInstaller] = {"apt": AptInstaller(), "pip": PipInstaller()}
WORKSPACE = frozenset(Path(rel).name for rel in PACKAGES)
INVENTED = "python3-no-such-package"


def load_tool() -> ModuleType:
    """tools/rosdistro_snapshot.py, which cuts the snapshot: its key extraction and file names."""
    spec = importlib.util.spec_from_file_location("rosdistro_snapshot", ROOT / "tools" / "rosdistro_snapshot.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


TOOL = load_tool()


class Unresolved(Exception):
    """A key that does not resolve; the message names it and says why."""


@cache
def rules() -> dict[str, RosdepDefinition]:
    """The snapshot's rules, the files merged in rosdep's order (an earlier file's OS entry wins)."""
    merged: dict[str, RosdepDefinition] = {}
    for rel in TOOL.RULE_FILES:
        for key, data in yaml.safe_load((SNAPSHOT / rel).read_text()).items():
            if key in merged:
                merged[key].reverse_merge(data, origin=rel)
            else:
                merged[key] = RosdepDefinition(key, data, origin=rel)
    return merged


@cache
def jazzy() -> DistributionFile:
    return DistributionFile("jazzy", yaml.safe_load((SNAPSHOT / TOOL.DISTRIBUTION).read_text()))


def released_version(key: str) -> str | None:
    """The Jazzy release version of a ROS package, None when Jazzy does not release it."""
    package = jazzy().release_packages.get(key)
    return jazzy().repositories[package.repository_name].release_repository.version if package else None


def resolve(key: str) -> tuple[str, list[str]]:
    """(where the key comes from: workspace, jazzy or the installer, what it installs on Ubuntu noble)."""
    if key in WORKSPACE:
        return "workspace", [key]
    definition = rules().get(key)
    if definition is None:
        if released_version(key):
            return "jazzy", ["ros-jazzy-" + key.replace("_", "-")]
        raise Unresolved(f"{key}: neither a workspace package, a package released in Jazzy, nor a rosdep rule")
    try:
        installer, rule = definition.get_rule_for_platform(OS_NAME, OS_VERSION, list(INSTALLERS), next(iter(INSTALLERS)))
    except ResolutionError as e:
        raise Unresolved(f"{key}: no {OS_NAME} {OS_VERSION} rule in {definition.origin} ({e.args[0]})") from e
    packages = INSTALLERS[installer].resolve(rule)
    if not packages:
        raise Unresolved(f"{key}: its {OS_NAME} {OS_VERSION} rule in {definition.origin} names no {installer} package")
    return installer, packages


def unresolved(keys: set[str]) -> list[str]:
    """One line per key that does not resolve, naming it."""
    problems = []
    for key in sorted(keys):
        try:
            resolve(key)
        except Unresolved as e:
            problems.append(str(e))
    return problems


def declared(rel: str) -> set[str]:
    return TOOL.dependency_keys(parse_package(str(ROOT / rel / "package.xml")))


@cache
def all_declared() -> frozenset[str]:
    return frozenset().union(*(declared(rel) for rel in PACKAGES))


@pytest.mark.parametrize("rel", sorted(PACKAGES))
def test_every_key_resolves_on_noble(rel: str) -> None:
    problems = unresolved(declared(rel))
    assert not problems, (
        f"{rel}/package.xml names keys that do not resolve for Jazzy on Ubuntu noble:\n  " + "\n  ".join(problems)
        + f"\n(a real key the snapshot lacks needs a new cut: see {SNAPSHOT.relative_to(ROOT)}/README.md)"
    )


def test_an_invented_key_is_reported() -> None:
    problems = unresolved({INVENTED, "python3-numpy"})
    assert problems == [f"{INVENTED}: neither a workspace package, a package released in Jazzy, nor a rosdep rule"]


@pytest.mark.parametrize("key", TOOL.EXAMPLE_KEYS)
def test_a_key_without_a_noble_rule_is_reported(key: str) -> None:
    """The example keys are real rules (for older Ubuntu releases, or null on noble), so only the noble lookup fails."""
    data = rules()[key].data
    assert isinstance(data[OS_NAME], dict) and data[OS_NAME].get(OS_VERSION) is None, data[OS_NAME]
    (problem,) = unresolved({key})
    assert problem.startswith(f"{key}: no {OS_NAME} {OS_VERSION} rule in rosdep/python.yaml"), problem


@pytest.mark.parametrize(("key", "expected"), [
    ("python3-numpy", ("apt", ["python3-numpy"])),
    ("libosmesa6-dev", ("apt", ["libosmesa6-dev"])),
    ("python3-mujoco-pip", ("pip", ["mujoco"])),
    ("python3-rosbags-pip", ("pip", ["rosbags"])),
    ("mcap-ros2-support", ("pip", ["mcap-ros2-support"])),
    ("urdfdom_py", ("jazzy", ["ros-jazzy-urdfdom-py"])),
    ("rclpy", ("jazzy", ["ros-jazzy-rclpy"])),
    ("huhr_core", ("workspace", ["huhr_core"])),
])
def test_keys_resolve_to_their_packages(key: str, expected: tuple[str, list[str]]) -> None:
    assert key in all_declared(), f"{key} is no longer declared: drop it here"
    assert resolve(key) == expected


def test_the_pip_keys_are_the_pip_rules() -> None:
    """PIP_KEYS are exactly the declared keys whose noble rule is pip."""
    pip = {key for key in all_declared() if resolve(key)[0] == "pip"}
    assert pip == PIP_KEYS & all_declared(), f"pip rules: {sorted(pip)}; PIP_KEYS in tests/test_package_manifests.py: {sorted(PIP_KEYS)}"


@pytest.mark.parametrize("page", [ROOT / "README.md", DOC], ids=lambda p: p.name)
def test_the_apt_path_skips_the_pip_keys_and_installs_them_in_the_venv(page: Path) -> None:
    """rosdep skips exactly the pip keys (PEP 668), and the venv's `pip install` installs each one's PyPI packages."""
    text = page.read_text()
    pip = {key: packages for key in all_declared() for installer, packages in [resolve(key)] if installer == "pip"}
    (skipped,) = re.findall(r'--skip-keys "([^"]+)"', text)
    assert set(skipped.split()) == set(pip), f"{page.name}: rosdep --skip-keys {skipped.split()}, pip keys {sorted(pip)}"
    installed = {name.lower() for line in re.findall(r"pip install ([^\n]+)", text) for name in re.findall(r"([\w.-]+)==", line)}
    missing = sorted({f"{p} ({key})" for key, packages in pip.items() for p in packages if p.lower() not in installed})
    assert not missing, f"{page.name}: the venv's pip install does not install {missing}"
    assert "venv --system-site-packages" in text


def test_the_snapshot_holds_what_the_manifests_use() -> None:
    """No stale entry: each rule is a declared key or an example, each repository releases a declared key."""
    keys = all_declared() | set(TOOL.EXAMPLE_KEYS)
    stale_rules = sorted(set(rules()) - keys)
    stale_repos = sorted(repo for repo in jazzy().repositories
                         if not set(jazzy().repositories[repo].release_repository.package_names) & keys)
    assert not stale_rules and not stale_repos, f"rerun tools/rosdistro_snapshot.py: unused rules {stale_rules}, repositories {stale_repos}"
    assert jazzy().release_platforms[OS_NAME] == [OS_VERSION]
    readme = (SNAPSHOT / "README.md").read_text()
    assert re.search(r"commit\s+`[0-9a-f]{40}` \(\d{4}-\d\d-\d\d\)", readme), "the README names no commit and date"
    assert "tools/rosdistro_snapshot.py" in readme
