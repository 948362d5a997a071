"""Progress line of a running graph, for ``scripts/start.sh`` on a terminal.

  python -m wheelleg_bringup.run_progress [--duration S] [--ros-args -r __ns:=/robot1]

Subscribes to the controller's ``wbc/status`` (100 Hz of sim time; best effort, depth 1,
so that the controller's reliable writer never waits for it) and, every 0.2 s of wall
time, takes the newest message the middleware holds (no executor: nothing runs in Python
per message) and redraws one line on stdout: sim time / duration, the real-time factor achieved over
the last 2 s of wall time, the planner phase the controller tracks
(``reference.phase``), the estimated forward speed. Writes only to a terminal (nothing
when stdout is not one), nothing before the first status (the nodes' start-up lines
stay clean), and erases the line for good before the run's end (``END_MARGIN`` and 1.5
redraw periods ahead: the simulator then logs its summary on the same terminal) or when it ends (SIGINT, SIGTERM,
the end of its parent: :func:`wheelleg_ros.node_runner.watch_parent`).
"""

from __future__ import annotations

import argparse
import signal
import sys
import time

from wheelleg_ros.node_runner import parent_gone, watch_parent
from wheelleg_common.progress import Progress, RealTimeFactor, run_line

REDRAW_PERIOD = 0.2  # between redraws [s wall]
RTF_WINDOW = 2.0  # the achieved real-time factor is taken over this [s wall]
END_MARGIN = 0.1  # the line is erased this long before the run's end [s sim], more the
# sim time of 1.5 redraw periods at the achieved RTF (the end must not fall between redraws)


def take_newest(sub):
    """The newest message waiting in the subscription ``sub`` (rclpy's own take, as its
    executors do), or None."""
    newest = None
    with sub.handle:
        while (taken := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
            newest = taken[0]
    return newest


def main(argv: list[str] | None = None) -> int:
    """Entry point; 0 when stopped, 2 on bad options."""
    from rclpy.utilities import remove_ros_args

    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="python -m wheelleg_bringup.run_progress",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=0.0,
                        help="the run's sim time [s] (0: no end, e.g. an idle graph)")
    args = parser.parse_args(remove_ros_args(["prog", *argv])[1:])
    progress = Progress("[start]", stream=sys.stdout, min_interval=REDRAW_PERIOD)
    if not progress.tty:
        return 0  # a log file or a pipe: no progress line
    stop = []
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, lambda *_: stop.append(True))
    watch_parent()
    if parent_gone():
        return 0

    import rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions
    from wheelleg_msgs.msg import WbcStatus

    rclpy.init(args=["prog", *argv], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("run_progress")
    rtf = RealTimeFactor(RTF_WINDOW)
    latest: dict[str, float | int] = {}
    qos = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.BEST_EFFORT)
    # Never spun: the callback is not called; messages are taken by take_newest.
    sub = node.create_subscription(WbcStatus, "wbc/status", lambda _msg: None, qos)
    try:
        while not stop and rclpy.ok():
            time.sleep(REDRAW_PERIOD)
            msg = take_newest(sub)
            if msg is not None:
                sim = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                if sim > 0.0:  # a safe-command status stamped 0 answers no state
                    latest.update(sim=sim, phase=msg.reference.phase, speed=msg.forward_speed)
                    rtf.add(time.monotonic(), sim)
            sim = latest.get("sim")
            if sim is None:
                continue
            ahead = 1.5 * REDRAW_PERIOD * (rtf.value or 1.0) + END_MARGIN  # [s sim]
            if args.duration > 0 and sim + ahead >= args.duration:
                break  # the run ends before the next redraw: the simulator's closing lines
            progress.update(text=run_line(sim, args.duration, rtf.value,
                                          latest.get("phase"), latest.get("speed")))
    except KeyboardInterrupt:
        pass
    finally:
        progress.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
