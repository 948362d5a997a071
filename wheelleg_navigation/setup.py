from setuptools import find_packages, setup

package_name = "wheelleg_navigation"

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
    description="Regulated pure pursuit on odometry, with jumps at marked obstacles.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "path_follower_node = wheelleg_navigation.ros.path_follower_node:main",
        ],
    },
)
