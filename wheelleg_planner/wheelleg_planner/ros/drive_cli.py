"""``drive SPEED``: drive with a velocity command (geometry_msgs/Twist on ``cmd_vel``).

The planner ramps its forward-speed reference to SPEED (bounded acceleration and jerk,
config/planner.yaml) and holds the yaw rate; a command that arrives during a jump is
applied when the jump ends. As for any commander of a robot with a cmd_vel time-out
(the planner's ``cmd_vel_timeout``, 0.5 s), the command is published ``--rate`` times a
second until Ctrl-C or ``--duration``; then the robot stops by itself. ``drive 0`` and
``--once`` send one message and exit.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence

from geometry_msgs.msg import Twist, TwistStamped

from wheelleg_planner.ros.cli import (
    EPILOG_COMMON,
    EXIT_OK,
    EXIT_TIMEOUT,
    RELIABLE,
    CliNode,
    fail,
    finite_float,
    parse_args,
    positive_float,
    run,
)


#: How long to stay after publishing, unless acknowledged earlier [s].
LINGER = 0.2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drive",
        usage="%(prog)s [-h] SPEED [--yaw-rate W] [--rate HZ] [--duration S | --once] "
              "[--timeout S] [--stamped] [--ros-args ...]",
        description=(
            "Drive the wheelleg robot at a forward speed and yaw rate: geometry_msgs/Twist\n"
            "(linear.x, angular.z) on cmd_vel, --rate times a second until Ctrl-C or\n"
            "--duration; the planner stops the robot cmd_vel_timeout (0.5 s) after the last."
        ),
        epilog=(
            "The planner clamps the speed to planner.max_forward_speed (3 m/s) and the\n"
            "yaw rate to planner.max_yaw_rate (1.5 rad/s), ramps the speed reference with\n"
            "bounded acceleration and jerk (0 -> 2 m/s in 3 s) and, during a jump, applies\n"
            "the command when the jump ends. `drive 0` (one message) stops at once.\n\n"
            "Exit status: 0 sent (--duration over, --once, or `drive 0`), 2 no planner\n"
            "within --timeout (or bad usage), 130 interrupted (Ctrl-C: the robot stops).\n\n"
            + EPILOG_COMMON
            + "\nExamples:\n"
            "  drive 2.0                 # until Ctrl-C\n"
            "  drive 1.0 --yaw-rate 0.3 --duration 5 --ros-args -r __ns:=/robot1\n"
            "  drive 0\n"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("speed", type=finite_float, metavar="SPEED",
                        help="forward speed along the heading [m/s] (negative: backwards)")
    parser.add_argument("--yaw-rate", type=finite_float, default=0.0, metavar="W",
                        help="yaw rate about the vertical [rad/s], positive turns left "
                        "(default 0)")
    parser.add_argument("--rate", type=positive_float, default=10.0, metavar="HZ",
                        help="messages per second of wall time (default 10; above 2 for the "
                        "planner's 0.5 s cmd_vel_timeout)")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--duration", type=positive_float, metavar="S",
                       help="stop publishing after S seconds of wall time (default: Ctrl-C)")
    group.add_argument("--once", action="store_true",
                       help="one message (the robot stops after cmd_vel_timeout, unless the "
                       "planner runs with cmd_vel_timeout:=0)")
    parser.add_argument("--timeout", type=positive_float, default=10.0, metavar="S",
                        help="how long to wait for the planner [s] (default 10)")
    parser.add_argument("--stamped", action="store_true",
                        help="publish geometry_msgs/TwistStamped (for a planner started "
                        "with cmd_vel_stamped:=true)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``drive``; returns the exit status."""
    args, full_argv = parse_args(build_parser(), argv)
    cli = CliNode("drive_cli", full_argv)
    try:
        return run(lambda: _drive(cli, args))
    finally:
        cli.close()


def _drive(cli: CliNode, args: argparse.Namespace) -> int:
    msg_type = TwistStamped if args.stamped else Twist
    pub = cli.node.create_publisher(msg_type, "cmd_vel", RELIABLE)
    if not cli.wait_for_planner([pub], also_publishes=["body_reference"],
                                timeout=args.timeout):
        return fail(
            f"no planner: nothing subscribes to {pub.topic_name} ({msg_type.__name__}) and "
            f"publishes body_reference (waited {args.timeout:g} s; is the planner running, in "
            "this ROS_DOMAIN_ID and namespace?)",
            EXIT_TIMEOUT,
        )
    msg = msg_type()
    twist = msg.twist if args.stamped else msg
    # TwistStamped: stamp zero = "now" (the planner applies commands on arrival).
    twist.linear.x = args.speed
    twist.angular.z = args.yaw_rate
    once = args.once or (args.speed == 0.0 and args.yaw_rate == 0.0)
    if once:
        cli.publish_and_linger(pub, msg, LINGER)
    else:
        pub.publish(msg)
    print(
        f"sent: forward speed {args.speed:g} m/s, yaw rate {args.yaw_rate:g} rad/s on "
        f"{pub.topic_name} ({pub.get_subscription_count()} subscriber(s))"
        + ("" if once else f", {args.rate:g} times a second "
           + (f"for {args.duration:g} s" if args.duration else "until Ctrl-C")),
        flush=True,
    )
    if once:
        return EXIT_OK
    period = 1.0 / args.rate
    start = time.monotonic()
    end = start + args.duration if args.duration else math.inf
    k = 1
    while True:
        due = min(start + k * period, end)
        cli.spin_until(lambda: time.monotonic() >= due, due - time.monotonic() + 1.0)
        if time.monotonic() >= end:
            break
        pub.publish(msg)
        k += 1
    print(f"done: {k} messages; the planner stops the robot cmd_vel_timeout after the last",
          flush=True)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
