"""A scripted run: speed and jump commands at sim times (config/scenario.yaml)."""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_common.params import spec


@dataclass(frozen=True)
class Scenario:
    """Commands of a run, at sim times [s]; speeds [m/s]; the jumps' wheel clearances H_pt
    [m] (each sent as JumpCommand.wheel_clearance: the paper's H_pt, no obstacle)."""

    duration: float = spec("sim time of the run, > 0", "s")
    speed_command_times: tuple[float, ...] = spec(
        "when each forward-speed command is given, increasing", "s of sim time")
    speed_commands: tuple[float, ...] = spec("forward speed of each command", "m/s")
    # May be left out for a run without jumps (ROS 2 cannot type an empty list).
    jump_times: tuple[float, ...] = spec("when each jump command is given, increasing",
                                         "s of sim time", default=())
    jump_clearances: tuple[float, ...] = spec(
        "each jump's wheel clearance H_pt (JumpCommand.wheel_clearance)", "m", default=())

    def __post_init__(self) -> None:
        if not self.duration > 0.0:
            raise ValueError(f"duration must be > 0 s, got {self.duration}")
        if len(self.speed_command_times) != len(self.speed_commands):
            raise ValueError("speed_command_times and speed_commands differ in length")
        if len(self.jump_times) != len(self.jump_clearances):
            raise ValueError("jump_times and jump_clearances differ in length")
        for name in ("speed_command_times", "jump_times"):
            times = getattr(self, name)
            if list(times) != sorted(times) or any(t < 0.0 for t in times):
                raise ValueError(f"{name} must be >= 0 and increasing, got {times}")

    def events(self) -> list[tuple[float, str, float]]:
        """(time, 'speed' | 'jump', value), ordered by time (speed first at equal times);
        a jump's value is its wheel clearance H_pt [m]."""
        events = [(t, "speed", v) for t, v in zip(self.speed_command_times, self.speed_commands)]
        events += [(t, "jump", h) for t, h in zip(self.jump_times, self.jump_clearances)]
        return sorted(events, key=lambda e: (e[0], e[1] != "speed"))
