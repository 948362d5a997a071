"""Simulator node: steps the PyBullet world and puts it on DDS.

Publishes ``/clock``, ``joint_states``, ``imu/data``, ``ground_truth/odom``,
``robot_description`` and ``/world_description`` (transient local) and ``diagnostics``;
takes torques on ``joint_commands`` (sensor_msgs/JointState, effort by joint name).

Lockstep (default): the node publishes the state of step k stamped with sim time t_k
and steps only when the command stamped t_k arrives, at most ``peer_lag`` ahead of the
sim time its lockstep peers (planner, scenario player) report on ``lockstep_progress``,
and paced at ``real_time_factor`` (0 = as fast as possible); a commander or peer that
hangs is waited for up to ``lockstep_timeout``; a robot without a commander gets the
held, then the safe command at real time. Free-running (``lockstep: false``): one step per wall tick
(control_rate x real_time_factor) with the newest valid command, never faster to catch
up. Both: sim time starts once every robot has sent a valid command (the start state
is republished every ``start_state_period`` until then). When to step:
:mod:`wheelleg_sim.scheduler`; which commands are taken and which command each period
gets (held, safe, clamped, refused, one commander per robot, the publishers looked up
every ``graph_check_period``): :mod:`wheelleg_sim.command_intake`; what diagnostics
say (deadline accounting, 1 Hz wall, a ``deadline summary:`` and a ``command
summary:`` line at exit): :mod:`wheelleg_sim.robot_report`. Commands are taken by the
main loop itself with each message's publisher GID (:mod:`wheelleg_ros.gid_inbox`).

Per period the node publishes joint_states and imu/data first (the controller's
inputs), then ground_truth/odom, ``/clock`` (only when sim time crosses a multiple of
1 / ``clock_rate``, and for every start state) and, once a wall second, diagnostics.

Several robots (``robot_namespaces: [robot1, robot2, ...]``): one world, one ``/clock``;
each robot has the topics above under its namespace (:mod:`wheelleg_sim.ros.robot_io`),
its own commander, command gate, deadline accounting and ``diagnostics``, and its frames
prefixed (``robot1/odom``); ``/tf_static`` gives ``world -> robotN/odom`` at each start.

Parameters: ``config/sim.yaml`` via ``--ros-args --params-file``.
"""

from __future__ import annotations

import signal
import sys
import time
from pathlib import Path

import rclpy
from builtin_interfaces.msg import Time as TimeMsg
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from wheelleg_common.levels import WARN
from wheelleg_description.files import urdf_path
from wheelleg_description.robot_model import RobotModel
from wheelleg_ros.domain_probe import other_clock_publishers
from wheelleg_ros.gid_inbox import InboxWaiter
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.parameters import declare_config
from wheelleg_ros.qos import TF_STATIC, reliable, transient_local
from wheelleg_sim.clock_watch import ClockWatch
from wheelleg_sim.input_pacer import InputPacer
from wheelleg_sim.lockstep_peers import PeerBarrier
from wheelleg_sim.robot_report import SimStatus
from wheelleg_sim.ros.robot_io import RobotIO
from wheelleg_sim.scheduler import Step, make_scheduler
from wheelleg_sim.sim_config import SimNodeConfig, world_description
from wheelleg_sim.world import SimWorld

#: The world's description (latched JSON, one world per domain): what a bag needs to
#: draw the run besides the robot (scripts/bag video): the boxes and the lanes.
WORLD_TOPIC = "/world_description"


