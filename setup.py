"""ament_python / pip packaging for drill_sim_ros."""

import runpy
from glob import glob
from pathlib import Path

from setuptools import find_packages, setup
from setuptools.command.develop import develop
from setuptools.command.install_scripts import install_scripts

PACKAGE = "drill_sim_ros"

# The seven nodes' executables (drill_sim_ros/nodes/start.py). Two routes install them:
# - pip (`pip install .`, `pip install -e .`) builds a wheel and writes the console scripts
#   of its metadata onto the PATH: the prefixed names `drill-sim-rig`, `drill-sim-controller`...
# - the ament route (colcon runs `setup.py install` or, with --symlink-install, `setup.py
#   develop`; setup.cfg sends the scripts to lib/drill_sim_ros) writes the same scripts under
#   the short names that `ros2 run drill_sim_ros rig` and launch files look for.
# The node names and the prefix come from start.py, run as a file (the package is not imported).
START = runpy.run_path(str(Path(__file__).resolve().parent / PACKAGE / "nodes" / "start.py"))
NODES, PREFIX, pip_name = START["NODES"], START["PREFIX"], START["pip_name"]


def ament_name(script: str) -> str:
    """The script name in lib/drill_sim_ros: ``drill-sim-rig`` -> ``rig``."""
    node = script.removeprefix(PREFIX)
    return node if node in NODES else script


class InstallScripts(install_scripts):
    """``setup.py install``'s scripts under their ament names."""

    def write_script(self, script_name, contents, mode="t", *args):
        super().write_script(ament_name(script_name), contents, mode, *args)


class Develop(develop):
    """``setup.py develop``'s scripts under their ament names."""

    def write_script(self, script_name, contents, mode="t", *args, **kwargs):
        super().write_script(ament_name(script_name), contents, mode, *args, **kwargs)


setup(
    name=PACKAGE,
    version="0.3.0",
    packages=find_packages(exclude=["test", "test.*", "bench"]),
    # The carried message definitions: `drill-sim simulate` writes bags without ROS 2.
    package_data={"drill_sim_ros.bag": ["definitions/sources.json", "definitions/*/msg/*.msg",
                                        "definitions/*/msg/*.json"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/config/sweeps", glob("config/sweeps/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/foxglove", glob("foxglove/*.json")),
    ],
    # Every third-party module the package imports (test/test_dependencies.py checks it).
    # ROS 2 itself comes from a ROS install (package.xml) or, for pip users, the `ros` extra.
    install_requires=["numpy", "scipy", "numba", "llvmlite", "mcap", "matplotlib", "PyYAML", "zstandard",
                      "tqdm", "foxglove-sdk", "pyarrow"],
    extras_require={
        "ros": ["ros-jazzy-rclpy[fastrtps]", "ros-jazzy-common-interfaces"],
        "lz4": ["lz4"],  # reading bags with lz4-compressed chunks (written by other tools)
        "cluster": ["dask[distributed]", "distributed"],  # drill-sim sweep --scheduler
        # drill_sim_ros.envs (Gymnasium environments) and examples/train_stick_slip.py
        "rl": ["gymnasium>=1.0", "stable-baselines3>=2.0"],
    },
    zip_safe=False,  # msgdefs reads the carried definitions as files beside it
    maintainer="drill_sim_ros maintainers",
    maintainer_email="maintainers@drill-sim.org",
    description="Drilling-rig simulator for ROS 2 Jazzy: torsional stick-slip and axial "
                "dynamics, controllers, an auto-driller, MCAP bags and sweeps.",
    license="Apache-2.0",
    python_requires=">=3.10",
    cmdclass={"install_scripts": InstallScripts, "develop": Develop},
    entry_points={
        "console_scripts": ["drill-sim = drill_sim_ros.cli:main",
                            *(f"{pip_name(node)} = drill_sim_ros.nodes.start:{node}"
                              for node in NODES)],
        # Registers drill_sim_ros/StickSlip-v0 and AutoDriller-v0 for tools that load this
        # group; Gymnasium itself registers them when drill_sim_ros.envs is imported.
        "gymnasium.envs": ["drill_sim_ros = drill_sim_ros.envs:register_envs"],
    },
)
