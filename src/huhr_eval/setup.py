from setuptools import find_packages, setup

package_name = "huhr_eval"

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
    description="HUHR evaluation: replay against recorded bags, golden bags, KPIs, reports, figures, sweeps, seed and Ray campaigns.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={
        "huhr.commands": [
            "campaign = huhr_eval.campaign:add_parser",
            "replay = huhr_eval.replay:add_parser",
            "report = huhr_eval.report:add_parser",
            "seeds = huhr_eval.seeds:add_parser",
            "sweep = huhr_eval.sweep:add_parser",
        ],
    },
)
