"""The controller node's policy (controller_session.py) without DDS: the session fed plain
readings, its outputs recorded, its wall clock set by the test."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.levels import ERROR, OK, WARN
from wheelleg_common.plan import PiecewiseCubic, ReferencePlan
from wheelleg_common.settings import load_node_config
from wheelleg_control.controller_session import ControllerSession
from wheelleg_control.node_config import ControllerNodeConfig
from wheelleg_common.plan_reading import PlanReading
from wheelleg_control.reference_supervisor import Endpoint
from wheelleg_control.sensor_check import ImuReading, JointReading
from wheelleg_description.files import urdf_path
from wheelleg_description.robot_model import RobotModel

TICK = 2_000_000  # [ns]
URDF = urdf_path().read_text()
PLANNER = Endpoint("/planner", b"\1" * 16)
ROGUE = Endpoint("/rogue", b"\2" * 16)
WHEELS = [JOINT_NAMES.index("left_wheel"), JOINT_NAMES.index("right_wheel")]


class Outputs:
    """What the session publishes and logs; the graph and the inbox it is given."""

    def __init__(self) -> None:
        self.commands: list[tuple[int, np.ndarray]] = []
        self.statuses: list = []
        self.transforms: list = []
        self.odom: list = []
        self.static: list = []
        self.diagnostics: list = []
        self.logs: list[tuple[int, str]] = []
        self.publishers: dict[str, list[Endpoint]] = {}
        self.inbox: list[tuple[PlanReading | None, str]] = []
        self.payloads: list[float] = []

    def publish_command(self, stamp_ns, torques):
        self.commands.append((stamp_ns, np.asarray(torques)))

    def publish_transforms(self, transforms, stamp_ns):
        self.transforms.append((stamp_ns, transforms))

    def publish_static_transforms(self, transforms, stamp_ns):
        self.static.append((stamp_ns, transforms))

    def publish_odom(self, sample):
        self.odom.append(sample)

    def publish_payload(self, mass):
        self.payloads.append(mass)

    def publish_status(self, status):
        self.statuses.append(status)

    def publish_diagnostics(self, report):
        self.diagnostics.append(report)

    def graph_publishers(self, topic):
        return list(self.publishers.get(topic, []))

    def take_plans(self):
        taken, self.inbox = self.inbox, []
        return taken

    def say(self, level, text):
        self.logs.append((level, text))

    def said(self, part: str) -> list[tuple[int, str]]:
        return [(level, text) for level, text in self.logs if part in text]


class Rig:
    """A session of the project's controller parameters (changed as given)."""

    def __init__(self, attributed: bool = False, publish_tf: bool = False, **change) -> None:
        config = load_node_config(ControllerNodeConfig, "controller")
        self.config = dataclasses.replace(config, **change)
        self.out = Outputs()
        self.wall = 100.0
        self.session = ControllerSession(self.config, self.out, attributed=attributed,
                                         publish_tf=publish_tf, clock=lambda: self.wall)
        robot = RobotModel.from_urdf(URDF)
        hip, knee, _ = robot.stance_joint_angles(0.85, 0.032)
        self.q = [hip, knee, 0.0, hip, knee, 0.0]

    def describe(self) -> None:
        self.session.on_description(URDF)

    def send(self, k: int, velocity=None, imu: bool = True, **joints) -> None:
        """The state of tick k (and its IMU sample): the robot standing still."""
        sec, nanosec = divmod(k * TICK, 1_000_000_000)
        if imu:
            self.session.on_imu(sec, nanosec, ImuReading((0.0, 0.0, 0.0, 1.0), 0.0,
                                                         (0.0, 0.0, 0.0), (0.0, 0.0, 9.81)))
        values = dict(names=list(JOINT_NAMES), position=list(self.q),
                      velocity=velocity if velocity is not None else [0.0] * 6,
                      effort=[0.0] * 6)
        values.update(joints)
        self.session.on_state(sec, nanosec, JointReading(**values))

    def stamps(self) -> list[int]:
        return [stamp for stamp, _ in self.out.commands]


