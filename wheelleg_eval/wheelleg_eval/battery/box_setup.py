"""A box case's setup, made from the loop's config before it runs: the speed (the
slowest the planner accepts the timed jump at) and where the box stands."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from wheelleg_eval.battery.case import Case
from wheelleg_eval.battery.events import SETTLE, BoxJump, Velocity
from wheelleg_eval.battery.planner_queries import axle_travel, jump_request, new_planner, \
    ramp_time
from wheelleg_eval.in_process_loop import LoopConfig

#: Box cases: the speeds tried, slowest first [m/s] (planner max_jump_speed: 2.5).
BOX_SPEEDS = (0.5, 1.0, 1.5, 2.0, 2.5)
#: Box cases: the box's near edge ahead of the wheels when the jump is commanded [m].
BOX_LEAD = 1.5
#: The box's width (along y, centred on the robot's path) [m].
BOX_WIDTH = 1.0
#: How long a box case runs after the wheels reach the box's near edge [s].
AFTER_BOX = 2.5


@dataclass(frozen=True)
class PlaceBox:
    """Prepares a box case for a box ``height`` [m] high and ``depth`` [m] deep: at the
    slowest of BOX_SPEEDS whose timed jump a planner of its own accepts (the fastest if
    none does), commanded SETTLE s after the speed ramp, the box's near edge BOX_LEAD
    ahead of where the reference's travel puts the wheels at the command."""

    height: float
    depth: float

    def __call__(self, case: Case, config: LoopConfig) -> Case:
        notes: list[str] = []
        rejected: list[tuple[list[float], str]] = []  # (speeds, reason), same reasons merged
        for speed in BOX_SPEEDS:
            t_cmd = ramp_time(speed, config) + SETTLE
            planner = new_planner(config)
            planner.set_velocity_command(speed, 0.0, 0.0)
            decision = planner.request_jump(jump_request(top=self.height, distance=BOX_LEAD,
                                                         depth=self.depth), t_cmd)
            if decision.accepted:
                notes.append(f"run at {speed:g} m/s: the slowest the planner accepts")
                break
            if speed == BOX_SPEEDS[-1]:
                break  # the last one's answer is the run's own
            if rejected and rejected[-1][1] == decision.reason:
                rejected[-1][0].append(speed)
            else:
                rejected.append(([speed], decision.reason))
        notes[:0] = [f"at {', '.join(f'{v:g}' for v in speeds)} m/s the planner rejects: "
                     f"{reason}" for speeds, reason in rejected]
        x0 = config.sim.initial_wheel_x + axle_travel(speed, t_cmd, config) + BOX_LEAD
        return dataclasses.replace(
            case, duration=t_cmd + BOX_LEAD / speed + AFTER_BOX,
            script=(Velocity(0.0, speed), BoxJump(t_cmd, 0)),
            sim=(("obstacle_x", (x0,)), ("obstacle_depth", (self.depth,)),
                 ("obstacle_width", (BOX_WIDTH,)), ("obstacle_height", (self.height,))),
            notes=tuple(notes), prepare=None)
