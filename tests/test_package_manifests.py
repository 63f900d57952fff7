"""Every package of the workspace is a standard ament package with rosdep keys, so that a plain
`rosdep install && colcon build` works on an apt Jazzy install."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

ROOT = Path(__file__).resolve().parents[1]

# package dir -> (build type, run-time rosdep keys it must declare)
PACKAGES = {
    "huhr_msgs": ("ament_cmake", {"std_msgs", "geometry_msgs", "rosidl_default_runtime"}),
    "huhr_cpg": ("ament_python", {"huhr_msgs", "huhr_core", "huhr_ros", "python3-numpy", "rclpy", "sensor_msgs", "std_msgs"}),
    "huhr_allocator": ("ament_python", {"huhr_msgs", "huhr_core", "huhr_ros", "python3-numpy", "rclpy", "sensor_msgs", "std_msgs"}),
    "huhr_sim_bridge": ("ament_python", {"huhr_msgs", "huhr_core", "huhr_ros", "python3-numpy", "rclpy", "std_msgs"}),
    "src/huhr_core": ("ament_python", {"python3-numpy", "python3-scipy", "python3-yaml"}),
    "src/huhr_ros": (
        "ament_python",
        {"rclpy", "rcl_interfaces", "diagnostic_msgs", "sensor_msgs", "huhr_msgs", "huhr_core", "python3-numpy"},
    ),
    "src/huhr_bag": ("ament_python", {"huhr_core", "huhr_ros", "rclpy", "python3-yaml"}),
    "src/huhr_eval": ("ament_python", {"huhr_core", "huhr_ros", "huhr_bag", "python3-yaml", "python3-matplotlib"}),
    "src/huhr_bench": ("ament_python", {"huhr_core", "huhr_ros", "huhr_bringup", "rclpy"}),
    "src/huhr_bringup": ("ament_python", {"huhr_core", "python3-yaml"}),
}


def test_every_package_dir_is_listed() -> None:
    found = {str(p.parent.relative_to(ROOT)) for p in ROOT.glob("*/package.xml")}
    found |= {str(p.parent.relative_to(ROOT)) for p in ROOT.glob("src/*/package.xml")}
    assert found == set(PACKAGES)


@pytest.mark.parametrize("rel", sorted(PACKAGES))
def test_manifest(rel: str) -> None:
    build_type, keys = PACKAGES[rel]
    pkg = parse_package(str(ROOT / rel / "package.xml"))
    pkg.validate()
    pkg.evaluate_conditions({})
    assert pkg.name == Path(rel).name
    assert pkg.package_format == 3
    assert pkg.get_build_type() == build_type
    declared = {d.name for d in pkg.exec_depends}
    assert keys <= declared, f"{rel}/package.xml lacks {sorted(keys - declared)}"
    if build_type == "ament_python":
        assert (ROOT / rel / "resource" / pkg.name).is_file()
        assert f"$base/lib/{pkg.name}" in (ROOT / rel / "setup.cfg").read_text()
        assert "python3-pytest" in {d.name for d in pkg.test_depends}
        module = importlib.import_module(pkg.name)
        assert module.__doc__ and module.__doc__.strip()
