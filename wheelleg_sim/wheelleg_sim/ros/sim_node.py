"""Simulator node: steps the PyBullet world and puts it on DDS.

Publishes ``/clock``, ``joint_states``, ``imu/data``, ``ground_truth/odom``,
``robot_description`` and ``/world_description`` (transient local) and ``diagnostics``; takes torques on
``joint_commands`` (sensor_msgs/JointState, effort by joint name).

Lockstep (default): the node publishes the state of step k stamped with sim time t_k
and steps only when the command stamped t_k arrives. Sim time starts once the first
command arrives (the start state is republished every ``start_state_period`` until
then). The wait rests on the answer's arrival: while the commander is in the ROS graph
(or was heard since the last graph check) it lasts up to ``lockstep_timeout`` (a bound
for a hung commander, WARN on diagnostics after 1 s); after that time-out, and while no
commander is in the graph, the node steps at real time with the held, then the safe
command (see :mod:`wheelleg_sim.command_gate`), until the commander answers again.

Free-running (``lockstep: false``): sim time also starts with the first valid command;
then at each wall tick (control_rate x real_time_factor) the node takes the newest
valid command, steps one control period and publishes the new state. A command is held
for ``gate.hold_time`` (sim time after the stamp of the state it answers), then the safe
command applies. The node never steps faster to catch up: a tick missed by more than a
period counts as an overrun and the schedule is re-anchored.

Commands (both modes), taken by the main loop itself with each message's publisher GID
(:mod:`wheelleg_ros.gid_inbox`): no message content raises. A command is refused,
counted per kind on ``diagnostics`` and logged (one line per kind and second) when its
stamp is not a valid time or answers no published state (negative, nanosec >= 1e9, in
the future, not a multiple of the period), when sizes or names are wrong, or an effort
is NaN/inf; a late answer to a state already stepped is counted as stale. A refused
answer to the current state still ends the lockstep wait, with the held or safe command.
One commander (:mod:`wheelleg_sim.commander`): the publisher of the first valid command
claims ``joint_commands``; other publishers' commands are refused (``foreign``); the
publishers are looked up in the graph every ``graph_check_period``, and more than one is
an ERROR naming their nodes and GIDs. Efforts beyond the URDF limits are clamped,
counted per joint and reported (WARN). Held commands are a WARN, the safe command an
ERROR, each with the sim time it began.

Deadline accounting (both modes): every period is FRESH (the command answers the newest
published state), LATE (an older valid command, held) or SAFE; totals and a sliding
window of ``deadline.window`` s (wall) are published on ``diagnostics`` (1 Hz wall),
WARN/ERROR by ``deadline.warn_ratio`` / ``deadline.error_ratio``, logged when not OK,
and summarised in one ``deadline summary:`` line at exit (and a ``command summary:``).

Per period the node publishes joint_states and imu/data first (the controller's
inputs), then ground_truth/odom, ``/clock`` (only when sim time crosses a multiple of
1 / ``clock_rate``, and for every start state) and, once a wall second, diagnostics.

Several robots (``robot_namespaces: [robot1, robot2, ...]``): one world, one ``/clock``;
each robot has the topics above under its namespace (:mod:`wheelleg_sim.ros.robot_io`), its
own commander, command gate, deadline accounting and ``diagnostics``, and its frames
prefixed (``robot1/odom``); ``/tf_static`` gives ``world -> robotN/odom`` at each start.
Sim time starts once every robot has sent a valid command; lockstep steps the world when
every robot has answered (a robot whose commander is gone or hung gets the held, then the
safe command, and does not hold the others back beyond ``lockstep_timeout``).

Parameters: ``config/sim.yaml`` via ``--ros-args --params-file``.
"""

from __future__ import annotations

