from setuptools import find_packages, setup

package_name = "wheelleg_bag"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name + ".ros": ["fastdds_recorder.xml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="wheelleg developers",
    maintainer_email="dev@wheelleg.invalid",
    description="MCAP recording, replay, recovery, info and plots of wheelleg runs.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "recorder_node = wheelleg_bag.ros.recorder_node:main",
            "player_node = wheelleg_bag.ros.player_node:main",
        ],
    },
)
