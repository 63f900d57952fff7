from glob import glob

from setuptools import find_packages, setup

package_name = "huhr_bringup"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/config/profiles", glob("config/profiles/*.yaml")),
        ("share/" + package_name + "/scenarios", glob("scenarios/*.yaml")),
        ("share/" + package_name + "/launch", glob("launch/*.launch.xml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="HUHR maintainers",
    maintainer_email="huhr-maintainers@example.com",
    description="The huhr command, the HUHR parameter file and the scenarios.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={
        "console_scripts": ["huhr = huhr_bringup.cli:main"],
        "huhr.commands": [
            "driver-check = huhr_bringup.driver_check:add_parser",
            "golden = huhr_bringup.golden_cmd:add_parser",
            "operator = huhr_bringup.operator_tools:add_parser",
        ],
    },
)
