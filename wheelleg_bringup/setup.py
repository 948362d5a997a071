from glob import glob

from setuptools import find_packages, setup

package_name = "wheelleg_bringup"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/launch", sorted(glob("launch/*.launch.py"))),
    ],
    install_requires=["setuptools"],
    entry_points={
        "console_scripts": [
            "wheelleg_container = wheelleg_bringup.container:main",
        ],
    },
    zip_safe=True,
    maintainer="wheelleg developers",
    maintainer_email="dev@wheelleg.invalid",
    description="Launch files and the node container of the wheelleg graph.",
    license="Apache-2.0",
)
