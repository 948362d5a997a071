"""The entry point every wheelleg node shares: --help, rclpy set-up, configuration
errors, the spin loop and a clean shutdown on SIGINT/SIGTERM.

The one module of wheelleg_common that uses rclpy (imported when a node runs).
"""

from __future__ import annotations

import gc
import sys
from typing import Callable, TypeVar

N = TypeVar("N")


def run_node(make_node: Callable[[], N], name: str, description: str,
             args: list[str] | None = None,
             run: Callable[[N, object], None] | None = None,
             done: Callable[[N], bool] | None = None) -> int:
    """Run the node that ``make_node`` builds until shutdown (or ``done(node)``).

    ``run(node, executor)`` replaces the default spin loop. Exit codes: 0 on a clean
    stop, 2 on a configuration error (the message names the parameter)."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.utilities import remove_ros_args

    argv = sys.argv if args is None else ["node", *args]
    if any(a in ("-h", "--help") for a in remove_ros_args(argv)[1:]):
        print(f"usage: {name} [--ros-args --params-file FILE -p NAME:=VALUE ...]\n")
        print(description.strip())
        return 0
    rclpy.init(args=args)
    try:
        node = make_node()
    except ValueError as exc:  # ParameterError is a ValueError
        print(f"{name}: configuration error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    # Everything made so far (modules, the node, models) lives as long as the process:
    # take it out of the cyclic garbage collector's reach, so that a collection scans
    # only what a callback allocates (a full collection of the start-up heap costs
    # milliseconds, a missed control period).
    gc.collect()
    gc.freeze()
    # EventsExecutor.spin() can hang and ignore signals: spin_once in a loop instead.
    executor = EventsExecutor()
    executor.add_node(node)
    try:
        if run is not None:
            run(node, executor)
        else:
            while rclpy.ok() and not (done is not None and done(node)):
                executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
