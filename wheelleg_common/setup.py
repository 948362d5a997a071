from glob import glob

from setuptools import find_packages, setup

package_name = "wheelleg_common"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        # The project's parameter files live at the repository top level (config/).
        ("share/" + package_name + "/config", glob("../config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="wheelleg developers",
    maintainer_email="dev@wheelleg.invalid",
    description="Shared pieces of wheelleg without rclpy.",
    license="Apache-2.0",
)
