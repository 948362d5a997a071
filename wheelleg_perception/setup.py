from setuptools import find_packages, setup

package_name = "wheelleg_perception"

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
    description="Obstacles ahead from the depth camera.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "obstacle_detector_node = wheelleg_perception.ros.obstacle_detector_node:main",
        ],
    },
)
