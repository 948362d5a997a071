"""Planner node: jump commands and velocity commands in, the reference plan out.

Subscribes ``jump_command`` (wheelleg_msgs/JumpCommand), ``cmd_vel`` (geometry_msgs/Twist,
or TwistStamped with ``cmd_vel_stamped``) and ``robot_description`` (the URDF planned
for). Publishes ``body_plan`` (wheelleg_msgs/BodyPlan, transient local: the references as
piecewise cubics, whenever a command changes them), ``body_reference`` (the plan sampled
at ``reference_rate``, for people and plots), ``jump_status`` (every accepted or rejected
command, each phase change once the clock has passed it), ``diagnostics`` (status
``planner``: refused inputs, counts, the accepted limits in SI units, the cmd_vel
time-out) and, on sim time, ``lockstep_progress`` (the
/clock tick handled: a lockstep simulator runs at most ``peer_lag`` ahead of it). Commands take effect ``command_lead`` s after
the clock (the latest ``/clock`` with ``use_sim_time``), a jump stamped ahead at its
stamp; bad input is refused, never fatal. The rules: wheelleg_planner.session.

``cmd_vel`` must keep coming, as diff_drive_controller's: with none for
``cmd_vel_timeout`` s of the node's clock while the robot was commanded to move, the
planner stops it (ramped at its limits, after a jump in progress), logs a warning and
says so on ``diagnostics`` (WARN) until the next cmd_vel; a cmd_vel equal to the last
one applied only keeps it alive. Once robot_description is in, the velocity limits the
planner accepts are read-only parameters ``limits.*`` in SI units (wheelleg_planner.limits):
``ros2 param get /planner limits.max_forward_speed``.

Serves the action ``jump`` (wheelleg_msgs/action/Jump): a goal is a JumpCommand stamped 0
through the same path as ``jump_command``, at request time. A goal whose jump the planner
rejects is rejected (the goal response says not accepted; the reason is on jump_status
and in the log); an accepted one gets feedback at each phase change and every
``action_feedback_period`` and its result ``action_landing_window`` after touchdown,
measured from the controller's estimate: SUCCEEDED or ABORTED (jump_goals). Cancel
requests are refused. Parameters: ``config/planner.yaml``.
"""

from __future__ import annotations

import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterDescriptor
from geometry_msgs.msg import Twist, TwistStamped
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.clock import Clock as RclpyClock
from rclpy.clock_type import ClockType
from rclpy.node import Node
from rclpy.task import Future
from std_msgs.msg import Float64, String
from wheelleg_msgs.action import Jump
from wheelleg_msgs.msg import BodyPlan, BodyReference, JumpCommand, JumpStatus, WbcStatus

from wheelleg_common.input_faults import InputFaults
from wheelleg_planner.cmd_vel_timeout import CmdVelTimeout
from wheelleg_planner.jump_command import StampedJumpRequest, StampWindow
from wheelleg_planner.jump_goals import CANCEL_REFUSED, GoalBook, JumpGoal
from wheelleg_planner.parameters import planner_for_urdf
from wheelleg_planner.plan_clock import PlanClock, ReferenceSchedule
from wheelleg_planner.planner import JumpDecision
from wheelleg_planner.ros import conversions as convert
from wheelleg_planner.ros.planner_params import PlannerNodeConfig
from wheelleg_planner.session import PlannerSession
from wheelleg_planner.velocity_command import VelocityAnswer, VelocityOutcome
from wheelleg_ros.callback_guard import CallbackGuard
from wheelleg_ros.diagnostics import diagnostic_array
from wheelleg_ros.input_report import InputReport
from wheelleg_ros.lockstep_progress import ProgressReporter
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.parameters import declare_config
from wheelleg_ros.plan_message import plan_to_message, reference_message
from wheelleg_ros.qos import reliable, transient_local
from wheelleg_ros.sim_clock import SimClock


