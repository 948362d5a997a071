"""The simulator's ``urdf`` parameter: the robot it loads is the one whose text it
latches on robot_description (from which the planner and the controller work); a
missing file stops it with exit 2 and a line naming the parameter."""

from __future__ import annotations

import subprocess
import sys

import pytest

from wheelleg_testing.sim_client import SimClient

from wheelleg_common.params import config_dir
from wheelleg_testing.support import REPO, project_params
from wheelleg_description.files import urdf_path

pytestmark = pytest.mark.dds


def test_robot_description_is_the_urdf_given(launch, ros_client, tmp_path):
    """-p urdf:=FILE: robot_description carries FILE's text, not the package's URDF."""
    mine = tmp_path / "my_robot.urdf"
    mine.write_text(urdf_path().read_text().replace("<robot", "<!-- my copy -->\n<robot", 1))
    launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
           "-p", f"urdf:={mine}", "-p", "duration:=0.0")
    client = SimClient(ros_client)
    ros_client.spin_until(lambda: client.description, 30.0, "robot_description")
    assert client.description[0].data == mine.read_text()


def test_a_missing_urdf_is_a_configuration_error(ros_domain, tmp_path):
    """A urdf that does not exist: exit 2, the parameter and the path named."""
    result = subprocess.run(
        [sys.executable, "-m", "wheelleg_sim.ros.sim_node", "--ros-args", *project_params("sim.yaml"), "-p", f"urdf:={tmp_path / 'none.urdf'}"],
        capture_output=True, text=True, timeout=60, cwd=REPO)
    assert result.returncode == 2, result.stdout + result.stderr
    assert "'urdf'" in result.stderr and "none.urdf" in result.stderr, result.stderr


@pytest.mark.slow
def test_start_sh_runs_a_scaled_robot(ros_domain, tmp_path):
    """start.sh --urdf with a 0.7x copy (lengths x 0.7, masses x 0.7^3, ...): the graph
    derives the robot's values from its robot_description and it stands and drives the
    scenario's first 2 s (no fall in the metrics, every period fresh) at its own stand
    height, 0.595 m (0.7 x 0.85)."""
    import json
    import os

    from wheelleg_description.scaling import scale_urdf

    small = tmp_path / "small.urdf"
    small.write_text(scale_urdf(urdf_path().read_text(), 0.7))
    env = dict(os.environ, WHEELLEG_RUNS_DIR=str(tmp_path / "out"),
               WHEELLEG_BAGS_DIR=str(tmp_path / "bags"))
    result = subprocess.run(
        ["bash", str(REPO / "scripts" / "start.sh"), "--domain-id", str(ros_domain),
         "--urdf", str(small), "--duration", "2"],
        capture_output=True, text=True, timeout=180, env=env, cwd=REPO)
    out = result.stdout + result.stderr
    assert result.returncode == 0, out
    assert "fresh 1000 (100.0 %)" in out, out
    metrics = json.loads(next((tmp_path / "out").glob("*/metrics.json")).read_text())
    assert metrics["fell"] is False
    from wheelleg_bag.reader import Bag

    bag = Bag(next((tmp_path / "bags").iterdir()))
    heights = [m.pose.pose.position.z for _, _, m in bag.decoded(["/ground_truth/odom"])]
    assert abs(heights[0] - 0.595) < 1e-6 and abs(heights[-1] - 0.595) < 0.01, heights[-1]
