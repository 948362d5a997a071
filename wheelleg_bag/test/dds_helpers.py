"""Helpers of the wheelleg_bag tests that run nodes over DDS."""

from __future__ import annotations

from wheelleg_common.params import config_dir
from wheelleg_testing.support import NodeProcess, RosClient, project_params

RECORDER = "wheelleg_bag.ros.recorder_node"
PLAYER = "wheelleg_bag.ros.player_node"


def recorder_args(output, *extra: str) -> list[str]:
    """ROS arguments of a recorder with config/recorder.yaml writing to ``output``."""
    return [*project_params("recorder.yaml"), "-p", f"output:={output}", *extra]


def player_args(bag, *extra: str) -> list[str]:
    """ROS arguments of a player with config/player.yaml playing ``bag``."""
    return [*project_params("player.yaml"), "-p", f"bag:={bag}", *extra]


def wait_for_output(ros: RosClient, node: NodeProcess, text: str, timeout: float) -> None:
    """Spin the test client until ``node`` has printed ``text``."""
    ros.spin_until(lambda: text in node.output(), timeout, f"'{text}' from {node.module}")