import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rclpy
from builtin_interfaces.msg import Time as TimeMsg
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from wheelleg_ros.node_runner import run_node
from wheelleg_common.params import flat_values, unchecked
from wheelleg_common.settings import EnvelopeSettings, shared_field
from wheelleg_description.robot_model import RobotModel
from wheelleg_ros.parameters import declare_config
from wheelleg_sim.command_gate import CommandSource, Deadline, DeadlineConfig, GateConfig
from wheelleg_ros.gid_inbox import InboxWaiter
from wheelleg_description.files import urdf_path
from wheelleg_ros.domain_probe import other_clock_publishers
from wheelleg_sim.ros.robot_io import LATCHED, STALL_REPORT, RobotIO
from wheelleg_sim.world import SHARED_FIELDS, SimConfig, SimWorld

#: ``gate.*``: the command gate's own keys (its safe damping is the shared setting's).
GateParameters = unchecked(GateConfig, "GateParameters", exclude=("safe_damping",))
#: ``world.*``: the world's own keys (gravity and the ground friction are the shared
#: settings').
WorldParameters = unchecked(SimConfig, "WorldParameters", exclude=SHARED_FIELDS)

@dataclass(frozen=True)
class SimNodeConfig:
    """Parameters of the simulator node (``config/sim.yaml``).

    control_rate: command/state exchange rate [Hz]; physics_rate must be a multiple.
    lockstep: True = step only when the answer to the last state arrives.
    lockstep_timeout: lockstep, wall time to wait for that answer while the commander is
        in the graph before stepping without it [s] (with no commander: one period).
    start_state_period: wall time between republications of the start state until the
        first command comes [s].
    graph_check_period: wall time between looks at the publishers of joint_commands [s].
    attribute_commands: take each command with its publisher's GID (one commander).
    real_time_factor: sim seconds per wall second: free-running, and lockstep without a
        commander.
    publisher_depth: history of the state, /clock and diagnostics publishers [messages].
    clock_rate: /clock publish rate [Hz of sim time]; 0 or >= control_rate = every period.
    duration: sim time after which the node exits [s]; 0 = run until stopped.
    gui: open the PyBullet GUI (needs a display).
    urdf: the robot's URDF file ("" = wheelleg_sim's urdf/wheelleg.urdf); its text goes
        out on robot_description, from which the planner and the controller work.
    robot_namespaces: one robot per entry, side by side in one world: "" = one robot
        with the node's own topic names; "robot1", "robot2", ... = robots whose topics
        are <name>/joint_states etc. and whose frames are <name>/odom etc.
    odom_frame, base_frame, imu_frame: frame ids (REP-105 odom -> base_link).
    world_frame: several robots: the frame of /tf_static world -> <name>/odom.
    gravity, ground_friction, safe_damping, envelope: the shared settings
        (config/robot.yaml): the world's, the safe command's damping, and the motion
        envelope (its stand height is the start pose's, see SimConfig.with_start_pose).
    gate: command hold time, see GateConfig.
    deadline: window and thresholds of the deadline accounting, see DeadlineConfig.
    world: the PyBullet world, see SimConfig.
    """

    control_rate: float
    lockstep: bool
    lockstep_timeout: float
    start_state_period: float
    graph_check_period: float
    attribute_commands: bool
    real_time_factor: float
    publisher_depth: int
    clock_rate: float
    duration: float
    gui: bool
    urdf: str
    robot_namespaces: tuple[str, ...]
    odom_frame: str
    base_frame: str
    imu_frame: str
    world_frame: str
    gravity: float = shared_field("gravity")
    ground_friction: float = shared_field("ground_friction")
    safe_damping: float = shared_field("safe_damping")
    envelope: EnvelopeSettings
    gate: GateParameters  # type: ignore[valid-type]
    deadline: DeadlineConfig
    world: WorldParameters  # type: ignore[valid-type]

    def __post_init__(self) -> None:
        if not self.control_rate > 0:
            raise ValueError(f"control_rate must be > 0 Hz, got {self.control_rate}")
        ratio = self.world.physics_rate / self.control_rate
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"physics_rate {self.world.physics_rate} Hz must be a whole multiple of "
                f"control_rate {self.control_rate} Hz"
            )
        for name in ("lockstep_timeout", "start_state_period", "graph_check_period"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 s, got {getattr(self, name)}")
        if not self.publisher_depth >= 1:
            raise ValueError(f"publisher_depth must be >= 1, got {self.publisher_depth}")
        if not self.real_time_factor > 0:
            raise ValueError(f"real_time_factor must be > 0, got {self.real_time_factor}")
        if not self.clock_rate >= 0:
            raise ValueError(f"clock_rate must be >= 0 Hz, got {self.clock_rate}")
        if not self.duration >= 0:
            raise ValueError(f"duration must be >= 0 s, got {self.duration}")
        check_robot_namespaces(self.robot_namespaces)

    @property
    def gate_config(self) -> GateConfig:
        """The command gate's config: its hold time and the shared safe damping."""
        return GateConfig(hold_time=self.gate.hold_time, safe_damping=self.safe_damping)

    def world_config(self, model: RobotModel) -> SimConfig:
        """The world's config, its start pose derived for ``model`` where the file gives
        0 (at the envelope's stand height)."""
        params = {**flat_values(self.world, "world."), "gravity": self.gravity,
                  "ground_friction": self.ground_friction}
        envelope = model.envelope(self.envelope, self.gravity)
        return SimConfig.from_params(params, "simulator parameters").with_start_pose(
            model, envelope.stand_height)

    @property
    def steps_per_command(self) -> int:
        """Physics steps per control period."""
        return round(self.world.physics_rate / self.control_rate)


#: The world's description (latched JSON, one world per domain): what a bag needs to
#: draw the run besides the robot (scripts/bag video): the boxes and the lanes.
WORLD_TOPIC = "/world_description"


def world_description(world: SimConfig, namespaces: tuple[str, ...]) -> str:
    """JSON of the world: gravity [m/s^2], ground_friction [-], the boxes (obstacle_x, near
    edge ahead of each robot's start, _depth, _width, _height [m], one copy per robot, in
    each robot's start frame), the robots (namespaces; robot k starts robot_spacing [m] x k
    to the left of the first: their frames' origins)."""
    import json

    return json.dumps({
        "frame": "each robot's start frame (x forward, y left, z up; origin on the ground "
                 "below the torso CoM at the start)",
        "gravity": world.gravity, "ground_friction": world.ground_friction,
        "obstacle_x": list(world.obstacle_x), "obstacle_depth": list(world.obstacle_depth),
        "obstacle_width": list(world.obstacle_width),
        "obstacle_height": list(world.obstacle_height),
        "robots": list(namespaces), "robot_spacing": world.robot_spacing,
    })


def check_robot_namespaces(names: tuple[str, ...]) -> None:
    """ValueError unless ``names`` is [""] (one robot) or distinct ROS names without
    slashes (robot1, robot2, ...)."""
    if tuple(names) == ("",):
        return
    if not names:
        raise ValueError('robot_namespaces must not be empty ([""] = one robot)')
    for name in names:
        if not name or not (name[0].isalpha() or name[0] == "_") or not all(
                ch.isalnum() or ch == "_" for ch in name):
            raise ValueError(f"robot_namespaces: {name!r} is not a ROS name without slashes "
                             "(letters, digits, _; not starting with a digit), e.g. robot1")
    if len(set(names)) != len(names):
        raise ValueError(f"robot_namespaces must be distinct, got {list(names)}")


class SimulatorNode(Node):
    """Thin ROS glue around :class:`wheelleg_sim.world.SimWorld`: one world, one
    ``/clock``, one :class:`wheelleg_sim.ros.robot_io.RobotIO` per robot."""

    def __init__(self) -> None:
        super().__init__("simulator")
        self.config = declare_config(self, SimNodeConfig, "simulator parameters")
        c = self.config
        urdf = Path(c.urdf).expanduser().resolve() if c.urdf else urdf_path()
        if not urdf.is_file():
            raise ValueError(f"simulator parameters: parameter 'urdf' = {c.urdf!r}: no such file")
        namespaces = c.robot_namespaces
        world = c.world_config(RobotModel.from_file(urdf))
        self.world = SimWorld(world, str(urdf), gui=c.gui, robots=len(namespaces))
        self.period_ns = round(1e9 / c.control_rate)
        rate = c.clock_rate
        # 0 = /clock every period; else only when sim time crosses a multiple of this.
        self.clock_period_ns = round(1e9 / rate) if 0 < rate < c.control_rate else 0
        # Wall time of one control period at real_time_factor [s].
        self.wall_period = 1.0 / (c.control_rate * c.real_time_factor)
        self.step_index = 0  # control periods stepped so far
        self.started = False  # every robot sent a first valid command (sim time runs)
        self.waiting_since = time.monotonic()  # the current state went out [s, monotonic]
        urdf_text = urdf.read_text()
        several = len(namespaces) > 1
        self.robots = [
            RobotIO(self, robot, ns, f"{ns}/" if several else "", urdf_text)
            for robot, ns in zip(self.world.robots, namespaces)
        ]
        out = QoSProfile(depth=c.publisher_depth, reliability=ReliabilityPolicy.RELIABLE)
        self.pub_clock = self.create_publisher(Clock, "/clock", out)
        self._clock_msg = Clock()
        self.waiter = InboxWaiter([r.inbox for r in self.robots], self.context)
        self.pub_world = self.create_publisher(String, WORLD_TOPIC, LATCHED)
        self.pub_world.publish(String(data=world_description(world, namespaces)))
        if several:
            self._publish_lanes()
        self.stop_requested = False
        self._next_service = -np.inf
        self._next_clock_check = -np.inf
        self.other_clocks: list[str] = []  # other nodes publishing /clock (another simulator)
        self._step_wall = -np.inf  # when the last step began [s, monotonic]
        self.spin_executor = None  # the node's executor, set by main (parameter services)
        robots = (f", {len(namespaces)} robots ({', '.join(r.label for r in self.robots)}), "
                  f"{world.robot_spacing:g} m apart" if several else "")
        self.get_logger().info(
            f"world ready: {urdf.name}{robots}, physics {world.physics_rate:g} Hz, "
            f"control {c.control_rate:g} Hz, "
            f"{'lockstep' if c.lockstep else 'free-running'}, /clock "
            + (f"{1e9 / self.clock_period_ns:g} Hz" if self.clock_period_ns
               else "every period")
        )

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
        self.pub_lanes = self.create_publisher(TFMessage, "/tf_static", LATCHED)
        self.pub_lanes.publish(TFMessage(transforms=transforms))

    def destroy_node(self) -> None:
        self.waiter.close()
        for io in self.robots:
            io.close()  # the raw subscriptions go before their node
        super().destroy_node()

    # -- time -----------------------------------------------------------------------

    @property
    def now_ns(self) -> int:
        """Sim time of the current state [ns] (exact, no float drift)."""
        return self.step_index * self.period_ns

    @property
    def done(self) -> bool:
        """True once sim time has reached ``duration``."""
        return self.config.duration > 0 and self.now_ns >= round(self.config.duration * 1e9)

    def _running(self) -> bool:
        return rclpy.ok() and not self.done and not self.stop_requested

    def waiting_robots(self) -> list[str]:
        """The robots that have sent no valid command yet (their labels)."""
        return [io.label or self.get_name() for io in self.robots if not io.started]

    # -- input ----------------------------------------------------------------------

    def wait_inputs(self, until: float) -> None:
        """Wait for joint_commands until the monotonic time ``until`` (at most 0.1 s, so
        that signals, the graph checks, diagnostics and the parameter services get their
        turn) and handle what came; returns at once after a command was handled."""
        now = time.monotonic()
        for io in self.robots:
            if now >= io.next_graph_check:
                io.check_graph()
        if now >= self._next_clock_check:
            self._next_clock_check = now + self.config.graph_check_period
            self.check_clock_publishers()
        if now >= self._next_service and self.spin_executor is not None:
            self._next_service = now + 0.1
            self.spin_executor.spin_once(timeout_sec=0.0)
        next_check = min(io.next_graph_check for io in self.robots)
        timeout = min(until - now, 0.1, next_check - now)
        if self.take_commands() == 0 and timeout > 0 and self.waiter.wait(timeout):
            self.take_commands()
        self.publish_diagnostics()

    def check_clock_publishers(self) -> None:
        """Another node publishing /clock (a second simulator on the domain) drives every
        use_sim_time node with two timelines: an ERROR naming it, on each robot's
        diagnostics while it lasts (start.sh refuses such a domain before it starts)."""
        try:
            others = other_clock_publishers(self)
        except Exception:  # the context is going down
            return
        if others and others != self.other_clocks:
            text = (f"/clock is also published by {', '.join(others)}: two simulators on one "
                    "domain drive every use_sim_time node with two timelines; stop one, or "
                    "run several robots in one simulator (start.sh --robots N)")
            self.get_logger().error(text)
            for io in self.robots:
                io.problem(text)
                io.publish_diagnostics(force=True)
        self.other_clocks = others

    def take_commands(self) -> int:
        """Handle every waiting joint_commands message of every robot; how many."""
        return sum(io.take_commands() for io in self.robots)

    def check_graph(self) -> None:
        """Look at the publishers of every robot's joint_commands now."""
        for io in self.robots:
            io.check_graph()

    # -- stepping -------------------------------------------------------------------

    def advance(self, commands: list[tuple[np.ndarray, Deadline, int | None, CommandSource]]
                ) -> None:
        """Apply each robot's command for one control period, step, publish the states."""
        wall = time.monotonic()
        for io, command in zip(self.robots, commands):
            io.apply(*command, wall)
        self.world.step(self.config.steps_per_command)
        self.step_index += 1
        self.publish_state()

    def _clock_due(self) -> bool:
        """/clock for this state: every start state; else when sim time crosses a
        multiple of 1 / clock_rate (or every period when clock_rate is 0)."""
        cp = self.clock_period_ns
        if cp == 0 or self.step_index == 0:
            return True
        now = self.now_ns
        return now // cp != (now - self.period_ns) // cp

    def publish_state(self, robots: list[RobotIO] | None = None) -> None:
        """Publish the sensor messages and ground truth of the current state (of
        ``robots``, default all), /clock (when due) and diagnostics (once a wall second)."""
        now = self.now_ns
        stamp = TimeMsg(sec=now // 1_000_000_000, nanosec=now % 1_000_000_000)
        for io in self.robots if robots is None else robots:
            io.publish_state(stamp)
        if self._clock_due():
            self._clock_msg.clock = stamp
            self.pub_clock.publish(self._clock_msg)
        self.publish_diagnostics()

    def publish_diagnostics(self, force: bool = False, final: bool = False) -> None:
        for io in self.robots:
            io.publish_diagnostics(force, final)

    def finish(self) -> None:
        """At exit: each robot's summary lines and last diagnostics."""
        if self.done:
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

    # -- main loops -----------------------------------------------------------------

    def _wait_for_start(self) -> None:
        """Until every robot has sent a valid command (or the node stops): republish the
        start state, every start_state_period, to the robots that have not."""
        republish = self.config.start_state_period
        published = time.monotonic()
        while self._running():
            if all(io.started for io in self.robots):
                self.started = True
                return
            now = time.monotonic()
            if now - published >= republish:
                # the start state again, until a controller answers (a robot that has
                # answered gets no second copy: its answer would be a stale one)
                self.publish_state([io for io in self.robots if not io.started])
                published = now
            self.wait_inputs(published + republish)

    def _step_lockstep(self) -> None:
        """Lockstep: step with every robot's answer (or held / safe command), then wait
        for the answers to the new state."""
        self._step_wall = time.monotonic()
        for io in self.robots:
            if io.answered and self.step_index > 0:  # the start state's wait: start-up
                io.answer_wait_max = max(io.answer_wait_max,
                                         self._step_wall - self.waiting_since)
        self.advance([io.lockstep_command() for io in self.robots])
        self.waiting_since = time.monotonic()

    def _due(self, io: RobotIO, now: float) -> float:
        """Lockstep: when the unanswered robot ``io`` lets the world step without its
        answer [s, monotonic]: after lockstep_timeout while its commander is in the
        graph, else (no commander, or it missed the time-out) at real time."""
        if io.commander_alive(now) and not io.silent:
            return self.waiting_since + self.config.lockstep_timeout
        return max(self._step_wall + self.wall_period, self.waiting_since)

    def run_lockstep(self) -> None:
        """Publish state k, wait for every robot's answer, step; until done.

        The wait rests on the answers' arrival, not on a wall-time guess: while a
        robot's commander is in the graph the world waits for it up to
        ``lockstep_timeout`` (a generous bound for a hung commander; WARN on diagnostics
        after STALL_REPORT s). A commander that missed it is silent: from then on, and
        while it is not in the graph, that robot gets the held, then the safe command
        and does not hold the world back (which then steps at real time,
        real_time_factor, if no robot answers), until its commander is heard again."""
        c = self.config
        self.publish_state()
        self.waiting_since = time.monotonic()
        self._wait_for_start()
        while self._running():
            now = time.monotonic()
            pending = [io for io in self.robots if not io.answered]
            if not pending:
                self._step_lockstep()
                continue
            due = max(self._due(io, now) for io in pending)
            if now >= due:
                for io in pending:
                    if io.commander_alive(now) and not io.silent:
                        io.silent = True
                        text = (f"no joint command for {c.lockstep_timeout:g} s at t = "
                                f"{self.now_ns * 1e-9:.3f} s from the commander "
                                f"{io.commander.commander_label} (in the graph): stepping "
                                "with the held or safe command at real time until it answers")
                        io.problem(text, text)
                self._step_lockstep()
                continue
            for io in pending:
                if (io.commander_alive(now) and not io.silent and not io.stall_logged
                        and now - self.waiting_since >= STALL_REPORT):
                    io.stall_logged = True
                    io.warning(
                        f"lockstep: waiting {now - self.waiting_since:.1f} s for the answer "
                        f"to t = {self.now_ns * 1e-9:.3f} s (the commander "
                        f"{io.commander.commander_label} is in the graph; time-out "
                        f"{c.lockstep_timeout:g} s)")
                    io.publish_diagnostics(force=True)
            self.wait_inputs(due)

    def run_free(self) -> None:
        """Step at control_rate x real_time_factor on the wall clock with each robot's
        newest command; until done. Sim time starts once every robot has commanded."""
        period = self.wall_period
        self.publish_state()
        self._wait_for_start()
        next_tick = time.monotonic()  # the first commands answer the start state: step
        while self._running():
            now = time.monotonic()
            if now < next_tick:
                self.wait_inputs(next_tick)
                continue
            if now - next_tick > period:  # the simulator itself is late: no catching up
                for io in self.robots:
                    io.monitor.overrun()
                next_tick = now
            self.advance([io.newest() for io in self.robots])
            next_tick += period


def main(args: list[str] | None = None) -> int:
    """Entry point: ``sim_node --ros-args --params-file config/sim.yaml``."""

    def run(node: SimulatorNode, executor: EventsExecutor) -> None:
        node.install_signal_handlers()
        node.spin_executor = executor  # parameter services, spun from the main loop
        try:
            if node.config.lockstep:
                node.run_lockstep()
            else:
                node.run_free()
        finally:
            node.finish()

    return run_node(SimulatorNode, "simulator", __doc__, args, run=run)


if __name__ == "__main__":
    sys.exit(main())