def _plan(plan: ReferencePlan, revision: int, sec: int = 0, gid: bytes | None = None,
          **change) -> PlanReading:
    channels = {name: (getattr(plan, name).knots, getattr(plan, name).coefficients)
                for name in ReferencePlan.CHANNELS}
    values = dict(sec=sec, nanosec=0, revision=revision, changed_from=0.0,
                  phase_starts=plan.phase_starts, phases=[int(p) for p in plan.phases],
                  jump_ids=plan.jump_ids, channels=channels, gid=gid)
    values.update(change)
    return PlanReading(**values)


STANDING = ReferencePlan.standing(0.0, 0.85, 0.0, 0.0)


def test_balances_in_place_before_a_plan_and_answers_each_state_once():
    """Without require_reference: nothing before the description; then the start height
    from the first state (logged), one command per state with its stamp, a repeat not
    answered again, an OK status whose F_z holds the torso (m_b g)."""
    rig = Rig(require_reference=False, status_rate=0.0)
    rig.send(0)
    assert rig.out.commands == []
    rig.describe()
    assert rig.out.said("robot_description received: controlling")
    assert rig.stamps() == [0], "the state that came first is answered"
    assert rig.out.said("no body_plan: balancing in place at 0.85")
    for k in (1, 2, 2, 3):
        rig.send(k)
    assert rig.stamps() == [0, TICK, 2 * TICK, 3 * TICK]
    status = rig.out.statuses[-1]
    assert status.level == OK and status.message == "ok" and status.stamp_ns == 3 * TICK
    assert status.gravity_support == pytest.approx(40.0 * 9.81, rel=0.05)
    assert status.reference.torso_height == pytest.approx(0.85, abs=0.01)


def test_waits_for_the_first_plan_with_require_reference():
    """No answer before the planner's first plan; the state waiting is answered once the
    plan comes."""
    rig = Rig(require_reference=True, status_rate=0.0)
    rig.describe()
    rig.send(0)
    assert rig.out.commands == []
    rig.out.publishers["body_plan"] = [PLANNER]
    rig.session.on_plan(_plan(STANDING, 1))
    assert rig.stamps() == [0]
    assert rig.out.statuses[-1].reference.torso_height == 0.85


def test_a_plan_before_the_description_is_kept_for_it():
    rig = Rig(require_reference=True, status_rate=0.0)
    rig.out.publishers["body_plan"] = [PLANNER]
    rig.session.on_plan(_plan(STANDING, 1))
    rig.send(0)
    rig.describe()
    assert rig.stamps() == [0] and rig.session.supervisor.planner.revision == 1


def test_status_at_status_rate_and_at_once_after_a_refusal():
    """100 Hz: statuses at 0, 10, 20 ms; a refused plan forces the next tick's status,
    WARN with the reason."""
    rig = Rig(require_reference=False, status_rate=100.0)
    rig.describe()
    for k in range(11):
        rig.send(k)
    assert [s.stamp_ns for s in rig.out.statuses] == [0, 5 * TICK, 10 * TICK]
    rig.session.on_plan(_plan(STANDING, 2, sec=-1))
    rig.send(11)
    status = rig.out.statuses[-1]
    assert status.stamp_ns == 11 * TICK and status.level == WARN
    assert "refused body_plan (stamp): revision 2: negative stamp (sec -1); no plan yet" \
        in status.message
    rig.send(12)
    assert rig.out.statuses[-1].stamp_ns == 11 * TICK, "said once"


@pytest.mark.parametrize("change, kind", [
    (dict(changed_from=math.nan), "stamp"),
    (dict(phases=[9]), "structure"),
    (dict(channels={name: ((0.0,), (math.nan, 0.0, 0.0, 0.0))
                    for name in ReferencePlan.CHANNELS}), "non_finite"),
])
def test_bad_plans_are_counted_by_kind(change, kind):
    rig = Rig(require_reference=False)
    rig.describe()
    rig.session.on_plan(_plan(STANDING, 2, **change))
    assert rig.session.faults.totals() == {f"body_plan {kind}": 1}
    assert rig.out.said("body_plan: refused a message: revision 2")


def test_bad_sensor_input_gets_the_safe_command_and_an_error_status():
    """A NaN velocity: the safe command (zero wheel torque) answering that stamp, an ERROR
    status naming it, counted; the next good state is controlled again."""
    rig = Rig(require_reference=False, status_rate=0.0)
    rig.describe()
    rig.send(0)
    rig.send(1, velocity=[math.nan] + [0.0] * 5)
    stamp, torques = rig.out.commands[-1]
    assert stamp == TICK and np.all(torques[WHEELS] == 0.0)
    status = rig.out.statuses[-1]
    assert status.level == ERROR and status.output is None
    assert status.message.startswith("bad sensor input (joint_states: joint velocity is not "
                                     "finite (nan)): safe command")
    assert rig.session.faults.totals() == {"joint_states non_finite": 1}
    rig.send(2)
    assert rig.out.statuses[-1].level == OK and rig.stamps()[-1] == 2 * TICK


