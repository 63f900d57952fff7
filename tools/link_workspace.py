"""Make the bare venv interpreter see the colcon workspace, without `source install/setup.bash`.

Writes ``<venv site-packages>/huhr_workspace.pth``. Its one code line puts the workspace's
PYTHONPATH, LD_LIBRARY_PATH and AMENT_PREFIX_PATH (as install/setup.bash would set them) into
the environment. It runs before ``ros_wheels_bootstrapper.pth`` (files are read in name order),
whose re-exec then starts the interpreter again with those variables in effect, so
``.venv/bin/python -c "import huhr_msgs.msg"`` works, type support libraries included.
Run by ``make setup`` after every colcon build; idempotent.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

VARIABLES = ("PYTHONPATH", "LD_LIBRARY_PATH", "AMENT_PREFIX_PATH")
GUARD = "HUHR_WORKSPACE_PTH_OFF"


def sourced_environment(setup_bash: Path) -> dict[str, list[str]]:
    """The workspace's entries of VARIABLES after sourcing ``setup_bash`` in a clean shell."""
    script = f". {setup_bash} >/dev/null 2>&1; " + "; ".join(f'echo "${{{v}:-}}"' for v in VARIABLES)
    env = {k: v for k, v in os.environ.items() if k not in VARIABLES and not k.startswith("COLCON")}
    # colcon's helper runs the venv python, which would load the .pth and report the paths as
    # already set (so it would add none): switch the .pth off for this one shell.
    env[GUARD] = "1"
    out = subprocess.run(["bash", "-c", script], capture_output=True, text=True, check=True, env=env).stdout
    lines = out.splitlines()
    return {v: [p for p in lines[i].split(os.pathsep) if p] for i, v in enumerate(VARIABLES)}


def main() -> int:
    root = Path(__file__).resolve().parent.parent
    setup_bash = root / "install" / "setup.bash"
    if not setup_bash.is_file():
        print(f"link_workspace: {setup_bash} is missing; run colcon build first", file=sys.stderr)
        return 1
    paths = sourced_environment(setup_bash)
    if not paths["PYTHONPATH"]:
        print(f"link_workspace: sourcing {setup_bash} gave no PYTHONPATH", file=sys.stderr)
        return 1
    code = (
        "import os; "
        f"_h = {json.dumps(paths)} if not os.environ.get({GUARD!r}) else {{}}; "
        "[os.environ.__setitem__(_k, os.pathsep.join([p for p in _v if p not in os.environ.get(_k, '').split(os.pathsep)]"
        " + [p for p in os.environ.get(_k, '').split(os.pathsep) if p])) for _k, _v in _h.items()]; "
        "import sys; [sys.path.insert(0, p) for p in reversed(_h.get('PYTHONPATH', [])) if p not in sys.path]"
    )
    site = Path(sysconfig.get_paths()["purelib"])
    target = site / "huhr_workspace.pth"
    text = "# written by tools/link_workspace.py (make setup): the HUHR colcon workspace\n" + code + "\n"
    if not target.is_file() or target.read_text() != text:
        target.write_text(text)
        print(f"link_workspace: wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
