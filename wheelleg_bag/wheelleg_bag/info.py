"""``ros2 bag info``-style summary of a bag: files, size, duration, times, topics, and
what the recording misses (ticks missing from the per-tick topics, messages lost:
:mod:`wheelleg_bag.gaps`). A bag of several robots (:mod:`wheelleg_bag.robots`) also
gets one ``Robots:`` line per namespace (topics, messages, its recording gaps); with a
namespace, only that robot's topics and the global ones are listed and counted."""

from __future__ import annotations

import time

from wheelleg_bag import robots
from wheelleg_bag.gaps import bag_gaps
from wheelleg_bag.reader import Bag

INDENT = " " * 19


def format_info(bag: Bag, gaps: bool = True, ns: str | None = None) -> str:
    """The summary text (times local, as ros2 bag info prints them); ``gaps``: end
    with a ``Recording gaps:`` line (reads every message); ``ns``: the robot in that
    namespace only (its topics and the global ones; NamespaceError if the bag holds no
    robot there)."""
    every = robots.robot_namespaces(bag.topics)
    chosen = None if ns is None else robots.choose_namespace(bag.topics, ns)
    names = list(bag.topics) if chosen is None else robots.scope_topics(bag.topics, chosen)
    topics = sorted((bag.topics[n] for n in names), key=lambda t: t.name)
    messages = bag.message_count if chosen is None else sum(t.message_count for t in topics)
    lines = [
        f"Files:             {bag.mcap_path.name}",
        f"Bag size:          {_size(bag.size_bytes())}",
        "Storage id:        mcap",
        f"ROS Distro:        {bag.ros_distro or 'unknown'}",
        f"Duration:          {bag.duration_ns * 1e-9:.3f}s",
        f"Start:             {_stamp(bag.start_ns)}",
        f"End:               {_stamp(bag.end_ns)}",
        f"Messages:          {messages}",
    ]
    if chosen is not None:
        lines.append(f"Robot:             {chosen} (its topics and {', '.join(robots.GLOBAL_TOPICS)})")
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
    report = bag_gaps(bag) if gaps else None
    if chosen is None and len(every) > 1:
        label = "Robots:            "
        for i, robot in enumerate(every):
            own = [n for n in bag.topics if robots.owner(n, every) == robot]
            count = sum(bag.topics[n].message_count for n in own)
            line = f"{label if i == 0 else INDENT}{robot}: {len(own)} topics, {count} messages"
            if report is not None:
                line += f"; recording gaps: {report.select(own).headline()}"
            lines.append(line)
    if report is not None:
        if chosen is not None:
            report = report.select(names)
        details = report.details()
        lines.append(f"Recording gaps:    {report.headline()}" + (":" if details else ""))
        lines.extend(f"{INDENT}{d}" for d in details)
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