def test_refused_stamps_newest_state_only_and_skipped_states():
    """A negative stamp is refused (no answer); a state without its IMU sample waits and
    is skipped when a newer one comes first."""
    rig = Rig(require_reference=False, status_rate=0.0)
    rig.describe()
    rig.send(0)
    rig.session.on_state(-1, 0, JointReading(list(JOINT_NAMES), rig.q, [0.0] * 6, []))
    assert rig.session.faults.totals() == {"joint_states stamp": 1}
    rig.send(1, imu=False)
    rig.send(2)
    assert rig.stamps() == [0, 2 * TICK] and rig.session.skipped_states == 1


def test_stale_inputs_get_the_safe_command_then_states_bring_control_back():
    """No joint state for stale_timeout (wall): the safe command stamped with the last
    state answered and an ERROR status, logged once; a new state: controlling again."""
    rig = Rig(require_reference=False, status_rate=0.0, stale_timeout=0.5)
    rig.describe()
    rig.send(0)
    rig.send(1, velocity=[1.0] * 6)
    rig.wall += 0.4
    rig.session.on_timer()
    assert len(rig.out.commands) == 2
    rig.wall += 0.2
    rig.session.on_timer()
    rig.session.on_timer()
    stamp, torques = rig.out.commands[-1]
    assert len(rig.out.commands) == 3 and stamp == TICK
    damping = rig.config.safe_damping
    assert torques.tolist() == [-damping, -damping, 0.0, -damping, -damping, 0.0]
    assert rig.out.statuses[-1].message == "no joint_states for 0.5 s: safe command"
    assert rig.out.said("no joint_states for 0.5 s") == [
        (ERROR, "no joint_states for 0.5 s: safe command")]
    assert rig.out.diagnostics[-1].level == ERROR
    rig.send(2)
    assert rig.out.said("joint states back: controlling again")
    assert rig.stamps()[-1] == 2 * TICK


def test_a_second_publisher_is_an_error_in_the_log_the_status_and_diagnostics():
    """Two joint_states publishers at a graph count: one ERROR line naming them, the next
    tick's status at ERROR (forced: whatever the rate), diagnostics at ERROR at once."""
    rig = Rig(require_reference=False, status_rate=1.0)
    rig.describe()
    rig.send(0)
    rig.out.publishers["joint_states"] = [PLANNER, ROGUE]
    rig.wall += 1.0
    rig.session.on_timer()
    assert rig.out.said("2 publishers on joint_states") == [
        (ERROR, "2 publishers on joint_states: /planner, /rogue: messages cannot be told "
                "apart")]
    assert rig.out.diagnostics[-1].level == ERROR
    assert rig.out.diagnostics[-1].values["joint_states publishers"] == "2: /planner, /rogue"
    rig.send(1)
    assert rig.out.statuses[-1].stamp_ns == TICK and rig.out.statuses[-1].level == ERROR
    rig.out.publishers["joint_states"] = [PLANNER]
    rig.wall += 1.0
    rig.session.on_timer()
    assert rig.out.said("joint_states: one publisher again (/planner)")


def test_diagnostics_every_period_and_when_the_level_changes():
    rig = Rig(require_reference=False, diagnostics_period=1.0, diagnostics_warn_hold=2.0)
    rig.session.on_timer()
    assert [d.level for d in rig.out.diagnostics] == [WARN]
    assert rig.out.diagnostics[-1].message == "waiting for robot_description"
    rig.wall += 0.5
    rig.session.on_timer()
    assert len(rig.out.diagnostics) == 1
    rig.describe()
    rig.session.on_timer()
    assert [d.level for d in rig.out.diagnostics] == [WARN, OK], "at once: the level changed"
    rig.wall += 0.5
    rig.session.on_state(-1, 0, JointReading(list(JOINT_NAMES), rig.q, [0.0] * 6, []))
    rig.session.on_timer()
    report = rig.out.diagnostics[-1]
    assert report.level == WARN and report.message.startswith("refused joint_states stamp:")
    assert report.values["refused joint_states stamp"] == 1


