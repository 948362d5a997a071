"""A scripted run: speed and jump commands at sim times (config/scenario.yaml)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Scenario:
    """Commands of a run, at sim times [s]; speeds [m/s]; the jumps' wheel clearances H_pt
    [m] (each sent as JumpCommand.wheel_clearance: the paper's H_pt, no obstacle)."""

    duration: float
    speed_command_times: tuple[float, ...]
    speed_commands: tuple[float, ...]
    # May be left out for a run without jumps (ROS 2 cannot type an empty list).
    jump_times: tuple[float, ...] = ()
    jump_clearances: tuple[float, ...] = ()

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

    @property
    def jump_heights(self) -> tuple[float, ...]:
        """The old name of :attr:`jump_clearances` (H_pt [m]), for callers written before
        JumpCommand split the obstacle's top from the wheel clearance."""
        return self.jump_clearances

    def events(self) -> list[tuple[float, str, float]]:
        """(time, 'speed' | 'jump', value), ordered by time (speed first at equal times);
        a jump's value is its wheel clearance H_pt [m]."""
        events = [(t, "speed", v) for t, v in zip(self.speed_command_times, self.speed_commands)]
        events += [(t, "jump", h) for t, h in zip(self.jump_times, self.jump_clearances)]
        return sorted(events, key=lambda e: (e[0], e[1] != "speed"))
