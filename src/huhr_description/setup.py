from setuptools import find_packages, setup

package_name = "huhr_description"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/urdf", ["urdf/huhr.urdf"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="HUHR maintainers",
    maintainer_email="huhr-maintainers@example.com",
    description="The URDF of HUHR, generated from the parameter file, and its kinematic description.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={
        "huhr.commands": ["urdf = huhr_description.cli:add_parser"],
    },
)
