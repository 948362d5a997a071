"""``jump HEIGHT``: send one jump command to the planner and print its answer.

HEIGHT is the obstacle's top above the ground (JumpCommand.obstacle_height): the planner
chooses the wheel clearance H_pt over it; ``--clearance H`` asks for an explicit H_pt
(JumpCommand.wheel_clearance; alone, HEIGHT 0, or with HEIGHT as a check).

Publishes a wheelleg_msgs/JumpCommand on ``jump_command`` once the planner's
subscription has matched, waits for the planner's jump_status answer to it (the first
ACCEPTED or REJECTED event after publishing whose H_pt fits the command: see
:func:`answers`) and prints ``accepted: ...`` or ``rejected: <reason>``. With
``--follow`` it then prints each phase change of that jump until the robot is back in
stance.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence

from rosgraph_msgs.msg import Clock
from wheelleg_msgs.msg import BodyReference, JumpCommand, JumpStatus

from wheelleg_planner.ros.cli import (
    EPILOG_COMMON,
    EXIT_OK,
    EXIT_REJECTED,
    EXIT_TIMEOUT,
    RELIABLE,
    CliNode,
    fail,
    parse_args,
    positive_float,
    run,
)
from wheelleg_ros.qos import best_effort

PHASE_NAMES = {
    BodyReference.PHASE_STANCE: "stance",
    BodyReference.PHASE_TAKEOFF: "takeoff",
    BodyReference.PHASE_FLIGHT: "flight",
    BodyReference.PHASE_BUFFER: "buffer",
}

#: Longest wait for a first /clock message when a /clock publisher exists [s].
CLOCK_WAIT = 1.0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="jump",
        usage="%(prog)s [-h] [HEIGHT] [--clearance H] [--distance D] [--depth L] "
        "[--timeout S] [--follow] [--ros-args ...]",
        description=(
            "Ask the wheelleg planner for a jump (wheelleg_msgs/JumpCommand on\n"
            "jump_command) and print its answer from jump_status:\n"
            "  accepted: <plan summary>; <plan times t01, t12, t23, ...>   or\n"
            "  rejected: <reason>"
        ),
        epilog=(
            "HEIGHT is the obstacle's top; the planner flies the wheels' lowest point to\n"
            "H_pt = HEIGHT + 0.043 m at the apex (planner.wheel_height_tracking_error +\n"
            "planner.required_obstacle_clearance of config/planner.yaml), and with\n"
            "--distance to the smallest H_pt that clears the box's depth at the speed.\n"
            "--clearance H asks for H_pt = H in [planner.min_jump_height,\n"
            "planner.max_jump_height] (0.25-0.515 m: 0.515 is where the knee torque rule\n"
            "binds). A jump is refused while one is under way, above\n"
            "planner.max_jump_speed, beyond the knee torque and grip rules or (--distance)\n"
            "when no takeoff time clears the box; the reason says what would work (the\n"
            "speed that clears it, or the box that clears at max_jump_speed).\n\n"
            "Exit status: 0 accepted (with --follow: and back in stance), 1 rejected,\n"
            "2 no planner or no answer within --timeout (or bad usage), 130 interrupted.\n\n"
            + EPILOG_COMMON
            + "\nExamples:\n"
            "  jump --clearance 0.45              # the paper's jump: wheels 0.45 m up\n"
            "  jump 0.30 --distance 2.0 --depth 0.2 --follow   # over a 0.30 m box\n"
            "  jump 0.30 --ros-args -r __ns:=/robot1\n"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "height", type=float, metavar="HEIGHT", nargs="?", default=0.0,
        help="the obstacle's top above the ground [m] (default 0: none, give --clearance)",
    )
    parser.add_argument(
        "--clearance", type=float, default=0.0, metavar="H",
        help="explicit wheel clearance H_pt at the apex [m] (default 0: the planner "
        "chooses it from HEIGHT)",
    )
    parser.add_argument(
        "--distance", type=float, metavar="D",
        help="distance from the wheels' contact point to the obstacle's near edge [m]; "
        "the planner then times the takeoff to clear it (default: jump at once)",
    )
    parser.add_argument(
        "--depth", type=float, default=0.0, metavar="L",
        help="length of the obstacle along the heading [m] (default 0: thin)",
    )
    parser.add_argument(
        "--timeout", type=positive_float, default=10.0, metavar="S",
        help="how long to wait for the planner to match, for its answer and, with "
        "--follow, for each phase change [s] (default 10)",
    )
    parser.add_argument(
        "--follow", action="store_true",
        help="after an accepted jump, print each phase change until it is back in stance",
    )
    return parser


def same_height(a: float, b: float) -> bool:
    """Equal heights; NaN matches NaN (the planner echoes the command's value)."""
    return a == b or (math.isnan(a) and math.isnan(b))


def answers(status: JumpStatus, height: float, clearance: float) -> bool:
    """Whether ``status`` (ACCEPTED or REJECTED) can answer a command of obstacle top
    ``height`` and wheel clearance ``clearance``: its obstacle_height field is the H_pt
    planned (accepted: the clearance asked, or above the top) or asked (rejected: the
    clearance if not 0, else the top)."""
    if status.event == JumpStatus.EVENT_REJECTED:
        return same_height(status.obstacle_height, clearance if clearance != 0.0 else height)
    if clearance != 0.0:
        return same_height(status.obstacle_height, clearance)
    return status.obstacle_height > height


def stamp_s(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def describe_plan(status: JumpStatus) -> str:
    """The plan times of an ACCEPTED status, one line."""
    return (
        f"H_pt {status.obstacle_height:.3f} m, takeoff at {stamp_s(status.takeoff_time):.3f} s, "
        f"t01 {status.takeoff_duration:.4f} s, "
        f"t12 {status.rise_duration:.4f} s, t23 {status.fall_duration:.4f} s, "
        f"buffer {status.buffer_duration:.3f} s, v1 {status.liftoff_speed:.3f} m/s, "
        f"v3 {status.touchdown_speed:.3f} m/s, apex {status.apex_height:.3f} m"
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``jump``; returns the exit status."""
    args, full_argv = parse_args(build_parser(), argv)
    cli = CliNode("jump_cli", full_argv)
    try:
        return run(lambda: _jump(cli, args))
    finally:
        cli.close()


def _jump(cli: CliNode, args: argparse.Namespace) -> int:
    node = cli.node
    statuses: list[JumpStatus] = []
    clocks: list[Clock] = []
    status_sub = node.create_subscription(JumpStatus, "jump_status", statuses.append, RELIABLE)
    # Best effort takes /clock from reliable and best-effort publishers alike.
    node.create_subscription(Clock, "/clock", clocks.append, best_effort(1))
    pub = node.create_publisher(JumpCommand, "jump_command", RELIABLE)
    if not cli.wait_for_planner([pub], [status_sub], timeout=args.timeout):
        return fail(
            f"no planner: nothing subscribes to {pub.topic_name} and publishes "
            f"{status_sub.topic_name} (waited {args.timeout:g} s; is the planner running, "
            "in this ROS_DOMAIN_ID and namespace?)",
            EXIT_TIMEOUT,
        )
    if node.count_publishers("/clock") > 0:
        cli.spin_until(lambda: bool(clocks), min(CLOCK_WAIT, args.timeout))

    command = JumpCommand()
    if clocks:
        command.header.stamp = clocks[-1].clock
    # else: stamp zero = "now" for the planner
    command.obstacle_height = args.height
    command.wheel_clearance = args.clearance
    command.has_distance = args.distance is not None
    command.distance_to_obstacle = args.distance if args.distance is not None else 0.0
    command.obstacle_depth = args.depth

    cli.drain()
    first = len(statuses)
    pub.publish(command)  # the answer on jump_status tells that it arrived

    def answer() -> int | None:
        """Index in ``statuses`` of the answer to our command, if it has come."""
        for index in range(first, len(statuses)):
            status = statuses[index]
            if status.event in (
                JumpStatus.EVENT_ACCEPTED, JumpStatus.EVENT_REJECTED
            ) and answers(status, args.height, args.clearance):
                return index
        return None

    if not cli.spin_until(lambda: answer() is not None, args.timeout):
        return fail(f"no answer on {status_sub.topic_name} within {args.timeout:g} s",
                    EXIT_TIMEOUT)
    index = answer()
    assert index is not None
    status = statuses[index]
    if status.event == JumpStatus.EVENT_REJECTED:
        print(f"rejected: {status.reason}", flush=True)
        return EXIT_REJECTED
    print(f"accepted: {status.reason}; {describe_plan(status)}", flush=True)
    if not args.follow:
        return EXIT_OK
    return _follow(cli, statuses, index + 1, status.jump_id, args.timeout)


def _follow(cli: CliNode, statuses: list[JumpStatus], start: int, jump_id: int,
            timeout: float) -> int:
    """Print the phase changes of jump ``jump_id`` from statuses[start:] until stance."""
    seen = start
    while True:
        if not cli.spin_until(lambda: len(statuses) > seen, timeout):
            return fail(f"no phase change of jump {jump_id} within {timeout:g} s "
                        "(is /clock running?)", EXIT_TIMEOUT)
        for status in statuses[seen:]:
            seen += 1
            if status.event != JumpStatus.EVENT_PHASE_CHANGE or status.jump_id != jump_id:
                continue
            name = PHASE_NAMES.get(status.phase, str(status.phase))
            print(f"phase {name} at {stamp_s(status.header.stamp):.3f} s", flush=True)
            if status.phase == BodyReference.PHASE_STANCE:
                return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
