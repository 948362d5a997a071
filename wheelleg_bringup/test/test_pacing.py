"""``scripts/start.sh --idle`` runs lockstep paced at real time: /clock advances one sim
second per wall second (within 5 %), as the simulator's diagnostics say too."""

from __future__ import annotations

import time

import pytest

from wheelleg_testing.support import IdleGraph

pytestmark = pytest.mark.dds

MEASURE = 5.0  # [s wall]


@pytest.mark.slow
@pytest.mark.realtime
def test_the_idle_graph_runs_at_a_real_time_factor_of_one(ros_domain, ros_client, tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    ticks: list[tuple[float, float]] = []  # (wall [s, monotonic], sim [s]) on arrival
    diagnostics: list = []
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    with IdleGraph(ros_domain, tmp_path):
        ros_client.node.create_subscription(
            Clock, "/clock", lambda m: ticks.append(
                (time.monotonic(), m.clock.sec + m.clock.nanosec * 1e-9)), qos)
        ros_client.node.create_subscription(DiagnosticArray, "/diagnostics",
                                            diagnostics.append, qos)
        ros_client.spin_until(lambda: len(ticks) > 10, 30.0, "/clock")
        start = ticks[-1]
        ros_client.spin_until(lambda: ticks[-1][0] - start[0] >= MEASURE, 3 * MEASURE,
                              f"{MEASURE:g} s of /clock")
        end = ticks[-1]
    rtf = (end[1] - start[1]) / (end[0] - start[0])
    reported = [kv.value for d in diagnostics for s in d.status if s.name.startswith("simulator")
                for kv in s.values if kv.key == "window_real_time_factor"]
    print(f"real-time factor from /clock over {end[0] - start[0]:.2f} s: {rtf:.4f}; "
          f"the simulator's window_real_time_factor: {reported[-3:]}")
    assert rtf == pytest.approx(1.0, rel=0.05)
    assert reported and float(reported[-1]) == pytest.approx(1.0, rel=0.05)
