"""scripts/start.sh under faults, over DDS (its own ROS_DOMAIN_ID, short runs with the
joint-hold controller, logs and bags in the test's folder):

- start.sh killed with SIGKILL mid-run: within a few seconds no node it started is
  left (each watches its parent), and the bag is closed, with every tick of the
  per-tick topics from the first one (the simulator is held until the recorder has
  matched the controller, so joint_commands starts at t = 0 too).
- the recorder killed with SIGKILL mid-run: start.sh stops the run, exits 1 with a line
  naming the recorder, and recovers the bag the recorder could not close.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from wheelleg_bag.gaps import bag_gaps
from wheelleg_bag.reader import Bag
from wheelleg_testing.support import REPO

pytestmark = pytest.mark.dds

START = REPO / "scripts" / "start.sh"


class StartRun:
    """scripts/start.sh in its own session, its output in a file."""

    def __init__(self, tmp_path: Path, domain: int, *args: str) -> None:
        self.out = tmp_path / "start.log"
        self.runs, self.bags = tmp_path / "out", tmp_path / "bags"
        env = dict(os.environ, WHEELLEG_RUNS_DIR=str(self.runs), WHEELLEG_BAGS_DIR=str(self.bags))
        with open(self.out, "w") as out:
            self.proc = subprocess.Popen(
                ["bash", str(START), "--domain-id", str(domain), "--controller", "hold", *args],
                stdout=out, stderr=subprocess.STDOUT, env=env, cwd=REPO, start_new_session=True)

    def text(self) -> str:
        return self.out.read_text()

    def run_dir(self) -> Path:
        return next(self.runs.iterdir())

    def wait_for(self, what: str, log: str, timeout: float = 60.0) -> None:
        """Until the node log ``log`` (of the run's folder) holds ``what``."""
        deadline = time.monotonic() + timeout
        while True:
            path = self.run_dir() / log if self.runs.is_dir() and any(self.runs.iterdir()) else None
            if path is not None and path.is_file() and what in path.read_text():
                return
            assert self.proc.poll() is None, f"start.sh ended:\n{self.text()}"
            assert time.monotonic() < deadline, f"no '{what}' in {log}:\n{self.text()}"
            time.sleep(0.05)  # polling a log file

    def children(self) -> list[int]:
        """Processes whose parent is start.sh (the nodes and a sleep or two)."""
        out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(self.proc.pid)],
                             capture_output=True, text=True).stdout
        return [int(p) for p in out.split()]

    def child(self, module: str) -> int:
        out = subprocess.run(["ps", "-o", "pid=,args=", "--ppid", str(self.proc.pid)],
                             capture_output=True, text=True).stdout
        return next(int(line.split()[0]) for line in out.splitlines() if module in line)

    def kill(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[1][0] != "Z"
    except FileNotFoundError:
        return False


def _wait_until_gone(pids: list[int], timeout: float) -> list[int]:
    deadline = time.monotonic() + timeout
    while (left := [p for p in pids if _alive(p)]) and time.monotonic() < deadline:
        time.sleep(0.1)
    return left


@pytest.mark.slow
def test_start_sh_killed_with_sigkill_leaves_no_node_and_a_closed_bag(ros_domain, tmp_path):
    run = StartRun(tmp_path, ros_domain, "--duration", "100")
    try:
        run.wait_for("claims joint_commands", "simulator.log")  # sim time runs
        for topic in ("/joint_states", "/imu/data", "/ground_truth/odom"):
            # the recorder has the simulator's state topics (a loaded machine matches late)
            run.wait_for(f"{topic}: 1 publisher(s) matched", "recorder.log")
        # sim time runs once the lockstep peers report: the scenario player's first report
        # follows this line (a loaded machine can take seconds to get there)
        run.wait_for("ready: planner matched", "scenario.log")
        time.sleep(1.0)  # a second of the run
        nodes = [p for p in run.children() if "python" in Path(f"/proc/{p}/cmdline").read_text()]
        # recorder, planner, scenario player, the simulator and the controller (composed)
        assert len(nodes) == 4, run.text()
        run.proc.send_signal(signal.SIGKILL)
        run.proc.wait(timeout=10)
        left = _wait_until_gone(nodes, 8.0)
        assert not left, f"nodes outlived start.sh: {left}"
    finally:
        run.kill()
    bag = next(run.bags.iterdir())
    assert (bag / "metadata.yaml").is_file(), "the recorder did not close the bag"
    recorder_log = (run.run_dir() / "recorder.log").read_text()
    assert "SIGTERM: closing the bag" in recorder_log  # from its parent watch
    with Bag(bag) as b:
        report = bag_gaps(b)
    ticks = {t.topic: t for t in report.ticks}
    assert set(ticks) == {"/joint_states", "/imu/data", "/joint_commands", "/ground_truth/odom"}
    assert report.clean, report.summary()
    print(report.summary())


@pytest.mark.slow
def test_recorder_killed_stops_start_sh_with_an_error(ros_domain, tmp_path):
    run = StartRun(tmp_path, ros_domain, "--duration", "100")
    try:
        run.wait_for("claims joint_commands", "simulator.log")
        recorder = run.child("wheelleg_bag.ros.recorder_node")
        os.kill(recorder, signal.SIGKILL)
        assert run.proc.wait(timeout=30) == 1, run.text()
    finally:
        run.kill()
    text = run.text()
    assert (f"[start] ERROR: the recorder (pid {recorder}) ended (killed by SIGKILL) before "
            "the run did") in text, text
    assert "[start] ERROR: the run was stopped: the recorder died" in text
    assert "the bag was not closed: recovering it" in text
    with Bag(next(run.bags.iterdir())) as b:
        assert b.message_count > 0
    assert not [p for p in run.children() if _alive(p)]
