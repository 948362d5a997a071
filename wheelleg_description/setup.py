from setuptools import find_packages, setup

package_name = "wheelleg_description"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/urdf", ["urdf/wheelleg.urdf"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="wheelleg developers",
    maintainer_email="dev@wheelleg.invalid",
    description="The wheelleg robot's model: its URDF, the RobotModel derived from it, scaled copies.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "scale_urdf = wheelleg_description.scaling:main",
        ],
    },
)
