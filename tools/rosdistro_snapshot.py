"""Cut tests/data/rosdistro/ from a git mirror of https://github.com/ros/rosdistro.

    python tools/rosdistro_snapshot.py MIRROR [--out tests/data/rosdistro]

MIRROR is a clone (or bare git directory) of ros/rosdistro; its HEAD is read with ``git show``.
Of rosdep/base.yaml and rosdep/python.yaml it keeps the rules of the keys that the workspace's
package.xml files name, plus EXAMPLE_KEYS; of jazzy/distribution.yaml the repositories that
release one of those keys. Each kept entry is upstream's text, line for line, so rosdep and
rosdistro read the subset as they read the full files. It also writes the README.md there, with
the commit and date cut from. Exit 1 when a key is found in none of the files (the subset is
written all the same), 2 on bad input.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from collections.abc import Iterable
from pathlib import Path

import yaml
from catkin_pkg.package import Package, parse_package
from rosdistro.distribution_file import DistributionFile

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "data" / "rosdistro"
RULE_FILES = ("rosdep/base.yaml", "rosdep/python.yaml")
DISTRIBUTION = "jazzy/distribution.yaml"
# The environment rosdep evaluates package.xml conditions in, on Jazzy.
CONDITION_ENV = {"ROS_VERSION": "2", "ROS_DISTRO": "jazzy", "ROS_PYTHON_VERSION": "3"}
# Real keys with no Ubuntu noble rule, which tests/test_rosdep_keys.py shows are reported:
# python3-distutils ends at jammy (Python 3.12 has no distutils), python3-open3d is null on noble.
EXAMPLE_KEYS = ("python3-distutils", "python3-open3d")

TOP_KEY = re.compile(r"^([^\s#'\"][^:]*):")  # a top-level mapping key (column 0)
REPO_KEY = re.compile(r"^  ([^\s#'\"][^:]*):")  # a repository under `repositories:`


def manifest_paths(root: Path = ROOT) -> list[Path]:
    """The workspace's package.xml files: those of the top-level and the src/ packages."""
    return sorted([*root.glob("*/package.xml"), *root.glob("src/*/package.xml")])


def dependency_keys(pkg: Package) -> set[str]:
    """The rosdep keys of a package: every build, buildtool, export, exec, test and doc dependency
    (``depend`` counts as build, build_export and exec) whose condition holds on Jazzy; groups excluded."""
    pkg.evaluate_conditions(CONDITION_ENV)
    deps = (*pkg.build_depends, *pkg.buildtool_depends, *pkg.build_export_depends, *pkg.buildtool_export_depends,
            *pkg.exec_depends, *pkg.test_depends, *pkg.doc_depends)
    return {d.name for d in deps if d.evaluated_condition is not False}


def workspace_keys(paths: Iterable[Path]) -> tuple[set[str], set[str]]:
    """(the workspace's package names, the keys their manifests name that are not one of them)."""
    packages = [parse_package(str(p)) for p in paths]
    names = {p.name for p in packages}
    return names, set().union(*(dependency_keys(p) for p in packages)) - names


def git_show(mirror: Path, path: str) -> str:
    return subprocess.run(["git", "-C", str(mirror), "show", f"HEAD:{path}"], check=True, capture_output=True, text=True).stdout


def blocks(lines: list[str], key: re.Pattern[str]) -> dict[str, list[str]]:
    """Each entry's lines, by its key, an entry running from its key line to the next one."""
    found: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in lines:
        match = key.match(line)
        if match:
            current = found.setdefault(match[1], [])
        if current is not None:
            current.append(line)
    return found


def rule_subset(text: str, keys: set[str]) -> tuple[str, set[str]]:
    """(the text of the rules of ``keys`` that the file has, those keys)."""
    entries = blocks(text.splitlines(keepends=True), TOP_KEY)
    kept = sorted(keys & entries.keys())
    subset = "".join(line for key in kept for line in entries[key])
    full = yaml.safe_load(text)
    if (yaml.safe_load(subset) or {}) != {key: full[key] for key in kept}:
        raise ValueError("the rule entries do not slice cleanly by their top-level keys")
    return subset, set(kept)