def test_plans_from_the_inbox_come_before_the_tick():
    """With plans attributed by GID: the inbox is read before each tick; a plan that could
    not be taken is refused as structure."""
    rig = Rig(attributed=True, require_reference=True, status_rate=0.0)
    rig.describe()
    assert rig.session.supervisor.crowd_rule.startswith("only the planner's plans")
    rig.out.publishers["body_plan"] = [PLANNER]
    rig.out.inbox = [(None, "not a BodyPlan: bad CDR"), (_plan(STANDING, 1, gid=PLANNER.gid), "")]
    rig.send(0)
    assert rig.stamps() == [0]
    assert rig.session.faults.totals() == {"body_plan structure": 1}
    assert rig.session.supervisor.planner.revision == 1


def test_tf_at_tf_rate_and_tf_static_once_described():
    """publish_tf: /tf_static with the description (logged), /tf at tf_rate after the
    command; a restarted timeline starts the odometry and the /tf schedule over."""
    rig = Rig(publish_tf=True, require_reference=False, tf_rate=100.0)
    rig.describe()
    assert [t.child for t in rig.out.static[0][1]] == ["imu_link"]
    assert rig.out.said("/tf: odom -> base_link (estimate) and 6 joints' links at 100 Hz")
    for k in range(11):
        rig.send(k)
    assert [stamp for stamp, _ in rig.out.transforms] == [0, 5 * TICK, 10 * TICK]
    odom = rig.out.transforms[-1][1][0]
    assert (odom.parent, odom.child) == ("odom", "base_link")
    assert odom.translation[2] == pytest.approx(0.85, abs=0.02)


def test_odom_at_odom_rate_with_the_pose_of_tf():
    """odom at odom_rate after the command (with or without /tf); at the stamps /tf has too,
    odom's pose is /tf's odom -> base_link to the last digit; a restarted timeline starts
    the odometry over (the schedule from the new timeline's first tick)."""
    rig = Rig(publish_tf=True, require_reference=False, tf_rate=100.0, odom_rate=250.0)
    rig.describe()
    for k in range(11):
        rig.send(k)
    assert [s.stamp_ns for s in rig.out.odom] == [0, 2 * TICK, 4 * TICK, 6 * TICK, 8 * TICK,
                                                   10 * TICK]
    odom = {s.stamp_ns: s for s in rig.out.odom}
    assert [stamp for stamp, _ in rig.out.transforms] == [0, 5 * TICK, 10 * TICK]
    for stamp, transforms in rig.out.transforms:
        if stamp not in odom:
            continue
        assert transforms[0].translation == odom[stamp].position
        assert transforms[0].rotation == odom[stamp].orientation
    assert rig.out.odom[-1].pose_covariance[35] > 0.0
    bare = Rig(require_reference=False)  # no /tf: odom all the same
    bare.describe()
    for k in range(3):
        bare.send(k)
    assert len(bare.out.odom) == 1 and not bare.out.transforms


def test_a_bad_description_is_refused_and_the_node_waits():
    rig = Rig(require_reference=False)
    rig.session.on_description("<robot/>")
    assert rig.session.controller is None
    assert list(rig.session.faults.totals()) == ["robot_description content"]
    rig.describe()
    assert rig.session.controller is not None


def test_a_quiet_planner_stops_the_robot_and_says_so():
    """planner_timeout 0.2 s: the planner's plan tracked, then no body_reference for 0.2 s
    of wall and sim time: a controlled stop (ERROR, logged), the status forced."""
    rig = Rig(require_reference=True, status_rate=1.0, planner_timeout=0.2)
    rig.describe()
    rig.out.publishers["body_plan"] = [PLANNER]
    moving = dataclasses.replace(STANDING, forward_speed=PiecewiseCubic.constant(0.0, 0.5))
    rig.session.on_plan(_plan(moving, 1))
    for k in range(200):
        rig.send(k)
        rig.wall += 0.002
        if k < 20:
            rig.session.on_reference()
    assert rig.out.said("planner silent")[0][0] == ERROR
    assert rig.session.supervisor.stops == 1
    assert any("controlled stop" in s.message and s.level == ERROR for s in rig.out.statuses)
