"""A battery case's definition (:class:`Case`) and the in-process loop's config it
runs with (:func:`configure`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Callable

from wheelleg_eval.battery.events import Event
from wheelleg_eval.battery.latency import Lateness
from wheelleg_eval.battery.record import Run
from wheelleg_eval.battery.results import Figure
from wheelleg_eval.in_process_loop import LoopConfig

#: A judge: a played case's record -> its figures (:mod:`.judges`).
Judge = Callable[[Run], list[Figure]]


@dataclass(frozen=True)
class Case:
    """One robustness case. ``sim`` / ``controller``: (field, value) pairs given to
    dataclasses.replace on the loop's SimConfig / ControllerConfig; ``latency_ticks``: the
    torques of tick k act at tick k + latency_ticks (latency.DelayedController);
    ``late_commands``: a controller slower than the period in a free-running graph
    (latency.LateCommands), None for none."""

    name: str
    group: str
    description: str  # what is done and what passes, with where the thresholds come from
    duration: float  # [s]
    script: tuple[Event, ...]
    judge: Judge
    sim: tuple[tuple[str, Any], ...] = ()
    controller: tuple[tuple[str, Any], ...] = ()
    latency_ticks: int = 0
    late_commands: Lateness | None = None
    fast: bool = False  # in the fast subset (the test suite)
    notes: tuple[str, ...] = ()  # set up by ``prepare``: what it chose and why
    # Makes the case to play from the loop's config (called by the runner), e.g. a box
    # case's speed and box position; None: the case is played as it is.
    prepare: Callable[[Case, LoopConfig], Case] | None = None


def configure(case: Case, base: LoopConfig) -> LoopConfig:
    """The loop's config ``base`` with the case's SimConfig / ControllerConfig changes;
    ValueError for a field the config does not have."""
    sim, controller = base.sim, base.controller
    for kind, config, changes in (("SimConfig", sim, case.sim),
                                  ("ControllerConfig", controller, case.controller)):
        fields = {f.name for f in dataclasses.fields(config)}
        for name, _ in changes:
            if name not in fields:
                raise ValueError(f"{kind} has no field {name!r}")
    if case.sim:
        sim = dataclasses.replace(sim, **dict(case.sim))
    if case.controller:
        controller = dataclasses.replace(controller, **dict(case.controller))
    return dataclasses.replace(base, sim=sim, controller=controller)
