"""ament_python package nposts_sim: pip-installable, colcon-buildable."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "nposts_sim"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=["nposts_sim", "nposts_sim.*", "msg_adapters", "msg_adapters.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", glob("config/*.yaml")),
        ("share/" + PACKAGE + "/config/scenes", glob("config/scenes/*.yaml")),
        ("share/" + PACKAGE + "/config/rigs", glob("config/rigs/*.yaml")),
        ("share/" + PACKAGE + "/config/vehicles", glob("config/vehicles/*.yaml")),
        ("share/" + PACKAGE + "/config/scenes/examples", glob("config/scenes/examples/*.yaml")),
        ("share/" + PACKAGE + "/config/drives", glob("config/drives/*")),
        ("share/" + PACKAGE + "/bags", glob("bags/*.md") + glob("bags/*.json")),
    ] + [("share/" + PACKAGE + "/" + d, glob(d + "/*")) for d in sorted(p.rstrip("/") for p in glob("bags/*/"))],
    python_requires=">=3.11",
    install_requires=["numpy", "numba", "PyYAML", "rosbags", "mcap", "matplotlib", "tqdm", "scipy",
                      "dask", "distributed"],
    extras_require={"test": ["pytest", "hypothesis"], "bench": ["mujoco"]},
    zip_safe=False,
    maintainer="nposts_sim developers",
    maintainer_email="nposts-sim@example.com",
    description="Virtual N-post shaker rig for a tracked vehicle (ROS 2 Jazzy)",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "nposts = nposts_sim.cli:main",
            "rig_node = nposts_sim.nodes.rig_node:main",
            "bag_replay = nposts_sim.nodes.bag_replay:main",
            "comparator_node = nposts_sim.nodes.comparator_node:main",
        ],
        # plug-ins of the scene loader (nposts_sim/scene/registry.py)
        "nposts_sim.scene_sections": ["rig = nposts_sim.rig.vehicle:expand_rig",
                                      "track_chain = nposts_sim.track.chain:expand_track_chain"],
        "nposts_sim.scene_defaults": ["contact = nposts_sim.rig.vehicle:contact_defaults"],
    },
)
