"""node_runner: a node ends quietly (exit 0, no traceback) on SIGINT, SIGTERM and SIGHUP
while its callbacks publish, and ends when the process that started it is killed
(SIGKILL included), or does not start if that process is already gone."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.dds

HERE = Path(__file__).resolve().parent
MODULE = "busy_node"


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), env.get("PYTHONPATH", "")])
    return env


def _wait_for(path: Path, text: str, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while text not in (path.read_text() if path.exists() else ""):
        assert time.monotonic() < deadline, f"no '{text}' in {path}:\n{path.read_text()}"
        time.sleep(0.05)  # polling a log file, not waiting for a DDS event


def _wait_gone(pid: int, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_signal_while_publishing_ends_quietly(ros_domain, tmp_path: Path, sig):
    log = tmp_path / "busy.log"
    with open(log, "w") as out:
        proc = subprocess.Popen([sys.executable, "-m", MODULE], stdout=out,
                                stderr=subprocess.STDOUT, env=_env())
    try:
        _wait_for(log, "ready: publishing")
        time.sleep(0.3)  # let the timer run: the signal comes mid-callback
        proc.send_signal(sig)
        assert proc.wait(timeout=10) == 0, log.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
    text = log.read_text()
    assert "Traceback" not in text and "context is invalid" not in text, text


def test_node_ends_when_its_launcher_is_killed_with_sigkill(ros_domain, tmp_path: Path):
    """A bash launcher (as start.sh) is killed with SIGKILL: the kernel sends the node
    SIGTERM (PR_SET_PDEATHSIG), and it ends cleanly within a second or two."""
    log, pid_file = tmp_path / "busy.log", tmp_path / "busy.pid"
    launcher = subprocess.Popen(
        ["bash", "-c", f'export WHEELLEG_PARENT_PID=$$; "{sys.executable}" -m {MODULE} '
                       f'>"{log}" 2>&1 & echo $! >"{pid_file}"; wait'],
        env=_env(), start_new_session=True)
    _wait_for(log, "ready: publishing")
    node_pid = int(pid_file.read_text())
    launcher.send_signal(signal.SIGKILL)
    launcher.wait(timeout=10)
    assert _wait_gone(node_pid, 5.0), f"node {node_pid} outlived its launcher:\n{log.read_text()}"
    assert "Traceback" not in log.read_text()


def test_node_does_not_start_when_its_launcher_is_already_gone(ros_domain, tmp_path: Path):
    """The launcher dies before the node gets to watch it: WHEELLEG_PARENT_PID no longer
    names the node's parent, and the node exits at once (status 1, a line saying why)."""
    log, pid_file = tmp_path / "busy.log", tmp_path / "busy.pid"
    launcher = subprocess.Popen(
        ["bash", "-c", f'export WHEELLEG_PARENT_PID=$$; "{sys.executable}" -m {MODULE} '
                       f'>"{log}" 2>&1 & echo $! >"{pid_file}"; kill -9 $$'],
        env=_env(), start_new_session=True)
    launcher.wait(timeout=10)
    node_pid = int(pid_file.read_text())
    assert _wait_gone(node_pid, 20.0), log.read_text()
    assert "the process that started it has ended: not starting" in log.read_text()
