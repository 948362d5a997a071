"""The path follower's parameters (``config/path_follower.yaml``, node ``path_follower``)
and the path they describe."""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_common.params import spec
from wheelleg_common.settings import shared_field
from wheelleg_navigation.jump_marks import JumpMarks
from wheelleg_navigation.path import PlanarPath, rounded_square
from wheelleg_navigation.pure_pursuit import PursuitParams


@dataclass(frozen=True)
class SquarePath:
    """The path followed until one comes on the ``path`` topic: ``laps`` times around a
    rounded square starting at the odom origin along +x, turning left."""

    side: float = spec("the square's size (its bounding box); 0 = no path until one "
                       "comes on the path topic", "m", low=0.0)
    corner_radius: float = spec("radius of the rounded corners", "m", low=0.0)
    laps: int = spec("times around", "", low=1)

    def path(self) -> PlanarPath | None:
        """The path, or None (side 0)."""
        if self.side <= 0.0:
            return None
        return rounded_square(self.side, self.corner_radius, self.laps)


@dataclass(frozen=True)
class PathFollowerConfig:
    """Every parameter of the path follower node."""

    duration: float = spec(
        "sim time that scripts/start.sh --scenario path runs for (the path, both laps, "
        "with margin)", "s", low=0.0)
    square: SquarePath
    pursuit: PursuitParams
    jumps: JumpMarks
    odom_frame: str = shared_field("odom_frame")
    diagnostics_period: float = shared_field("diagnostics_period")