class SimulatorNode(Node):
    """Thin ROS glue around :class:`wheelleg_sim.world.SimWorld`: one world, one
    ``/clock``, one :class:`wheelleg_sim.ros.robot_io.RobotIO` per robot, stepped as
    :class:`wheelleg_sim.scheduler.Scheduler` says."""

    def __init__(self, **node_options: object) -> None:
        super().__init__("simulator", **node_options)  # options: a container's cli_args
        self.config = declare_config(self, SimNodeConfig, "simulator parameters")
        c = self.config
        urdf = Path(c.urdf).expanduser().resolve() if c.urdf else urdf_path()
        if not urdf.is_file():
            raise ValueError(f"simulator parameters: parameter 'urdf' = {c.urdf!r}: no such file")
        namespaces = c.robot_namespaces
        world = c.world_config(RobotModel.from_file(urdf))
        self.world = SimWorld(world, str(urdf), gui=c.gui, robots=len(namespaces))
        urdf_text = urdf.read_text()
        several = len(namespaces) > 1
        self.peers = PeerBarrier(c.peer_lag_ns)
        self.robots = [
            RobotIO(self, c, robot, ns, f"{ns}/" if several else "", urdf_text,
                    self.sim_status, self.peers, i)
            for i, (robot, ns) in enumerate(zip(self.world.robots, namespaces))
        ]
        self.scheduler = make_scheduler(c, [io.commands for io in self.robots], self.peers)
        self.pacer = InputPacer(c.graph_check_period)
        self.clocks = ClockWatch()  # other nodes publishing /clock (another simulator)
        self.pub_clock = self.create_publisher(Clock, "/clock", reliable(c.publisher_depth))
        self._clock_msg = Clock()
        self.waiter = InboxWaiter([r.inbox for r in self.robots]
                                  + [r.progress_inbox for r in self.robots], self.context)
        self.pub_world = self.create_publisher(String, WORLD_TOPIC, transient_local(1))
        self.pub_world.publish(String(data=world_description(world, namespaces)))
        if several:
            self._publish_lanes()
        self.stop_requested = False
        self.spin_executor = None  # the node's executor, set by main (parameter services)
        self.composed = False  # other nodes share the executor (compose)
        robots = (f", {len(namespaces)} robots ({', '.join(r.label for r in self.robots)}), "
                  f"{world.robot_spacing:g} m apart" if several else "")
        self.get_logger().info(
            f"world ready: {urdf.name}{robots}, physics {world.physics_rate:g} Hz, "
            f"control {c.control_rate:g} Hz, {c.mode}, /clock {c.clock_text}")

    def _publish_lanes(self) -> None:
        """Several robots: ``/tf_static`` world -> <ns>/odom at each robot's start, so
        that one view places them all (each robot's odometry starts at its own origin)."""
        try:
            from geometry_msgs.msg import TransformStamped
            from tf2_msgs.msg import TFMessage
        except ImportError as exc:
            self.get_logger().warning(f"no tf2_msgs ({exc}): world -> odom not published")
            return
        c = self.config
        transforms = []
        for io in self.robots:
            t = TransformStamped()
            t.header.frame_id = c.world_frame
            t.child_frame_id = f"{io.namespace}/{c.odom_frame}"
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = (
                io.robot.origin.tolist())
            t.transform.rotation.w = 1.0
            transforms.append(t)
        self.pub_lanes = self.create_publisher(TFMessage, "/tf_static", TF_STATIC)
        self.pub_lanes.publish(TFMessage(transforms=transforms))

    def destroy_node(self) -> None:
        self.waiter.close()
        for io in self.robots:
            io.close()  # the raw subscriptions go before their node
        super().destroy_node()

    # -- state ----------------------------------------------------------------------

    def sim_status(self) -> SimStatus:
        """The simulator's status now, for each robot's diagnostics."""
        return SimStatus.of(self.scheduler, self.get_name(), self.clocks)

    def _running(self) -> bool:
        return rclpy.ok() and not self.scheduler.done and not self.stop_requested

    def compose(self, executor) -> None:
        """Share ``executor`` with the other nodes of this process (a container): the
        main loop's waits spin it, so that their callbacks run between the steps, in
        this thread. Each robot's joint_commands and lockstep_progress get a doorbell
        (a raw subscription whose callback does nothing) that ends a wait when one comes
        from outside; the messages are still taken with their publisher (the inboxes)."""
        self.spin_executor, self.composed = executor, True
        for io in self.robots:
            for msg_type, topic, qos in io.doorbells():
                self.create_subscription(msg_type, topic, lambda _raw: None, qos, raw=True)

    # -- input ----------------------------------------------------------------------

    def wait_inputs(self, until: float) -> None:
        """Wait for joint_commands until the monotonic time ``until`` (at most
        MAX_WAIT, the chores of :class:`InputPacer` first) and handle what came; returns
        at once after a command was handled."""
        now = time.monotonic()
        chores = self.pacer.chores(now, self.scheduler.robots, self.spin_executor is not None)
        for i in chores.graph:
            self.robots[i].check_graph()
        if chores.clocks:
            self.check_clock_publishers()
        if chores.service and not self.composed:
            self.spin_executor.spin_once(timeout_sec=0.0)
        timeout = self.pacer.timeout(now, until, self.scheduler.robots)
        if self.take_commands() == 0 and timeout > 0:
            if self.composed:  # one callback of this process's nodes, or a doorbell
                self.spin_executor.spin_once(timeout_sec=timeout)
                self.take_commands()
            elif self.waiter.wait(timeout):
                self.take_commands()
        self.publish_diagnostics()

    def check_clock_publishers(self) -> None:
        """Another node publishing /clock (a second simulator on the domain): an ERROR
        naming it, on each robot's diagnostics while it lasts."""
        try:
            others = tuple(other_clock_publishers(self))
        except Exception:  # the context is going down
            return
        text = self.clocks.news(others)
        if text:
            self.get_logger().error(text)
            for io in self.robots:
                io.problem(text)
                io.publish_diagnostics(force=True)
        self.clocks.others = others

    def take_commands(self) -> int:
        """Handle every waiting joint_commands and lockstep_progress message of every
        robot; how many."""
        now_ns = self.scheduler.now_ns
        return sum(io.take_commands(now_ns) + io.take_progress() for io in self.robots)

    # -- stepping -------------------------------------------------------------------

    def step(self) -> None:
        """Apply each robot's command for one control period, step, publish the states."""
        sched = self.scheduler
        sched.step_begins(time.monotonic())
        now_ns = sched.now_ns
        commands = [io.period_command(now_ns) for io in self.robots]
        wall = time.monotonic()
        for io, command in zip(self.robots, commands):
            io.apply(command, now_ns, wall)
        self.world.step(self.config.steps_per_command)
        sched.step_ends()
        self.publish_state()
        sched.state_out(time.monotonic())

    def publish_state(self, robots: list[RobotIO] | None = None) -> None:
        """Publish the sensor messages and ground truth of the current state (of
        ``robots``, default all), /clock (when due) and diagnostics (once a wall second)."""
        now = self.scheduler.now_ns
        stamp = TimeMsg(sec=now // 1_000_000_000, nanosec=now % 1_000_000_000)
        for io in self.robots if robots is None else robots:
            io.publish_state(stamp)
        if self.scheduler.clock_due:
            self._clock_msg.clock = stamp
            self.pub_clock.publish(self._clock_msg)
        self.publish_diagnostics()

    def publish_diagnostics(self, force: bool = False, final: bool = False) -> None:
        for io in self.robots:
            io.publish_diagnostics(force, final)

    # -- the main loop --------------------------------------------------------------

    def run(self) -> None:
        """Publish the start state, then do what the scheduler says until done: wait
        for commands (republishing the start state to the robots it names) or step."""
        sched = self.scheduler
        self.publish_state()
        sched.begin(time.monotonic())
        while self._running():
            action = sched.next(time.monotonic())
            for notice in action.notices:
                io = self.robots[notice.robot]
                if notice.remember:
                    io.problem(notice.text, notice.text)
                else:
                    io.log(WARN, notice.text)
                    io.publish_diagnostics(force=True)
            if isinstance(action, Step):
                self.step()
                continue
            if action.republish or action.clock:
                # the start state again, until a controller answers (a robot that has
                # answered gets no second copy: its answer would be a stale one); /clock
                # alone while sim time waits for its lockstep peers
                self.publish_state([self.robots[i] for i in action.republish])
            self.wait_inputs(action.until)

    def finish(self) -> None:
        """At exit: each robot's summary lines and last diagnostics."""
        if self.scheduler.done:
            self.get_logger().info(f"reached duration {self.config.duration:g} s: exiting")
        for io in self.robots:
            io.finish()

    def install_signal_handlers(self) -> None:
        """SIGINT/SIGTERM end the main loop (so that the totals still go out); a second
        signal interrupts at once."""

        def handler(signum, _frame) -> None:
            if self.stop_requested:
                raise KeyboardInterrupt
            self.stop_requested = True

        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, handler)


def main(args: list[str] | None = None) -> int:
    """Entry point: ``sim_node --ros-args --params-file config/sim.yaml``."""

    def run(node: SimulatorNode, executor: EventsExecutor) -> None:
        node.install_signal_handlers()
        node.spin_executor = executor  # parameter services, spun from the main loop
        try:
            node.run()
        finally:
            node.finish()

    return run_node(SimulatorNode, "simulator", __doc__, args, run=run)


if __name__ == "__main__":
    sys.exit(main())
