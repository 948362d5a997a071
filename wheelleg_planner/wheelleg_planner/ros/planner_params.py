"""The planner node's parameters (``config/planner.yaml`` and the shared
``config/robot.yaml``), declared by the node with wheelleg_ros.parameters.declare_config."""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_common.params import spec
from wheelleg_common.settings import EnvelopeSettings, shared_field
from wheelleg_planner.config import PlannerParameters
from wheelleg_planner.jump_action import JumpActionConfig
from wheelleg_ros.input_report import InputGuardParams


@dataclass(frozen=True)
class PlannerNodeConfig(InputGuardParams):
    """Parameters of the planner node. ``planner.*`` are the planner core's
    (PlannerParameters: design choices, 0 = derived from robot_description; see
    wheelleg_planner.config); the shared settings (gravity, ground_friction, the
    envelope, reference_frame, the /clock check and the diagnostics timing) come from
    config/robot.yaml; ``action_*`` are the jump action's (jump_action.JumpActionConfig)."""

    reference_rate: float = spec(
        "body_reference rate (with sim time one sample per /clock that crosses a multiple "
        "of 1 / reference_rate)", "Hz of sim time", low=0.0)
    command_lead: float = spec("a command takes effect this long after the node's clock",
                               "s", low=0.0)
    max_schedule_ahead: float = spec(
        "a jump stamped further ahead of the clock is rejected (a wall-clock stamp on a "
        "sim-time graph is ~1.8e9 s ahead)", "s", low=0.0)
    max_command_age: float = spec(
        "a jump stamped further before the clock is rejected (stale); stamp 0 is now", "s",
        low=0.0)
    plan_history: float = spec("the published body_plan keeps this much of the past", "s",
                               low=0.0)
    cmd_vel_stamped: bool = spec("true: cmd_vel is geometry_msgs/TwistStamped, else Twist")
    cmd_vel_timeout: float = spec(
        "no cmd_vel this long while the robot was commanded to move: it is stopped "
        "(ramped at the limits, after a jump in progress); 0 = off (a cmd_vel holds until "
        "the next one)", "s of the node's clock (sim time with use_sim_time)", low=0.0)
    reference_frame: str = shared_field("reference_frame")
    gravity: float = shared_field("gravity")
    ground_friction: float = shared_field("ground_friction")
    envelope: EnvelopeSettings
    planner: PlannerParameters  # type: ignore[valid-type]
    max_clock_jump: float = shared_field("max_clock_jump")
    clock_resync_count: int = shared_field("clock_resync_count")
    diagnostics_period: float = shared_field("diagnostics_period")
    diagnostics_warn_hold: float = shared_field("diagnostics_warn_hold")
    action_landing_window: float = spec(
        "the jump action's result measures the landing this long after touchdown",
        "s of sim time", low=0.0)
    action_upright_tilt: float = spec(
        "the result says upright if |pitch| and |roll| stayed below this", "rad", low=0.0)
    action_feedback_period: float = spec("feedback between phase changes, every this long",
                                         "s of sim time", low=0.0)
    action_clock_timeout: float = spec(
        "a goal whose jump sees no /clock this long is aborted", "s of wall time", low=0.0)

    @property
    def action(self) -> JumpActionConfig:
        return JumpActionConfig(
            landing_window=self.action_landing_window, upright_tilt=self.action_upright_tilt,
            feedback_period=self.action_feedback_period,
            clock_timeout=self.action_clock_timeout)

    def __post_init__(self) -> None:
        self.check_input_guard()
        _ = self.action
        if not self.reference_rate > 0:
            raise ValueError(f"reference_rate must be > 0 Hz, got {self.reference_rate}")
        for name in ("command_lead", "max_schedule_ahead", "max_command_age", "plan_history",
                     "cmd_vel_timeout"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0 s, got {getattr(self, name)}")
