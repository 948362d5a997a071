from setuptools import find_packages, setup

package_name = "wheelleg_eval"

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
    description="Evaluation of wheelleg without DDS: in-process loop, robustness battery, scaled robots, robot check, metrics, plots, video.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "bag = wheelleg_eval.bag_cli:main",
            "metrics_report = wheelleg_eval.metrics_report:main",
            "robot_check = wheelleg_eval.robot_check:main",
        ],
    },
)
