"""The controller node's parameters (``config/controller.yaml``), as one dataclass (no rclpy).

The node declares every field (nested ones by dotted name) with its description, unit
and range (wheelleg_ros.parameters.declare_config); the shared keys of config/robot.yaml
are :func:`~wheelleg_common.settings.shared_field` fields. ``plan_limits``, ``stop`` and
``controller`` are the cores' configs unchecked: a derived value may be 0 (= derived from
the URDF, controller_parameters.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.clock_guard import SimClockConfig
from wheelleg_common.params import spec
from wheelleg_common.settings import EnvelopeSettings, shared_field
from wheelleg_control.controller_parameters import (ControllerParameters, PlanLimitsParameters,
                                                    StopParameters)
from wheelleg_control.odometry import OdometryNoise


@dataclass(frozen=True)
class ControllerNodeConfig:
    """Parameters of the controller node; each field's spec says what it is.

    status_rate: the ticks whose stamp crosses a multiple of 1 / status_rate get a
    wbc/status (0: every tick); tf_rate likewise for /tf. plan_limits: what a received
    plan may ask (PlanLimits); stop: the controlled stop and the resume's bounds
    (StopConfig); controller: the controller core's parameters (ControllerConfig, and
    the design block the derived values come from).
    """

    require_reference: bool = spec(
        "answer no state before the planner's first body_plan (false: balance in place "
        "without a planner)")
    stale_timeout: float = spec("no joint_states this long: the safe command",
                                "s of wall time", low=0.0)
    safe_damping: float = shared_field("safe_damping")
    publish_effort_array: bool = spec(
        "also publish std_msgs/Float64MultiArray on effort_commands")
    status_rate: float = spec(
        "wbc/status rate; 0 = every tick (ticks with a warning or an error always get one)",
        "Hz of sim time", low=0.0)
    reference_frame: str = shared_field("reference_frame")
    publisher_depth: int = spec("history of joint_commands and wbc/status", "messages",
                                low=1)
    attribute_plans: bool = spec(
        "take body_plan with each message's publisher GID: only the planner's GID plans "
        "(false: a plain subscription, plans attributed by what they say)")
    planner_timeout: float = spec(
        "planner silence (no body_reference, or its body_plan publisher out of the graph) "
        "that makes the controller stop the robot itself; 0 = never",
        "s of wall and of sim time", low=0.0)
    graph_period: float = spec(
        "between two counts of the publishers of body_plan, body_reference, joint_states "
        "and imu/data", "s of wall time", low=0.0)
    diagnostics_period: float = shared_field("diagnostics_period")
    diagnostics_warn_hold: float = shared_field("diagnostics_warn_hold")
    max_clock_jump: float = shared_field("max_clock_jump")
    clock_resync_count: int = shared_field("clock_resync_count")
    plan_limits: PlanLimitsParameters  # type: ignore[valid-type]  (0 = derived)
    stop: StopParameters  # type: ignore[valid-type]
    publish_tf: bool = spec(
        "publish /tf (odom -> base_link from the estimate, the joints' links) and "
        "/tf_static (the fixed joints')")
    tf_rate: float = spec("/tf rate", "Hz of sim time", low=0.0)
    frame_prefix: str = spec(
        "put before every frame name (e.g. 'robot1/'), as robot_state_publisher's")
    odom_frame: str = shared_field("odom_frame")
    base_frame: str = shared_field("base_frame")
    odom_rate: float = spec("odom (nav_msgs/Odometry) rate", "Hz of sim time", low=0.0)
    odom: OdometryNoise  # the odometry's error model: odom's covariances
    gravity: float = shared_field("gravity")
    ground_friction: float = shared_field("ground_friction")
    envelope: EnvelopeSettings
    controller: ControllerParameters  # type: ignore[valid-type]  (design; 0 = derived)

    def __post_init__(self) -> None:
        for name in ("stale_timeout", "safe_damping", "status_rate", "planner_timeout",
                     "diagnostics_warn_hold"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        for name in ("graph_period", "diagnostics_period"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("tf_rate", "odom_rate"):
            rate = getattr(self, name)
            if not (rate > 0.0 and math.isfinite(rate)):
                raise ValueError(f"{name} must be finite and > 0 Hz, got {rate}")
        if not self.odom_frame:
            raise ValueError("odom_frame must not be empty")
        if not self.publisher_depth >= 1:
            raise ValueError(f"publisher_depth must be >= 1, got {self.publisher_depth}")
        _ = self.sim_clock  # its own checks raise ValueError

    @property
    def sim_clock(self) -> SimClockConfig:
        """The sensor stamps' timeline and /clock check (max_jump, resync_count)."""
        return SimClockConfig(max_jump=self.max_clock_jump, resync_count=self.clock_resync_count)
