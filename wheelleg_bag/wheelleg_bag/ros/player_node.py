"""Player node: republishes a bag's messages (raw CDR bytes) on their topics.

Normal mode: original timing (receive-time spacing / rate), all or some topics, loop,
optionally /clock from the bag's time (clock > 0 Hz; the recorded /clock topic is then
not replayed). Publishers offer the recorded QoS (reliable/best effort, transient local
or volatile as the recorded publishers did, keep-last qos_depth).

Re-simulate mode (resim): replays only the command topics (cmd_vel, jump_command, or
``topics``) into a live graph, each when the live /clock reaches the sim time at which
it was recorded, so that a recorded session runs again and can be compared.

A bag of several robots: ``namespace`` chooses the robot (its topics and the global
ones); without it such a bag is refused, naming its robots (see
:func:`wheelleg_bag.playback.select_for_robot`).

Parameters: ``config/player.yaml`` (see :class:`PlayerConfig`); ``--help``.
"""

from __future__ import annotations

import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.time import Time
from rosgraph_msgs.msg import Clock

from wheelleg_bag.playback import (CLOCK, PlayerConfig, ReplayTimer, ResimSchedule,
                                   bag_timeline, topics_to_play)
from wheelleg_bag.qos import offer_for_recorded
from wheelleg_bag.reader import Bag, BagError
from wheelleg_bag.ros.conversions import message_class, qos_profile
from wheelleg_common.params import ParameterError
from wheelleg_ros.parameters import declare_config
from wheelleg_ros.qos import reliable

ACK_TIMEOUT = 10.0  # [s] waiting for reliable subscribers to acknowledge at the end


HELP = """\
Usage: python -m wheelleg_bag.ros.player_node --ros-args --params-file config/player.yaml
           -p bag:=DIR [-p rate:=R] [-p topics:="T1 T2"] [-p loop:=true]
           [-p clock:=HZ] [-p resim:=true] [-p wait_for_subscribers:=N]
           [-p namespace:=robot2] [-r from:=to ...]
       (scripts/replay DIR [--ns robot2] [ROS args] passes config/player.yaml, the bag
       and the namespace for you)

Republishes a wheelleg bag (rosbag2 layout, MCAP) with its recorded timing, or, with
resim, sends its cmd_vel/jump_command messages into a live graph at their recorded sim
time. Parameters (config/player.yaml):
  bag                   bag folder or .mcap file
  rate                  speed factor (default 1)
  topics                space-separated topics to play ("" = all; resim: the commands)
  loop                  play again and again until stopped
  clock                 publish /clock from the bag's time at HZ (0 = off)
  qos_depth             keep-last depth of each publisher
  wait_for_subscribers  wait until each publisher has N subscribers before playing
  resim                 re-simulate the commands on the live /clock
  namespace             the robot of a bag of several (robot2: /robot2/* and /clock, /tf,
                        /tf_static; relative topics are its own); "" = the bag's only one
"""


