"""The README's Python example ("Talking to the graph"), extracted from the README and
run as written against ``scripts/start.sh --idle``: it drives and jumps, and prints the
action's result (accepted, the apex clearance measured). The recorder's subscription
matching first must not make it lose a command (it waits for the planner itself)."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from wheelleg_bag.reader import Bag
from wheelleg_msgs.msg import BodyReference
from wheelleg_ros.qos import best_effort
from wheelleg_testing.support import REPO, IdleGraph

pytestmark = pytest.mark.dds


def readme_python() -> str:
    """The first python block of the README's "Talking to the graph"."""
    text = (REPO / "README.md").read_text()
    section = text[text.index("## Talking to the graph"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


@pytest.mark.slow
def test_the_readme_python_example_drives_and_jumps(ros_domain, ros_client, tmp_path):
    with IdleGraph(ros_domain, tmp_path) as graph:
        speeds: list[float] = []
        ros_client.node.create_subscription(
            BodyReference, "/body_reference", lambda m: speeds.append(m.forward_speed),
            best_effort(10))
        example = tmp_path / "teleop.py"
        example.write_text(readme_python())
        run = subprocess.run([sys.executable, str(example)], env=graph.env, capture_output=True,
                             text=True, timeout=120, cwd=tmp_path)
        assert run.returncode == 0, run.stdout + run.stderr
        assert re.search(r"jump 1: H_pt 0.343 m.*apex clearance 0\.3[4-9]\d m", run.stdout), \
            run.stdout + run.stderr
        # the ramp to 1 m/s goes on after the jump: as long in wall time as the graph's
        # real-time factor makes it
        ros_client.spin_until(lambda: speeds and max(speeds) > 0.9, 60.0,
                              "the reference speed to pass 0.9 m/s")
    bag = Bag(graph.bag())
    speeds = [m.forward_speed for _, _, m in bag.decoded(["/body_reference"])]
    assert max(speeds) > 0.9, "the example's cmd_vel (1 m/s) reached the planner"
