"""Other publishers of /clock on the simulator's domain (no rclpy): a second simulator
drives every use_sim_time node with two timelines, an ERROR while it lasts (start.sh
refuses such a domain before it starts)."""

from __future__ import annotations

from typing import Sequence

from wheelleg_common.levels import ERROR


class ClockWatch:
    """The nodes other than the simulator that publish /clock, from periodic looks."""

    def __init__(self) -> None:
        self.others: tuple[str, ...] = ()  # their full names, as the last look saw them

    def news(self, others: Sequence[str]) -> str | None:
        """The ERROR line to log (and to keep as each robot's problem) when the look
        ``others`` shows publishers other than the last look did; None otherwise. The
        caller sets :attr:`others` after reporting it."""
        if others and tuple(others) != self.others:
            return (f"/clock is also published by {', '.join(others)}: two simulators on "
                    "one domain drive every use_sim_time node with two timelines; stop "
                    "one, or run several robots in one simulator (start.sh --robots N)")
        return None

    def status(self) -> tuple[int, str] | None:
        """(ERROR, text) for diagnostics while another node publishes /clock."""
        if self.others:
            return ERROR, (f"/clock is also published by {', '.join(self.others)}: another "
                           "simulator on this domain")
        return None
