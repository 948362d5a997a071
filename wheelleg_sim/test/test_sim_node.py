"""The simulator node over DDS: a client in this process drives it in lockstep."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from wheelleg_testing.sim_client import SimClient

from wheelleg_common.params import config_dir
from wheelleg_testing.support import REPO, project_params
from wheelleg_common.joints import JOINT_NAMES

pytestmark = pytest.mark.dds

PERIOD_NS = 2_000_000  # config/sim.yaml: control_rate 500 Hz
TIMEOUT = 0.3  # lockstep_timeout for these tests [s wall]
HOLD = 0.005  # gate.hold_time for these tests [s sim]: 2.5 control periods


@pytest.fixture
def sim(launch, ros_client):
    """A lockstep simulator node and a client that is matched with it."""
    node = launch(
        "wheelleg_sim.ros.sim_node",
        *project_params("sim.yaml"),
        "-p", f"lockstep_timeout:={TIMEOUT}",
        "-p", f"gate.hold_time:={HOLD}",
        "-p", "duration:=0.0",
    )
    client = SimClient(ros_client)
    ros_client.spin_until(lambda: client.states and client.description, 30.0,
                          "the first joint_states and robot_description")
    ros_client.spin_until(lambda: client.pub.get_subscription_count() > 0, 10.0,
                          "the simulator to match joint_commands")
    return node, client


def test_lockstep_publishes_and_steps_one_period_per_answer(sim):
    """Sim time stands until answered, then advances exactly one control period per
    command; joint_states, imu/data, /clock and robot_description flow."""
    _, client = sim
    start = client.states[-1]
    assert client.stamp_ns(start) == 0, "sim time must not run before the first command"
    assert list(start.name) == list(JOINT_NAMES)
    assert "<robot" in client.description[0].data
    stamps = []
    for _ in range(25):
        client.answer(np.zeros(6))
        stamps.append(client.stamp_ns(client.next_state()))
    assert np.all(np.diff(stamps) == PERIOD_NS), stamps
    assert stamps[0] == PERIOD_NS
    client.ros.spin_until(lambda: client.imus and client.clocks, 5.0, "imu/data and /clock")
    client.ros.spin_until(lambda: client.clock_ns() and client.clock_ns()[-1] == 50_000_000,
                          5.0, "/clock of t = 50 ms")
    assert set(client.clock_ns()) == {0, 10_000_000, 20_000_000, 30_000_000, 40_000_000,
                                      50_000_000}, "/clock at clock_rate (100 Hz)"
    accel = client.imus[0].linear_acceleration
    assert accel.z == pytest.approx(9.81, abs=0.5), "IMU at rest measures +g along base z"


def test_bad_commands_are_rejected_held_then_safe(sim):
    """A NaN, unknown-name or wrong-size command is rejected with a warning; the last
    valid command is held for gate.hold_time, then the safe command (zero wheel torque,
    hip/knee damping) is applied, also when the controller falls silent."""
    _, client = sim
    valid = np.array([5.0, -5.0, 1.0, 5.0, -5.0, 1.0])
    client.answer(valid)
    state = client.next_state()
    np.testing.assert_allclose(state.effort, valid)

    client.answer([np.nan] * 6)  # rejected: held command applied at once
    state = client.next_state()
    np.testing.assert_allclose(state.effort, valid)
    client.answer(np.zeros(5), names=JOINT_NAMES[:5])  # wrong size/missing joint: held
    state = client.next_state()
    np.testing.assert_allclose(state.effort, valid)
    client.answer(np.zeros(6), names=[*JOINT_NAMES[:5], "tail"])  # unknown name
    state = client.next_state()
    wheels = [JOINT_NAMES.index("left_wheel"), JOINT_NAMES.index("right_wheel")]
    np.testing.assert_array_equal(np.asarray(state.effort)[wheels], 0.0)
    assert not np.allclose(state.effort, valid), "older than hold_time: safe command"

    # Silence: the sim waits lockstep_timeout, then steps with the safe command.
    silent = client.next_state(timeout=TIMEOUT * 10)
    np.testing.assert_array_equal(np.asarray(silent.effort)[wheels], 0.0)
    client.ros.spin_until(lambda: any("refused" in w for w in client.warnings()), 5.0,
                          "a diagnostics warning about the rejected command")


def test_clock_at_clock_rate_not_every_period(launch, ros_client):
    """Lockstep with clock_rate 250 Hz (every 2nd period): /clock carries the start state
    (republished while no command comes) and then every multiple of 4 ms, while
    joint_states come every period; clock_rate 0 would be every period."""
    launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
           "-p", "clock_rate:=250.0", "-p", "duration:=0.0")
    client = SimClient(ros_client)
    ros_client.spin_until(lambda: client.states and client.clocks, 30.0,
                          "the first joint_states and /clock")
    ros_client.spin_until(lambda: client.pub.get_subscription_count() > 0, 10.0,
                          "the simulator to match joint_commands")
    for _ in range(40):  # 80 ms
        client.answer(np.zeros(6))
        client.next_state()
    ros_client.spin_until(lambda: client.clock_ns()[-1] == 80_000_000, 5.0,
                          "/clock of t = 80 ms")
    clocks = client.clock_ns()
    assert set(clocks) == set(range(0, 80_000_001, 4_000_000)), clocks
    assert len(clocks) - clocks.count(0) == 20, "one /clock per 4 ms, no duplicates"
    assert len({client.stamp_ns(m) for m in client.states}) == 41, "joint_states per period"


def _answer_states(client, every: int = 1):
    """Answer (at once, in the subscription callback) each ``every``-th joint_states."""
    zero = [0.0] * 6

    def on_state(msg):
        if (client.stamp_ns(msg) // PERIOD_NS) % every == 0:
            client.answer(zero, stamp=msg.header.stamp)

    from rclpy.qos import QoSProfile, ReliabilityPolicy
    client.ros.node.create_subscription(
        client.JointState, "joint_states", on_state,
        QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))


#: Deadline thresholds of the free-running tests: 5 % / 20 % rather than config/sim.yaml's
#: 1 % / 10 %, because the test runs on a shared 2-core machine beside other test runs
#: (load ~2: a descheduled answerer or simulator makes ~1-4 % of periods late there).
LOOSE_DEADLINE = ("-p", "deadline.warn_ratio:=0.05", "-p", "deadline.error_ratio:=0.2")


def _free_running(launch, ros_client, every: int):
    node = launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
                  "-p", "lockstep:=false", "-p", "duration:=0.0", *LOOSE_DEADLINE)
    client = SimClient(ros_client)
    _answer_states(client, every)
    ros_client.spin_until(lambda: client.pub.get_subscription_count() > 0
                          and client.states, 30.0, "the simulator to match joint_commands")
    # Two full diagnostics windows of running (the first may hold the start-up).
    ros_client.spin_until(
        lambda: sum(1 for v in client.diag_values() if int(v["window_periods"]) > 0) >= 3,
        20.0, "three diagnostics messages while running")
    return node, client


@pytest.mark.realtime
def test_free_running_with_a_prompt_controller_is_fresh(launch, ros_client):
    """Free-running at 500 Hz with a test-side controller that answers each joint_states
    at once: the simulator steps in real time, >= 95 % of the periods are FRESH and
    diagnostics stay OK; at SIGINT it logs the deadline summary and sends the totals."""
    import gc

    from diagnostic_msgs.msg import DiagnosticStatus

    # The answering controller is this pytest process: a full garbage collection over the
    # heap the earlier tests of the suite left stalled it for ~170 ms twice in 5 s (84
    # periods unanswered, measured in CI), which says nothing about the simulator.
    gc.collect()
    gc.freeze()
    try:
        _prompt_controller_is_fresh(launch, ros_client, DiagnosticStatus)
    finally:
        gc.unfreeze()


def _prompt_controller_is_fresh(launch, ros_client, DiagnosticStatus) -> None:
    node, client = _free_running(launch, ros_client, every=1)

    def fresh_and_ok(v) -> bool:
        return (int(v["periods"]) >= 1000 and float(v["fresh_ratio"]) >= 0.95
                and float(v["window_fresh_ratio"]) >= 0.95 and v["_level"] == DiagnosticStatus.OK)

    # A burst of load from other jobs can make a few % late for a second: wait (bounded)
    # for a report that is fresh and OK, and print the reports to show how it went.
    try:
        ros_client.spin_until(lambda: fresh_and_ok(client.diag_values()[-1]), 15.0,
                              "diagnostics with fresh_ratio >= 0.95 and level OK")
    finally:
        for v in client.diag_values():
            print({k: v[k] for k in ("periods", "fresh_ratio", "window_late", "window_safe",
                                     "overruns", "_message")})
    last = client.diag_values()[-1]
    assert 0.8 < float(last["real_time_factor"]) < 1.2, last
    # Totals since the start: a descheduled answerer (other test runs on this 2-core
    # machine) now and then misses 20 ms, i.e. a few safe periods (measured up to 34 of
    # 3000); a slow simulator would miss many.
    assert int(last["safe"]) <= 0.02 * int(last["periods"]), last
    node.proc.send_signal(2)
    ros_client.spin_until(
        lambda: client.diag_values()[-1]["_message"].startswith("finished"), 10.0,
        "the last diagnostics message")
    final = client.diag_values()[-1]
    assert node.proc.wait(timeout=10) == 0
    assert f"deadline summary: {final['periods']} periods, fresh {final['fresh']}" \
        in node.output()


def test_free_running_slow_controller_is_reported(launch, ros_client):
    """Free-running, the test-side controller answers only every 4th state: the other
    periods step with the held command (LATE, age 1-3 periods); diagnostics go ERROR with
    the counts and the simulator log says so: a slow controller is reported, not hidden."""
    from diagnostic_msgs.msg import DiagnosticStatus

    node, client = _free_running(launch, ros_client, every=4)
    last = client.diag_values()[-1]
    print(last)
    assert last["_level"] in (DiagnosticStatus.WARN, DiagnosticStatus.ERROR), last
    assert last["_level"] == DiagnosticStatus.ERROR, "~75 % late is above error_ratio"
    assert int(last["window_late"]) + int(last["window_safe"]) > 0, last
    assert int(last["late"]) > 0 and float(last["fresh_ratio"]) < 0.5, last
    assert 1 <= int(last["command_age_max"]) <= 10, last
    assert "late" in last["_message"] and "not fresh" in last["_message"]
    ros_client.spin_until(lambda: "[ERROR]" in node.output() and "late," in node.output(),
                          5.0, "the deadline error in the simulator log")


def test_sigint_stops_the_node_cleanly(sim):
    """SIGINT ends the node with exit code 0 and no traceback."""
    node, _ = sim
    assert node.stop() == 0
    assert "Traceback" not in node.output()


def test_config_error_exits_with_a_clear_message(ros_domain, tmp_path):
    """Given a parameter file that lacks a parameter, the node names it and exits 2."""
    incomplete = tmp_path / "sim.yaml"
    incomplete.write_text("/**:\n  ros__parameters:\n    lockstep: true\n")
    result = subprocess.run(
        [sys.executable, "-m", "wheelleg_sim.ros.sim_node", "--ros-args", "--params-file",
         str(incomplete)],
        capture_output=True, text=True, timeout=60, cwd=REPO,
    )
    assert result.returncode == 2
    assert "missing parameter" in result.stderr
