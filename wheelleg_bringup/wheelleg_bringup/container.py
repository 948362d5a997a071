"""wheelleg_container: several wheelleg nodes in one process, on one executor, in one
thread (ROS 2 composition, as a component container does).

    wheelleg_container sim controller
    wheelleg_container --node sim --ros-args -p duration:=9.0 --node controller

Each node is still its own node on the graph: its name, namespace, parameters and
topics are those of its own process (``ros2 node list`` does not change). A node gets
the ROS arguments after its ``--node KIND`` (without any: the project's parameter files,
config/robot.yaml and its own, as ``<kind>_node`` alone gets them); arguments before the
first ``--node`` after ``--ros-args`` (e.g. ``-r __ns:=/robot1``) go to every node.

Why: a message between two nodes of one process is delivered within the process (Fast
DDS intra-process), and the answer of one is computed in the same thread, without
waking another process: the simulator and the controller in one container pay for one
wake-up per control period instead of two (docs/architecture.md, "Timing"). With the
simulator inside, its main loop drives the executor: the other nodes' callbacks run in
its waits. The recorder and the bag player run their own loops and stay processes of
their own.

Exit: when the simulator's run ends (its duration, a signal), else on SIGINT/SIGTERM
(or when every node that can finish, the scenario player or the path follower, has). An exception that
escapes a node's callback ends the container with status 1 and a line naming the
nodes it held (a launcher reports it as a dead node). Exit status 2: bad arguments or a
node's configuration error.
"""

from __future__ import annotations

import importlib
import sys
from dataclasses import dataclass

from wheelleg_common.params import ParameterError, with_project_params


@dataclass(frozen=True)
class NodeKind:
    """A node the container can hold: its module and class, its parameter section."""

    module: str
    cls: str
    params: str  # the name with_project_params knows it by (config/<file>.yaml)


#: What the container can hold, by the name given on its command line.
KINDS: dict[str, NodeKind] = {
    "sim": NodeKind("wheelleg_sim.ros.sim_node", "SimulatorNode", "simulator"),
    "controller": NodeKind("wheelleg_control.ros.controller_node", "ControllerNode",
                           "controller"),
    "joint_hold": NodeKind("wheelleg_control.ros.joint_hold_node", "JointHoldNode",
                           "joint_hold"),
    "planner": NodeKind("wheelleg_planner.ros.planner_node", "PlannerNode", "planner"),
    "scenario": NodeKind("wheelleg_planner.ros.scenario_node", "ScenarioNode", "scenario"),
    "path_follower": NodeKind("wheelleg_navigation.ros.path_follower_node",
                              "PathFollowerNode", "path_follower"),
}

USAGE = f"""usage: wheelleg_container KIND [KIND ...] [--ros-args ARGS]
       wheelleg_container [--ros-args ARGS] --node KIND [--ros-args ARGS] [--node KIND ...]

KIND: {', '.join(KINDS)}.
"""


def parse(argv: list[str]) -> tuple[list[str], list[tuple[str, list[str]]]]:
    """(global ROS arguments, [(kind, its ROS arguments), ...]) of the command line
    ``argv`` (no program name). ValueError on an unknown or missing kind."""
    if "--node" not in argv:  # the short form: kinds, then arguments for all
        cut = argv.index("--ros-args") if "--ros-args" in argv else len(argv)
        kinds, common = argv[:cut], argv[cut:]
        specs = [(kind, []) for kind in kinds]
    else:
        first = argv.index("--node")
        common, specs = argv[:first], []
        rest = argv[first:]
        while rest:
            if len(rest) < 2:
                raise ValueError("--node needs a kind")
            kind, rest = rest[1], rest[2:]
            cut = rest.index("--node") if "--node" in rest else len(rest)
            specs.append((kind, rest[:cut]))
            rest = rest[cut:]
    if not specs:
        raise ValueError("no node given")
    for kind, _ in specs:
        if kind not in KINDS:
            raise ValueError(f"unknown node kind {kind!r} (known: {', '.join(KINDS)})")
    if len({kind for kind, _ in specs}) != len(specs):
        raise ValueError("each kind at most once per container (one node name each)")
    return common, specs


def make_node(kind: str, ros_args: list[str]):
    """The node ``kind`` with its ROS arguments (the project's files if none given)."""
    spec = KINDS[kind]
    cls = getattr(importlib.import_module(spec.module), spec.cls)
    cli, _ = with_project_params(ros_args, spec.params, has_program=False)
    return cls(cli_args=cli) if cli else cls()


def main(args: list[str] | None = None) -> int:
    """Entry point (see the module docstring)."""
    argv = sys.argv[1:] if args is None else list(args)
    if any(a in ("-h", "--help") for a in argv):
        print(USAGE)
        print(__doc__.strip())
        return 0
    try:
        common, specs = parse(argv)
    except ValueError as exc:
        print(f"wheelleg_container: {exc}\n{USAGE}", file=sys.stderr)
        return 2
    from wheelleg_ros.node_runner import run_composed

    common = common[1:] if common[:1] == ["--ros-args"] else common
    try:
        return run_composed([kind for kind, _ in specs],
                            [lambda k=kind, a=ros_args: make_node(k, a) for kind, ros_args in specs],
                            common)
    except ParameterError as exc:
        print(f"wheelleg_container: configuration error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
