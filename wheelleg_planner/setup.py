from setuptools import find_packages, setup

package_name = "wheelleg_planner"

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
    maintainer="wheelleg developers",
    maintainer_email="dev@wheelleg.invalid",
    description="Jump planner core and node of the wheelleg robot.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "planner_node = wheelleg_planner.ros.planner_node:main",
            "scenario_node = wheelleg_planner.ros.scenario_node:main",
            "jump = wheelleg_planner.ros.jump_cli:main",
            "drive = wheelleg_planner.ros.drive_cli:main",
        ],
    },
)
