import os
from glob import glob
from pathlib import Path

from setuptools import find_packages, setup

package_name = "wheelleg_common"

# The project's parameter files live at the repository top level (config/), the one
# source of every value; installed to share/wheelleg_common/config, where the nodes find
# them (wheelleg_common.params.config_dir) when started without --params-file.
# data_files takes paths relative to the working directory (colcon runs setup.py in this
# folder; relpath covers any other).
CONFIG_DIR = Path(__file__).resolve().parent.parent / "config"
CONFIG = sorted(os.path.relpath(path) for path in glob(str(CONFIG_DIR / "*.yaml")))
if not CONFIG:
    raise SystemExit(f"wheelleg_common: no parameter files in {CONFIG_DIR}: build from the "
                     "whole repository (config/ beside wheelleg_common/)")

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", CONFIG),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="wheelleg developers",
    maintainer_email="dev@wheelleg.invalid",
    description="Shared pieces of wheelleg without rclpy.",
    license="Apache-2.0",
)
