from setuptools import find_packages, setup

package_name = "huhr_bag"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="HUHR maintainers",
    maintainer_email="huhr-maintainers@example.com",
    description="HUHR run bags: the recorder, the rosbag2 MCAP writer, the scanner, doctor and recover, the run-bag reader.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={
        "console_scripts": ["recorder = huhr_bag.recorder:main"],
        "huhr.commands": ["bag = huhr_bag.cli:add_parser"],
    },
)
