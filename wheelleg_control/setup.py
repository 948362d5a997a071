from setuptools import find_packages, setup

package_name = "wheelleg_control"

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
    description="State estimation and whole-body torque control of the wheelleg robot.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "controller_node = wheelleg_control.ros.controller_node:main",
            "joint_hold_node = wheelleg_control.ros.joint_hold_node:main",
        ],
    },
)
