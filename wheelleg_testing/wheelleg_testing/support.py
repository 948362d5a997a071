"""Support for tests that run nodes in other processes and talk to them over DDS.

Used by the repository's conftest.py fixtures; imports rclpy only when a client is made.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

REPO = Path(__file__).resolve().parents[2]


class NodeProcess:
    """A node started with ``python -m <module> --ros-args ...``; output kept in a file;
    ``nice``: its CPU priority; ``plain``: ``ros_args`` are the whole command line (no
    ``--ros-args`` before them: a container's ``--node KIND --ros-args ...``)."""

    def __init__(self, module: str, ros_args: list[str], log_path: Path, env: dict[str, str],
                 nice: int = 0, plain: bool = False):
        self.module = module
        self.log_path = log_path
        self._log = open(log_path, "w")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", module, *([] if plain else ["--ros-args"]), *ros_args],
            stdout=self._log,
            stderr=subprocess.STDOUT,
            env=env,
            cwd=REPO,
            preexec_fn=(lambda: os.nice(nice)) if nice else None,
        )

    def output(self) -> str:
        """Everything the node printed so far."""
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text()

    def stop(self, timeout: float = 10.0) -> int:
        """SIGINT, then SIGKILL after ``timeout`` s; returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(2)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()
        return self.proc.returncode


class RosClient:
    """An rclpy node of the test's own, with its own context, spun on demand."""

    def __init__(self, name: str) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, condition: Callable[[], bool], timeout: float, what: str) -> None:
        """Spin until ``condition()`` holds; fail the test naming ``what`` after timeout s."""
        deadline = time.monotonic() + timeout
        while not condition():
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise TimeoutError(f"timed out after {timeout:g} s waiting for {what}")
            self.executor.spin_once(timeout_sec=min(remaining, 0.05))

    def close(self) -> None:
        """Destroy the node and shut the context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def ros2_cli() -> Path | None:
    """The real ``ros2`` command line for tests: ``$WHEELLEG_ROS2CLI``, else the
    developers' copy at ``../shared/tools/ros2cli/ros2`` beside the checkout; None when
    there is none (a user's clone: the tests that need it skip, saying so)."""
    import os

    for candidate in (os.environ.get("WHEELLEG_ROS2CLI"),
                      REPO.parent / "shared" / "tools" / "ros2cli" / "ros2"):
        if candidate and Path(candidate).is_file():
            return Path(candidate)
    return None


def ros2_run(cli: Path, env: dict[str, str], *args: str, timeout: float = 90.0) -> str:
    """``ros2 args`` with the real CLI ``cli`` from the project root: its output (stdout +
    stderr), asserting that it exited 0."""
    result = subprocess.run([str(cli), *args], env=env, capture_output=True, text=True,
                            timeout=timeout, cwd=REPO)
    out = result.stdout + result.stderr
    assert result.returncode == 0, f"ros2 {' '.join(args)} failed:\n{out}"
    return out


def ros2_until(cli: Path, env: dict[str, str], expected: list[str], *args: str,
               timeout: float = 30.0) -> str:
    """``ros2 args`` (:func:`ros2_run`) again until its output holds every string of
    ``expected``, or ``timeout`` s have passed; its last output.

    A listing shows what discovery has found so far (``--spin-time`` without a daemon, the
    daemon's view with one), which on a loaded machine can be less than the graph: asking
    again until the whole answer is there is what a user does, and what tests must do."""
    import time

    deadline = time.monotonic() + timeout
    while True:
        out = ros2_run(cli, env, *args)
        if all(text in out for text in expected) or time.monotonic() > deadline:
            return out
        time.sleep(0.5)  # discovery


NO_ROS2_CLI = ("no ros2 CLI here (set WHEELLEG_ROS2CLI to a ros2 executable that runs with "
               "the project venv, e.g. ../shared/tools/ros2cli/ros2)")


class IdleGraph:
    """``scripts/start.sh --idle`` for a test (its own session and domain; logs and bags
    under ``folder``), as a context manager: entered once start.sh says ``[start] ready``
    (the robot stands and takes commands), stopped with SIGTERM on exit (a background
    start.sh ignores SIGINT: bash cannot trap a signal ignored on entry).

    ``env``: the environment to talk to it with (domain, LOCALHOST discovery); ``bag()``:
    its bag folder (closed once the context has exited); ``options``: more start.sh
    options."""

    def __init__(self, domain: int, folder: Path, timeout: float = 90.0,
                 options: tuple[str, ...] = ()) -> None:
        import os

        self.env = dict(os.environ, ROS_DOMAIN_ID=str(domain),
                        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PROJECT=str(REPO),
                        WHEELLEG_RUNS_DIR=str(folder / "out"),
                        WHEELLEG_BAGS_DIR=str(folder / "bags"))
        self.folder, self.domain, self.timeout = folder, domain, timeout
        self.options = options  # more start.sh options
        self.log = folder / "start.log"

    def __enter__(self) -> IdleGraph:
        self.folder.mkdir(parents=True, exist_ok=True)
        with open(self.log, "w") as out:
            self.proc = subprocess.Popen(
                ["bash", str(REPO / "scripts" / "start.sh"), "--idle", "--domain-id",
                 str(self.domain), *self.options], stdout=out, stderr=subprocess.STDOUT, env=self.env,
                cwd=REPO, start_new_session=True)
        try:
            deadline = time.monotonic() + self.timeout
            while "[start] ready" not in self.log.read_text():
                assert self.proc.poll() is None, self.log.read_text()
                assert time.monotonic() < deadline, self.log.read_text()
                time.sleep(0.1)  # polling a log file
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        import os
        import signal

        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
        self.proc.wait(timeout=60)

    def bag(self) -> Path:
        return next((self.folder / "bags").iterdir())


def project_params(*files: str | Path) -> list[str]:
    """``--params-file`` arguments of a node as start.sh gives them: the shared settings
    (config/robot.yaml) first, then ``files`` (a name in config/, or a path)."""
    from wheelleg_common.params import SHARED_PARAMS_FILE, config_dir

    out = ["--params-file", str(config_dir() / SHARED_PARAMS_FILE)]
    for f in files:
        path = Path(f)
        out += ["--params-file", str(path if path.is_absolute() or path.exists()
                                     else config_dir() / path)]
    return out


def write_scenario(path: Path, duration: float, speed: float, jump_at: float | None = None,
                   clearance: float = 0.3) -> Path:
    """A scenario player's parameter file at ``path``: ``speed`` [m/s] from t = 0,
    ``duration`` [s of sim time], commands ``lead_time`` 0.2 s ahead, and one jump at
    ``jump_at`` [s] to ``clearance`` [m] (H_pt) if given."""
    jump = (f"      jump_times: [{jump_at}]\n      jump_clearances: [{clearance}]\n"
            if jump_at is not None else "")
    path.write_text(
        "/**:\n  ros__parameters:\n    lead_time: 0.2\n    keep_alive_period: 0.1\n"
        "    scenario:\n"
        f"      duration: {duration}\n      speed_command_times: [0.0]\n"
        f"      speed_commands: [{speed}]\n" + jump)
    return path
