"""``ros2 bag info``-style summary of a bag: files, size, duration, times, topics, and
what the recording misses (ticks missing from the per-tick topics, messages lost:
:mod:`wheelleg_bag.gaps`)."""

from __future__ import annotations

import time

from wheelleg_bag.gaps import bag_gaps
from wheelleg_bag.reader import Bag


def format_info(bag: Bag, gaps: bool = True) -> str:
    """The summary text (times local, as ros2 bag info prints them); ``gaps``: end
    with a ``Recording gaps:`` line (reads every message)."""
    topics = sorted(bag.topics.values(), key=lambda t: t.name)
    lines = [
        f"Files:             {bag.mcap_path.name}",
        f"Bag size:          {_size(bag.size_bytes())}",
        "Storage id:        mcap",
        f"ROS Distro:        {bag.ros_distro or 'unknown'}",
        f"Duration:          {bag.duration_ns * 1e-9:.3f}s",
        f"Start:             {_stamp(bag.start_ns)}",
        f"End:               {_stamp(bag.end_ns)}",
        f"Messages:          {bag.message_count}",
    ]
    label = "Topic information: "
    if not topics:
        lines.append(label)
    width = max((len(t.name) for t in topics), default=0)
    type_width = max((len(t.type) for t in topics), default=0)
    for i, t in enumerate(topics):
        lines.append(
            f"{label if i == 0 else ' ' * len(label)}Topic: {t.name:<{width}} | "
            f"Type: {t.type:<{type_width}} | Count: {t.message_count} | "
            f"Serialization Format: {t.serialization_format}"
        )
    if gaps:
        report = bag_gaps(bag)
        details = report.details()
        lines.append(f"Recording gaps:    {report.headline()}" + (":" if details else ""))
        lines.extend(f"                   {d}" for d in details)
    return "\n".join(lines)


def _size(n: int) -> str:
    value = float(n)
    for unit in ("B", "KiB", "MiB"):
        if value < 1024:
            return f"{value:.1f} {unit}"
        value /= 1024
    return f"{value:.1f} GiB"


def _stamp(ns: int) -> str:
    ms = ns // 1_000_000
    return (
        time.strftime("%b %d %Y %H:%M:%S", time.localtime(ms // 1000))
        + f".{ms % 1000:03d} ({ms // 1000}.{ms % 1000:03d})"
    )
