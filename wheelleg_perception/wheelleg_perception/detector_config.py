"""The obstacle detector node's parameters (config/perception.yaml)."""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_common.settings import shared_field
from wheelleg_perception.obstacle_detector import DetectorConfig


@dataclass(frozen=True)
class ObstacleDetectorConfig:
    """Every parameter of the obstacle detector node."""

    detector: DetectorConfig
    odom_frame: str = shared_field("odom_frame")
    base_frame: str = shared_field("base_frame")
    diagnostics_period: float = shared_field("diagnostics_period")
