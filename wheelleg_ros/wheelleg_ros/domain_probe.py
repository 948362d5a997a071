"""Is a simulator already running on this ROS domain? (``scripts/start.sh`` asks first.)

Two simulators on one domain both publish the global ``/clock``: every node with
``use_sim_time`` would follow both timelines (measured on an earlier main: started 5 s
apart, robot2 jumped at robot1's time and 2586 of 4501 ticks were degraded). Several
robots share ONE simulator instead (``start.sh --robots N``), as in Gazebo.

``python -m wheelleg_ros.domain_probe [--wait S]`` joins the domain (2.5 s when no other
node shows up: a graph that saturates both cores of a 2-core machine was measured to be named
later than 1 s; up to ``S`` s, default 4, while other nodes are there but no /clock
publisher yet: on a busy machine their endpoints take longer to be discovered) and exits 1
naming every node that publishes ``/clock``, 0 when none does.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

CLOCK = "/clock"
#: rmw's name of a node whose name discovery has not brought yet.
UNKNOWN = "_NODE_NAME_UNKNOWN_"


def other_clock_publishers(node) -> list[str]:
    """Full names of the nodes other than ``node`` that publish /clock, as ``node`` sees
    the graph now ("a node not yet named" for a writer whose node discovery has not
    named yet)."""
    me = node.get_fully_qualified_name()
    names = {f"{i.node_namespace.rstrip('/')}/{i.node_name}" if i.node_name != UNKNOWN
             else "a node not yet named" for i in node.get_publishers_info_by_topic(CLOCK)}
    return sorted(names - {me})


def clock_publishers(wait: float, quiet: float = 2.5) -> list[str]:
    """Full names of the nodes that publish /clock on this domain.

    Looks until a /clock publisher is seen (and named), for at most ``wait`` [s wall];
    on a domain where no other node shows up within ``quiet`` [s] it stops then (DDS
    discovery of a participant on LOCALHOST takes well under that; its endpoints, here
    /clock, can take longer on a busy machine, which is what ``wait`` is for)."""
    import rclpy
    from rclpy.node import Node

    context = rclpy.Context()
    rclpy.init(args=[], context=context)
    try:
        node = Node("wheelleg_domain_probe", context=context,
                    enable_rosout=False, start_parameter_services=False)
        try:
            start = time.monotonic()
            me = node.get_fully_qualified_name()
            while True:
                infos = node.get_publishers_info_by_topic(CLOCK)
                # a writer is discovered before its node's name: wait (<= 2 s) for it
                named = all(i.node_name != UNKNOWN for i in infos)
                now = time.monotonic() - start
                others = [n for n, ns in node.get_node_names_and_namespaces()
                          if f"{ns.rstrip('/')}/{n}" != me]
                if ((infos and named) or now >= wait + (2.0 if infos else 0.0)
                        or (not infos and not others and now >= quiet)):
                    return other_clock_publishers(node)
                time.sleep(0.05)
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m wheelleg_ros.domain_probe",
        description="Exit 1 (naming them) if nodes publish /clock on this ROS domain "
                    "(ROS_DOMAIN_ID), 0 if none does.")
    parser.add_argument("--wait", type=float, default=4.0,
                        help="how long to look at most [s] (DDS discovery; default 4; "
                             "2.5 s on a domain where no other node shows up)")
    args = parser.parse_args(argv)
    found = clock_publishers(args.wait)
    if not found:
        return 0
    domain = os.environ.get("ROS_DOMAIN_ID", "0")
    print(f"ROS_DOMAIN_ID={domain} already has a simulator: /clock is published by "
          f"{', '.join(found)}. Two simulators on one domain would fight over /clock. "
          "Stop that graph, start this one on another domain (--domain-id N), or run "
          "several robots in one world (--robots N).")
    return 1


if __name__ == "__main__":
    sys.exit(main())
