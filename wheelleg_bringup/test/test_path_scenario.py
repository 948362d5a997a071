"""``scripts/start.sh --scenario path`` over DDS, its first side: the path follower is
started in place of the scenario player, in lockstep with the simulator, the world has
the scenario's box, and the robot jumps it on its own odometry."""

from __future__ import annotations

import json
import os
import subprocess

import pytest

from wheelleg_testing.support import REPO

pytestmark = [pytest.mark.dds, pytest.mark.slow]


def test_start_sh_path_scenario_drives_the_first_side_and_jumps_the_box(ros_domain, tmp_path):
    """8 s of sim time of the path scenario: exit 0, the follower logs that it follows the
    10 m square and asks for the jump over the 0.2 m box; the metrics (from the bag) say
    no fall and one jump, its wheel clearance above the box's top (0.2 m) + 0.2 m (the
    planner chooses ~0.45 m for a 0.2 m deep box at 1.5 m/s)."""
    env = dict(os.environ, WHEELLEG_RUNS_DIR=str(tmp_path / "out"),
               WHEELLEG_BAGS_DIR=str(tmp_path / "bags"))
    result = subprocess.run(
        ["bash", str(REPO / "scripts" / "start.sh"), "--domain-id", str(ros_domain),
         "--scenario", "path", "--duration", "8"],
        capture_output=True, text=True, timeout=240, env=env, cwd=REPO)
    out = result.stdout + result.stderr
    assert result.returncode == 0, out
    run = next((tmp_path / "out").iterdir())
    follower = (run / "path_follower.log").read_text()
    assert "following the 10 m square" in follower, follower
    assert "jump over box top 0.2 m" in follower and "ahead" in follower, follower
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["fell"] is False
    assert len(metrics["jump_clearance"]) == 1, metrics["jump_clearance"]
    assert metrics["jump_clearance"][0] > 0.4, metrics["jump_clearance"]


def test_start_sh_refuses_an_unknown_scenario_and_path_with_idle(ros_domain):
    for args, what in ((["--scenario", "nope"], "must be paper or path"),
                       (["--scenario", "path", "--idle"], "not with --idle")):
        result = subprocess.run(["bash", str(REPO / "scripts" / "start.sh"), *args],
                                capture_output=True, text=True, timeout=60, cwd=REPO)
        assert result.returncode == 2 and what in result.stderr, result.stderr
