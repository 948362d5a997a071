"""``scripts/start.sh --idle`` runs lockstep paced at real time: /clock advances one sim
second per wall second (within 5 %), as the simulator's diagnostics say too.

The graph runs without the recorder (``--no-record``): pacing holds back a graph that
could run faster, and with the recorder the graph has little margin over real time on a
2-core machine (RTF 1.2-1.4 as fast as possible; a slow moment of the machine then reads
as a pacing error). The pacing is the same either way."""

from __future__ import annotations

import time

import numpy as np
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
    with IdleGraph(ros_domain, tmp_path, options=("--no-record",)):
        ros_client.node.create_subscription(
            Clock, "/clock", lambda m: ticks.append(
                (time.monotonic(), m.clock.sec + m.clock.nanosec * 1e-9)), qos)
        ros_client.node.create_subscription(DiagnosticArray, "/diagnostics",
                                            diagnostics.append, qos)
        ros_client.spin_until(lambda: len(ticks) > 10, 30.0, "/clock")
        first = len(ticks) - 1
        ros_client.spin_until(lambda: ticks[-1][0] - ticks[first][0] >= MEASURE, 3 * MEASURE,
                              f"{MEASURE:g} s of /clock")
        window = ticks[first:]
        reported = [float(kv.value) for d in diagnostics for s in d.status
                    if s.name.startswith("simulator") for kv in s.values
                    if kv.key == "window_real_time_factor"]
    # the slope of sim time over arrival time (least squares over every /clock of the
    # window: one message delivered late to this process does not decide it)
    wall = np.array([w for w, _ in window])
    sim = np.array([t for _, t in window])
    rtf = float(np.polyfit(wall - wall[0], sim - sim[0], 1)[0])
    print(f"real-time factor from {len(window)} /clock over {wall[-1] - wall[0]:.2f} s: "
          f"{rtf:.4f}; the simulator's window_real_time_factor: {reported[-5:]}")
    assert rtf == pytest.approx(1.0, rel=0.05)
    # the simulator's own 1 s windows during the measurement (the median: a stall of a
    # few tens of ms dips one window and is caught up in the next)
    assert reported and float(np.median(reported[-5:])) == pytest.approx(1.0, rel=0.05)