def distribution_subset(text: str, keys: set[str]) -> tuple[str, set[str]]:
    """(the distribution file with only the repositories that release one of ``keys``, the released keys)."""
    full = yaml.safe_load(text)
    released = DistributionFile("jazzy", full).release_packages
    repos = sorted({released[key].repository_name for key in keys & released.keys()})
    lines = text.splitlines(keepends=True)
    start = lines.index("repositories:\n") + 1
    end = next(i for i in range(start, len(lines)) if TOP_KEY.match(lines[i]))
    entries = blocks(lines[start:end], REPO_KEY)
    subset = "".join([*lines[:start], *(line for repo in repos for line in entries[repo]), *lines[end:]])
    expected = {**full, "repositories": {repo: full["repositories"][repo] for repo in repos}}
    if yaml.safe_load(subset) != expected:
        raise ValueError("the repositories do not slice cleanly by their keys")
    DistributionFile("jazzy", expected)  # the subset is still a valid distribution file
    return subset, keys & released.keys()


def readme(mirror: Path) -> str:
    commit, date = subprocess.run(["git", "-C", str(mirror), "log", "-1", "--format=%H %cs"], check=True,
                                  capture_output=True, text=True).stdout.split()
    files = ", ".join(f"`{f}`" for f in (*RULE_FILES, DISTRIBUTION))
    examples = " and ".join(f"`{k}`" for k in EXAMPLE_KEYS)
    return f"""# rosdistro snapshot

A subset of [ros/rosdistro](https://github.com/ros/rosdistro) at commit
`{commit}` ({date}), cut by tools/rosdistro_snapshot.py.

- {files}: each entry as upstream writes it, so rosdep and rosdistro read these files as they
  read the full ones.
- The rule files hold the rules of the rosdep keys that the workspace's package.xml files name,
  and {examples}: real keys without an Ubuntu noble rule, which the test shows are reported.
- The distribution file holds the repositories that release one of those keys in Jazzy.

tests/test_rosdep_keys.py resolves every key of every package.xml against it, without network:
a key is good when it is a workspace package, a package released in Jazzy, or a rule that
resolves on Ubuntu noble with apt or pip.

A new key in a package.xml needs a new cut. Regenerate it from a mirror of ros/rosdistro:

```bash
git clone https://github.com/ros/rosdistro /tmp/rosdistro
.venv/bin/python tools/rosdistro_snapshot.py /tmp/rosdistro
```
"""


def write_snapshot(mirror: Path, out: Path, root: Path = ROOT) -> set[str]:
    """Write the subset for the workspace under ``root`` to ``out``; return the keys found nowhere."""
    _, keys = workspace_keys(manifest_paths(root))
    keys |= set(EXAMPLE_KEYS)
    found: set[str] = set()
    for path in RULE_FILES:
        text, kept = rule_subset(git_show(mirror, path), keys)
        found |= kept
        (out / path).parent.mkdir(parents=True, exist_ok=True)
        (out / path).write_text(text or "{}\n")  # an empty file is no mapping
    text, kept = distribution_subset(git_show(mirror, DISTRIBUTION), keys)
    found |= kept
    (out / DISTRIBUTION).parent.mkdir(parents=True, exist_ok=True)
    (out / DISTRIBUTION).write_text(text)
    (out / "README.md").write_text(readme(mirror))
    return keys - found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mirror", type=Path, help="a clone or git directory of ros/rosdistro")
    parser.add_argument("--out", type=Path, default=OUT, help=f"where to write the subset (default {OUT.relative_to(ROOT)})")
    args = parser.parse_args(argv)
    probe = subprocess.run(["git", "-C", str(args.mirror), "cat-file", "-e", f"HEAD:{DISTRIBUTION}"], capture_output=True)
    if probe.returncode:
        print(f"rosdistro_snapshot: {args.mirror} is not a git mirror of ros/rosdistro (no {DISTRIBUTION} at HEAD)", file=sys.stderr)
        return 2
    missing = write_snapshot(args.mirror, args.out)
    if missing:
        print(f"rosdistro_snapshot: in none of the rosdistro files: {', '.join(sorted(missing))}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