class PlannerNode(Node):
    """ROS glue around :class:`wheelleg_planner.session.PlannerSession`."""

    def __init__(self, **node_options: object) -> None:
        super().__init__("planner", **node_options)  # options: a container's cli_args
        c = self.config = declare_config(self, PlannerNodeConfig, "planner parameters")
        self.faults = InputFaults()  # refused inputs: counted, logged throttled
        self.guard = guard = CallbackGuard(self.get_logger(), self.faults)
        self.report = InputReport(self.faults, c.diagnostics.warn_hold)
        self.clock_wall = -math.inf  # [s, time.monotonic] of the last accepted /clock
        self.sim_clock = SimClock(self, c.sim_clock, self.faults,
                                  on_time=guard.wrap("/clock", self._on_clock), qos=reliable(10),
                                  on_resync=guard.wrap("/clock", self._on_resync))
        self.sim_time = sim = self.sim_clock.enabled
        # a lockstep peer: the simulator runs at most peer_lag ahead of the ticks handled
        self.progress = ProgressReporter(self) if sim else None
        # Plan times are seconds from an origin: 0 on sim time, the start on wall time.
        self.clock = PlanClock(sim, 0 if sim else self._wall_ns(), c.command_lead, self._wall_ns)
        self.session = PlannerSession(
            self.clock, StampWindow(c.max_schedule_ahead, c.max_command_age, sim),
            c.plan_history, ReferenceSchedule(round(1e9 / c.reference_rate), not sim),
            cmd_vel_timeout=CmdVelTimeout(c.cmd_vel_timeout))
        self.pub_plan = self.create_publisher(BodyPlan, "body_plan", transient_local(1))
        # 1 s at 100 Hz: a reliable subscriber (the recorder) stalled for 0.5 s loses nothing
        self.pub_reference = self.create_publisher(BodyReference, "body_reference", reliable(100))
        self.pub_status = self.create_publisher(JumpStatus, "jump_status", reliable(10))
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, "diagnostics", reliable(10))
        self.create_subscription(String, "robot_description",
                                 guard.wrap("robot_description", self._on_description),
                                 transient_local(1))
        self.create_subscription(JumpCommand, "jump_command", guard.wrap(
            "jump_command", lambda msg: self._jump(convert.jump_request(msg))), reliable(10))
        self.create_subscription(TwistStamped if c.cmd_vel_stamped else Twist, "cmd_vel",
                                 guard.wrap("cmd_vel", self._on_cmd_vel), reliable(10))
        self.create_subscription(Float64, "payload_estimate",
                                 guard.wrap("payload_estimate", self._on_payload),
                                 transient_local(1))
        if not sim:
            self.create_timer(1.0 / c.reference_rate,
                              guard.wrap("timer", lambda: self._tick(self._wall_ns())))
        self.create_timer(c.diagnostics.period, guard.wrap("diagnostics", self._publish_diagnostics),
                          clock=RclpyClock(clock_type=ClockType.STEADY_TIME))
        self.goals = GoalBook(c.action)
        # wbc/status (100 Hz; its wheel clearance is the controller's) always: a subscription
        # made when a goal is accepted matches too late under load and misses the take-off;
        # 1 s of depth (a planner that lags under load loses no sample of a flight)
        self.create_subscription(WbcStatus, "wbc/status", guard.wrap(
            "wbc/status", lambda msg: self.goals.on_status(convert.status_sample(msg, self.clock))),
            reliable(100))
        self.action_server = ActionServer(
            self, Jump, "jump", execute_callback=self._execute_goal,
            goal_callback=self._on_goal, handle_accepted_callback=self._on_goal_accepted,
            cancel_callback=self._on_cancel)
        self.get_logger().info("waiting for robot_description")

    def _wall_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def _publish_diagnostics(self) -> None:
        self._check_goal_clock()
        report = self.report.report(
            not_ready=self.session.not_ready(),
            clock_accepted=self.clock_wall if self.sim_time else math.inf,
            extra=self.session.diagnostics_values(), warning=self.session.timeout_status())
        self.pub_diagnostics.publish(diagnostic_array(
            self.get_name(), "wheelleg_planner", report.level, report.message, report.values,
            self.clock.now_ns()))

    # -- robot_description, clock: plan start, body_reference, phase changes -----------

    def _on_description(self, msg: String) -> None:
        if self.session.planner is not None:
            return  # the planner keeps the robot it started with
        c = self.config
        try:
            robot, config = planner_for_urdf(msg.data, c.planner, c.envelope, c.gravity,
                                             c.ground_friction)
            self.session.start(config, robot)
        except Exception as exc:  # noqa: BLE001 - ValueError, KeyError, XML ParseError, ...
            self.guard.refuse("robot_description", "value",
                              f"cannot use robot_description: {type(exc).__name__}: {exc}")
            return
        self.get_logger().info(self.session.describe())
        self._declare_limits()
        if not self.sim_time:
            self._publish_plan()
        elif self.clock.clock_ns is not None:
            # /clock came first (a lockstep simulator repeats its start tick, which
            # _on_clock skips): start on the tick we have, or nobody ever would.
            self._tick(self.clock.clock_ns)

    def _on_clock(self, t_ns: int) -> None:
        """An accepted /clock (SimClock: valid, no jump, no step back)."""
        self.clock_wall = time.monotonic()
        if self.clock.on_clock(t_ns):
            self._tick(t_ns)
        self.progress.report(self.clock.clock_ns)

    def _on_resync(self, old_ns: int, new_ns: int) -> None:
        """/clock followed to a timeline of its own: back, the plan starts again."""
        if new_ns >= old_ns:
            return
        restarted = self.session.restart(new_ns)
        for jump_id, abort in self.goals.clock_back(old_ns, new_ns):
            self._finish_goal(jump_id, abort)
        if restarted:
            self.get_logger().warning(f"/clock went back from {old_ns * 1e-9:.3f} to "
                                      f"{new_ns * 1e-9:.3f} s: planning again from stance")

    def _declare_limits(self) -> None:
        """The accepted velocity limits as read-only parameters ``limits.*`` (SI)."""
        lines = []
        for limit in self.session.limits:
            name = f"limits.{limit.name}"
            if not self.has_parameter(name):
                self.declare_parameter(name, float(limit.value), ParameterDescriptor(
                    description=f"{limit.description} [{limit.unit}]; derived from "
                                "robot_description and config/planner.yaml", read_only=True))
            lines.append(f"{limit.name} {limit.value:g} {limit.unit}")
        self.get_logger().info(f"limits (SI, read-only parameters limits.*): "
                               f"{', '.join(lines)}; cmd_vel_timeout "
                               f"{self.session.cmd_vel_timeout.describe()}")

    def _tick(self, t_ns: int) -> None:
        if self.session.planner is None:
            return
        held = self.session.take_held_velocity()
        if held is not None:
            self._answer_velocity(self.session.apply_velocity(held))
        if self.session.published_revision == 0:
            self._publish_plan()  # the first plan: stance, from the first tick on
        t = self.clock.plan_time(t_ns)
        stop = self.session.check_cmd_vel(t)
        if stop is not None:
            self.get_logger().warning(stop)
            self._publish_plan()
            self._publish_diagnostics()  # at once, not at the next period
        sample, changes = self.session.advance(t)
        for change, status in changes:
            self.get_logger().info(status.reason)
            self.pub_status.publish(convert.status_message(status))
            goal = self.goals.on_phase(change.jump_id, change.phase)
            if goal is not None:
                self._goal_feedback(goal, change.time)
        for goal in self.goals.active():
            self._goal_feedback(goal, t)
            if goal.tracker.due(t):
                self._finish_goal(goal.jump_id)
        if self.session.references.due(t_ns):
            self.pub_reference.publish(reference_message(sample, t_ns, self.config.reference_frame))

    def _publish_plan(self) -> None:
        """Publish the planner's reference plan if it changed since the last one."""
        update = self.session.plan_update()
        if update is not None:
            self.pub_plan.publish(plan_to_message(
                update.reference, update.revision, update.changed_from, self.clock.origin_ns,
                self.config.reference_frame))

    # -- commands -------------------------------------------------------------------

    def _jump(self, request: StampedJumpRequest) -> JumpDecision:
        """A jump command (topic or goal): planned or rejected, answered on jump_status."""
        answer = self.session.jump(request, time.time())
        # One call site per severity: rclpy refuses a call site whose severity changes.
        if answer.refusal is not None and answer.refusal.bad_input:
            self.guard.refuse("jump_command", answer.refusal.value, answer.line)
        elif answer.decision.accepted:
            self.get_logger().info(answer.line)
            replaced = answer.decision.replaced
            if replaced and replaced in self.goals.goals:  # its goal ends: never flown
                self._finish_goal(replaced, f"replaced by jump {answer.decision.jump_id}")
            self.goals.on_next_jump(answer.decision.plan.t_start)  # a landing window ends
            self._publish_plan()
        else:
            self.get_logger().warning(answer.line)
        self.pub_status.publish(convert.status_message(answer.status))
        return answer.decision

    def _on_payload(self, msg: Float64) -> None:
        """The controller's payload estimate [kg]: the jumps planned from now on use it."""
        refusal = self.session.set_payload(msg.data)
        if refusal is not None:
            self.guard.refuse("payload_estimate", "value", refusal)

    def _on_cmd_vel(self, msg: Twist | TwistStamped) -> None:
        self._answer_velocity(self.session.velocity(convert.velocity_command(msg)))

    def _answer_velocity(self, answer: VelocityAnswer) -> None:
        if answer.outcome is VelocityOutcome.REFUSED:
            self.guard.refuse("cmd_vel", answer.refusal.value, answer.line)
        elif answer.outcome is VelocityOutcome.REJECTED:
            self.get_logger().warning(answer.line)
        elif answer.line:
            self.get_logger().info(answer.line)
        if answer.outcome is VelocityOutcome.APPLIED:
            self._publish_plan()

    # -- the jump action ----------------------------------------------------------------

    def _on_goal(self, request: Jump.Goal) -> GoalResponse:
        """A goal request: accepted if the planner accepts its jump, now."""
        decision = self.guard.wrap("jump", self._jump)(convert.goal_request(request))
        accepted = decision is not None and self.goals.offer(request, decision)
        return GoalResponse.ACCEPT if accepted else GoalResponse.REJECT

    def _on_goal_accepted(self, handle) -> None:
        """Measure the accepted goal's jump from now on, then execute the goal."""
        self.goals.accept(handle.request, handle, Future())
        handle.execute()

    async def _execute_goal(self, handle) -> Jump.Result:
        """An accepted goal: the first feedback, then the result (_finish_goal)."""
        goal = self.goals.started(handle)
        if goal is None:  # accepted without a jump (not through _on_goal)
            handle.abort()
            return Jump.Result(accepted=False, reason="no jump was planned for this goal")
        if self.goals.is_active(goal):
            self._goal_feedback(goal, self.clock.now())
        return await goal.waiter

    def _on_cancel(self, handle) -> CancelResponse:
        self.get_logger().warning(CANCEL_REFUSED)
        return CancelResponse.REJECT

    def _goal_feedback(self, goal: JumpGoal, t: float) -> None:
        feedback = goal.tracker.feedback(t)
        if feedback is not None:
            goal.handle.publish_feedback(convert.feedback_message(feedback))

    def _check_goal_clock(self) -> None:
        """Abort the goals if /clock stopped for action_clock_timeout s of wall time."""
        if self.sim_time:
            for jump_id, abort in self.goals.clock_silence(time.monotonic() - self.clock_wall,
                                                           self.clock.now()):
                self._finish_goal(jump_id, abort)

    def _finish_goal(self, jump_id: int, abort: str | None = None) -> None:
        """Answer a goal with what was measured (GoalBook.finish)."""
        goal, result = self.goals.finish(jump_id, abort)
        # One call site per severity: rclpy refuses a call site whose severity changes.
        if result.succeeded:
            goal.handle.succeed()
            self.get_logger().info(result.line)
        else:
            goal.handle.abort()
            self.get_logger().warning(result.line)
        goal.waiter.set_result(convert.result_message(result, self.clock))


def main(args: list[str] | None = None) -> int:
    """Entry point: ``planner_node --ros-args --params-file config/planner.yaml``."""
    return run_node(PlannerNode, "planner", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
