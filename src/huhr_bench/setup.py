from setuptools import find_packages, setup

package_name = "huhr_bench"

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
    description="HUHR benchmarks: the node set against the DDS and MuJoCo floors (bench.md, bench.json).",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={
        "huhr.commands": ["bench = huhr_bench.bench:add_parser"],
    },
)
