"""ament_python build of the eco_driver package (colcon, or pip for development)."""

from setuptools import find_packages, setup

PACKAGE = "eco_driver"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Eco Sim maintainers",
    maintainer_email="maintainers@eco-sim.example.org",
    description="Eco Sim drivers and tools: teleop, scripted drivers, recorder, replay, bag tools.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [],
    },
)