class PlayerNode(Node):
    """Publishes recorded messages when :mod:`wheelleg_bag.playback`'s schedules say."""

    def __init__(self, **node_options: object) -> None:
        super().__init__("player", **node_options)  # options: a container's cli_args
        self.config = declare_config(self, PlayerConfig, "player parameters")
        self.bag = Bag(self.config.bag)
        try:
            topics = topics_to_play(self.bag.topics, self.config)
        except ValueError:  # none, or a bag of several robots and none chosen: named
            self.bag.close()
            raise
        self.publishers_by_topic: dict[str, Publisher] = {}
        for name in topics:
            info = self.bag.topics[name]
            choice = offer_for_recorded(info.offered_qos_profiles)
            self.publishers_by_topic[name] = self.create_publisher(
                message_class(info.type), name, qos_profile(choice, self.config.qos_depth)
            )
            self.get_logger().info(f"{name} [{info.type}] {choice.describe()}")
        self.clock_pub: Publisher | None = None

    def wait_for_subscribers(self, count: int, timeout: float) -> None:
        """Block until every publisher has ``count`` matched subscriptions."""
        deadline = time.monotonic() + timeout
        for name, pub in self.publishers_by_topic.items():
            while pub.get_subscription_count() < count:
                if time.monotonic() > deadline or not rclpy.ok():
                    raise TimeoutError(f"{name}: fewer than {count} subscribers after {timeout:g} s")
                time.sleep(0.01)

    def play(self, rate: float, loop: bool, clock_hz: float) -> int:
        """Replay with the recorded timing; returns the number of messages sent."""
        sent = 0
        while rclpy.ok():
            sent += self._play_once(rate, clock_hz)
            if not loop:
                break
        return sent

    def _play_once(self, rate: float, clock_hz: float) -> int:
        timer = ReplayTimer(time.monotonic(), rate, clock_hz)
        sent = 0
        for msg in self.bag.messages(self.publishers_by_topic):
            while rclpy.ok():
                step = timer.step(time.monotonic(), msg.log_time_ns)
                if step.clock_ns is not None:
                    self._publish_clock(step.clock_ns)
                if step.send:
                    break
                time.sleep(step.sleep)
            if not rclpy.ok():
                break
            self.publishers_by_topic[msg.topic].publish(msg.data)
            sent += 1
        return sent

    def _publish_clock(self, bag_time_ns: int) -> None:
        if self.clock_pub is None:
            self.clock_pub = self.create_publisher(Clock, CLOCK, reliable(10))
        self.clock_pub.publish(Clock(clock=Time(nanoseconds=bag_time_ns).to_msg()))

    def resimulate(self, executor: EventsExecutor) -> int:
        """Send each command when the live /clock reaches its recorded sim time."""
        schedule = ResimSchedule(bag_timeline(self.bag), (
            (m.log_time_ns, m) for m in self.bag.messages(self.publishers_by_topic)))
        live = [-1]  # the live /clock [ns]; -1 before the first
        self.create_subscription(
            Clock, CLOCK, lambda c: live.__setitem__(0, Time.from_msg(c.clock).nanoseconds),
            reliable(100),
        )
        self.get_logger().info(f"re-simulating {len(schedule)} commands on the live /clock")
        while rclpy.ok() and not schedule.done:
            executor.spin_once(timeout_sec=0.05)
            for sim_ns, msg in schedule.due(live[0]):
                self.publishers_by_topic[msg.topic].publish(msg.data)
                self.get_logger().info(
                    f"t = {sim_ns * 1e-9:.3f} s (live {live[0] * 1e-9:.3f} s): {msg.topic}"
                )
        return schedule.sent

    def wait_for_acks(self) -> None:
        """Give reliable subscribers the time to take everything that was sent."""
        for pub in self.publishers_by_topic.values():
            pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT))


def main(args: list[str] | None = None) -> int:
    """Entry point (see HELP)."""
    argv = sys.argv[1:] if args is None else args
    if "-h" in argv or "--help" in argv:
        print(HELP, end="")
        return 0
    from wheelleg_ros.node_runner import init_rclpy  # the project's file if none given
    try:
        init_rclpy("player", args)
    except ParameterError as exc:
        print(f"player: {exc}", file=sys.stderr)
        return 2
    try:
        node = PlayerNode()
    except (ParameterError, ValueError, BagError, OSError) as exc:
        print(f"player: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    config = node.config
    executor = EventsExecutor()
    executor.add_node(node)
    start = time.monotonic()
    status = 0
    try:
        if config.wait_for_subscribers:
            node.wait_for_subscribers(config.wait_for_subscribers, timeout=30.0)
        if config.resim:
            sent = node.resimulate(executor)
        else:
            sent = node.play(config.rate, config.loop, config.clock)
        node.wait_for_acks()
        node.get_logger().info(
            f"sent {sent} messages on {len(node.publishers_by_topic)} topics in "
            f"{time.monotonic() - start:.2f} s"
        )
    except TimeoutError as exc:
        node.get_logger().error(str(exc))
        status = 1
    except ValueError as exc:  # e.g. resim of a bag without /clock
        node.get_logger().error(str(exc))
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.bag.close()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == "__main__":
    sys.exit(main())
