"""One commander per robot (no rclpy): who publishes ``joint_commands`` according to the
ROS graph, which of them is the commander, and what to report.

The simulator applies commands from one publisher at a time: the first valid command
claims the topic for its publisher (identified by the publisher GID that rmw gives with
each message, see :mod:`wheelleg_ros.gid_inbox`); commands of any other publisher are
refused and counted. The claim is released when the commander leaves the graph (a
restarted controller then claims again). More than one publisher on the topic is an
ERROR on ``diagnostics`` and in the log, naming each publisher's node and GID. When the
GIDs are not available (``attributable`` False) the commands cannot be told apart: the
simulator says so and goes on as before (the first answer to a state wins).
"""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_common.publisher_id import gid_text
from wheelleg_sim.command_gate import ERROR, OK, WARN

#: How a publisher whose node is not (yet) known is named.
UNKNOWN_NODE = "unknown node"

@dataclass(frozen=True)
class Publisher:
    """A publisher of the topic: its node's fully qualified name and its GID."""

    node: str
    gid: bytes

    @property
    def known(self) -> bool:
        """The node's name is known (rmw_fastrtps names endpoints before it learns their
        node: "_NODE_NAMESPACE_UNKNOWN_/_NODE_NAME_UNKNOWN_")."""
        return "_UNKNOWN_" not in self.node

    def label(self) -> str:
        return f"{self.node if self.known else UNKNOWN_NODE} ({gid_text(self.gid)})"


class CommanderWatch:
    """The publishers of one topic (from periodic graph checks) and its commander."""

    def __init__(self, topic: str, attributable: bool) -> None:
        self.topic = topic
        self.attributable = attributable
        self.publishers: tuple[Publisher, ...] | None = None  # None before the first check
        self.commander: bytes | None = None  # GID of the claimed commander
        self.commander_label = "-"
        self.claimed_at: float | None = None  # sim time of the claim [s]
        self.foreign = 0  # refused commands of other publishers
        self.max_publishers = 0  # most publishers seen at once

    # -- the graph ----------------------------------------------------------------

    def label_of(self, gid: bytes | None) -> str:
        for p in self.publishers or ():
            if p.gid == gid and p.known:
                return p.label()
        return f"{UNKNOWN_NODE} ({gid_text(gid)})"

    def update(self, publishers: list[Publisher]) -> list[tuple[int, str]]:
        """A new graph snapshot; the (level, line) pairs to log (when it changed)."""
        new = tuple(sorted(set(publishers), key=lambda p: (p.node, p.gid)))
        old, self.publishers = self.publishers, new
        self.max_publishers = max(self.max_publishers, len(new))
        lines: list[tuple[int, str]] = []
        if self.commander is not None:  # named once its node is discovered
            label = self.label_of(self.commander)
            if not label.startswith(UNKNOWN_NODE):
                self.commander_label = label
        if (self.commander is not None
                and all(p.gid != self.commander for p in new)):
            lines.append((WARN, f"the commander {self.commander_label} left the graph "
                                f"({self.topic}): the next valid command claims"))
            self.commander, self.commander_label, self.claimed_at = None, "-", None
        if old is None or set(old) != set(new):
            if len(new) > 1:
                lines.append((ERROR, self.publishers_text()))
            elif old is not None and len(old) > 1 and len(new) == 1:
                lines.append((OK, f"one publisher on {self.topic} again: {new[0].label()}"))
        return lines

    def publishers_text(self) -> str:
        """'N publishers on <topic>: a (gid), b (gid); <what the simulator does>'."""
        pubs = self.publishers or ()
        text = f"{len(pubs)} publishers on {self.topic}: " + ", ".join(
            p.label() for p in pubs)
        if not self.attributable:
            return text + "; commands not attributable"
        if self.commander is None:
            return text + "; the first valid command claims"
        return (text + f"; applying the commander {self.commander_label}'s only "
                       f"({self.foreign} refused from others)")

    def commander_present(self) -> bool:
        """The commander (or, unclaimed or not attributable, any publisher) is in the
        graph; True before the first check."""
        if self.publishers is None:
            return True
        if self.attributable and self.commander is not None:
            return any(p.gid == self.commander for p in self.publishers)
        return len(self.publishers) > 0

    # -- messages ------------------------------------------------------------------

    def in_graph(self, gid: bytes | None) -> bool:
        """The last graph check saw the publisher ``gid`` (with its node's name)."""
        return any(p.gid == gid and p.known for p in self.publishers or ())

    def is_foreign(self, gid: bytes | None) -> bool:
        """A message of ``gid`` comes from another publisher than the commander."""
        return (self.attributable and self.commander is not None and gid is not None
                and gid != self.commander)

    def claim(self, gid: bytes | None, time: float) -> str | None:
        """The publisher of the first valid command claims the topic at sim time
        ``time`` [s]; the line to log (None if nothing changed)."""
        if not self.attributable or gid is None or self.commander is not None:
            return None
        self.commander, self.claimed_at = gid, time
        self.commander_label = self.label_of(gid)
        return (f"commander: {self.commander_label} claims {self.topic} at t = "
                f"{time:.3f} s; commands of other publishers are refused")

    def status(self, started: bool) -> tuple[int, str] | None:
        """(level, text) for diagnostics: ERROR with more than one publisher, or with
        none once sim time runs; None otherwise."""
        pubs = self.publishers
        if pubs is None:
            return None
        if len(pubs) > 1:
            return ERROR, self.publishers_text()
        if not pubs and started:
            return ERROR, f"no publisher on {self.topic}: no commander"
        return None

    def values(self) -> dict[str, str]:
        """Key/values for diagnostics."""
        return {
            "joint_commands_publishers": "?" if self.publishers is None
            else str(len(self.publishers)),
            "publishers": ", ".join(p.label() for p in self.publishers or ()) or "-",
            "commander": self.commander_label,
            "commands_attributable": "true" if self.attributable else "false",
            "commands_foreign": str(self.foreign),
        }
