"""The robots of a bag: which namespaces hold a robot, and which topics belong to which
(no rclpy, no bag reading: topic names only).

Several robots share one world and one recording (``scripts/start.sh --robots N``): each
robot's topics live under its namespace (``/robot1/joint_states``, ``/robot2/wbc/status``),
beside global ones (``/clock``, ``/tf``, ``/tf_static``) and the simulator's root topics
(``/diagnostics``). A *robot namespace* is one that holds ``joint_states``; a bag without
any (a controller-only recording) takes the namespaces of the other robot topics. The
root namespace is written ``/``. Every bag tool picks its robot through
:func:`choose_namespace` and its topics through :func:`join` (an exact name, never a
suffix search: another robot's topic can never be picked).
"""

from __future__ import annotations

import re
from typing import Iterable

ROOT = "/"
#: Topics every robot tool may use whatever robot it looks at (absolute names).
GLOBAL_TOPICS = ("/clock", "/tf", "/tf_static", "/world_description")
#: The topic that makes a namespace a robot's (relative name).
ROBOT_MARKER = "joint_states"
#: Relative names of a robot's own topics (a bag without any ROBOT_MARKER finds its
#: robots by these).
ROBOT_TOPICS = ("joint_states", "imu/data", "joint_commands", "ground_truth/odom",
                "wbc/status", "body_reference", "body_plan", "jump_status",
                "robot_description", "cmd_vel", "jump_command")
_NAME = re.compile(r"[A-Za-z_~][A-Za-z0-9_]*")


class NamespaceError(ValueError):
    """No robot namespace can be chosen (several and none given, or not in the bag)."""


def normalize(namespace: str) -> str:
    """``robot2``, ``/robot2`` or ``/robot2/`` -> ``/robot2``; ``""`` or ``/`` -> ``/``
    (ValueError if a part is not a ROS name)."""
    parts = [p for p in namespace.strip().split("/") if p]
    for part in parts:
        if not _NAME.fullmatch(part):
            raise ValueError(f"'{namespace}' is not a namespace ('{part}' is not a ROS name)")
    return "/" + "/".join(parts)


def join(namespace: str, name: str) -> str:
    """The full name of ``name`` in ``namespace``: ``/robot2`` + ``wbc/status`` ->
    ``/robot2/wbc/status``; an absolute ``name`` is returned as is."""
    if name.startswith("/"):
        return name
    namespace = normalize(namespace)
    return ("" if namespace == ROOT else namespace) + "/" + name.strip("/")


def namespace_of(topic: str, name: str) -> str | None:
    """The namespace in which ``topic`` (full name) is the relative ``name``, else None:
    (``/robot1/imu/data``, ``imu/data``) -> ``/robot1``; (``/imu/data``, ...) -> ``/``."""
    tail = "/" + name.strip("/")
    if not topic.endswith(tail):
        return None
    head = topic[: len(topic) - len(tail)]
    return head or ROOT


def robot_namespaces(topics: Iterable[str]) -> list[str]:
    """The robot namespaces of a bag's topic names (full names), in natural order
    (``/robot2`` before ``/robot10``): those holding ``joint_states``; if none does,
    those holding any other robot topic (:data:`ROBOT_TOPICS`); [] for neither."""
    names = list(topics)
    for markers in ((ROBOT_MARKER,), ROBOT_TOPICS):
        found = {ns for topic in names for marker in markers
                 if (ns := namespace_of(topic, marker)) is not None}
        if found:
            return sorted(found, key=_natural)
    return []


def describe(namespaces: Iterable[str]) -> str:
    """``/robot1, /robot2`` (for messages; the root is ``/ (the root namespace)``)."""
    return ", ".join(f"{ns} (the root namespace)" if ns == ROOT else ns for ns in namespaces)


def choose_namespace(topics: Iterable[str], namespace: str | None) -> str:
    """The robot namespace a tool looks at: ``namespace`` (normalized; it must hold a
    robot when the bag has any), else the bag's only robot namespace, else ``/`` for a
    bag without robot topics. NamespaceError, listing the bag's robots, when the bag holds
    several and none is given, or the given one holds none."""
    robots = robot_namespaces(topics)
    if namespace is not None and namespace != "":
        chosen = normalize(namespace)
        if robots and chosen not in robots:
            raise NamespaceError(f"no robot in namespace {chosen}: the bag holds "
                                 f"robot{'s' if len(robots) > 1 else ''} {describe(robots)}")
        return chosen
    if len(robots) > 1:
        raise NamespaceError(f"the bag holds robots {describe(robots)}: choose one with --ns")
    return robots[0] if robots else ROOT


def owner(topic: str, robots: Iterable[str]) -> str:
    """The robot namespace a topic belongs to: the longest of ``robots`` it lies under,
    else ``/`` (the root: the simulator's topics, globals, a single unnamespaced robot)."""
    best = ROOT
    for ns in robots:
        if ns != ROOT and topic.startswith(ns + "/") and len(ns) > len(best):
            best = ns
    return best


def in_scope(topic: str, namespace: str, robots: Iterable[str]) -> bool:
    """``topic`` is one a tool looking at the robot in ``namespace`` uses: the robot's own
    (under its namespace and no other robot's) or a global one (:data:`GLOBAL_TOPICS`)."""
    return topic in GLOBAL_TOPICS or owner(topic, robots) == normalize(namespace)


def scope_topics(topics: Iterable[str], namespace: str) -> list[str]:
    """The topics (sorted) of ``topics`` in scope of the robot in ``namespace``."""
    names = list(topics)
    robots = robot_namespaces(names)
    return sorted(t for t in names if in_scope(t, namespace, robots))


def _natural(text: str) -> list:
    return [int(p) if p.isdigit() else p for p in re.split(r"(\d+)", text)]
