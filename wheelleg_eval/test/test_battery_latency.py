"""The late-torque proxies of the battery (wheelleg_eval.battery.latency): torques of
an earlier tick, and a controller slower than the control period."""

from __future__ import annotations

import dataclasses

import numpy as np

from wheelleg_eval.battery.latency import DelayedController, LateCommands, Lateness


@dataclasses.dataclass(frozen=True)
class Out:
    torques: np.ndarray
    mode: int


class Counting:
    """A controller whose k-th update (from 0) returns torques k and mode k."""

    config = "the config"

    def __init__(self) -> None:
        self.k = 0

    def update(self, m, ref):
        self.k += 1
        return Out(np.full(6, float(self.k - 1)), self.k - 1)


class Echo:
    """A controller answering the tick it is given as ``measurements``."""

    def update(self, m, ref):
        return Out(np.full(6, float(m)), m)


def test_delayed_controller_applies_the_previous_ticks_torques():
    """Tick k applies the torques computed at k - 1 (tick 0: its own, nothing is older);
    everything else is the controller's."""
    proxy = DelayedController(Counting(), 1)
    outs = [proxy.update(None, None) for _ in range(4)]
    assert [o.torques[0] for o in outs] == [0.0, 0.0, 1.0, 2.0]
    assert [o.mode for o in outs] == [0, 1, 2, 3]
    assert proxy.config == "the config"


def test_late_commands_in_time_are_fresh():
    """A controller that answers within the period: every period gets its own command."""
    proxy = LateCommands(Echo(), 0.002, Lateness(base=1.4e-3, tail=0.0, seed=1))
    outs = [proxy.update(k, None) for k in range(5)]
    assert [o.torques[0] for o in outs] == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert (proxy.fresh, proxy.late, proxy.oldest) == (5, 0, 0)


def test_late_commands_slower_than_the_period_skip_states_and_hold():
    """Taking 1.5 periods per state: the controller answers every other state, each
    answer applies from the period it arrives in (nothing before the first: zeros), and
    the commands applied are 1 or 2 periods old."""
    proxy = LateCommands(Echo(), 0.002, Lateness(base=3e-3, tail=0.0, seed=1))
    outs = [proxy.update(k, None) for k in range(6)]
    assert [o.torques[0] for o in outs] == [0.0, 0.0, 0.0, 2.0, 2.0, 4.0]
    assert [o.mode for o in outs] == [0, 0, 2, 2, 4, 4], "the newest output's other fields"
    assert (proxy.fresh, proxy.late, proxy.oldest) == (1, 5, 2)


def test_late_commands_draw_their_delays_from_the_seed():
    """The same seed, the same commands."""
    runs = []
    for _ in range(2):
        proxy = LateCommands(Echo(), 0.002, Lateness(base=1.4e-3, tail=0.6e-3, seed=3))
        runs.append([proxy.update(k, None).torques[0] for k in range(200)])
    assert runs[0] == runs[1]
    assert 0 < proxy.late < 200
