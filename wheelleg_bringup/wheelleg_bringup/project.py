"""What the launch files take from the project: its parameter files and their defaults.

Every value stays in ``config/*.yaml`` (found by :func:`wheelleg_common.params.config_dir`:
the source checkout's, or the copy wheelleg_common installs in its share folder); a
launch argument's default is read from there, never written again here. Imports no
``launch`` (the tests run without it); :func:`after_log_line` imports it when called.
"""

from __future__ import annotations

from typing import Any, Callable

from wheelleg_common.params import (NODE_PARAMS_FILES, SHARED_PARAMS_FILE, config_dir,
                                    read_params_file)

TRUE_WORDS = ("true", "1", "yes", "on")


def params_file(node_name: str) -> str:
    """The project's parameter file of the node ``node_name`` (absolute path)."""
    return str(config_dir() / NODE_PARAMS_FILES[node_name])


def shared_params_file() -> str:
    """The project's file of the settings every node shares (config/robot.yaml), which
    every node gets before its own (absolute path)."""
    return str(config_dir() / SHARED_PARAMS_FILE)


def project_value(node_name: str, key: str) -> Any:
    """The value of the flat parameter ``key`` in the node's project file."""
    return read_params_file(params_file(node_name), node_name)[key]


def scenario_duration() -> float:
    """The default scenario's sim time [s] (config/scenario.yaml ``scenario.duration``)."""
    return float(project_value("scenario", "scenario.duration"))


def is_true(text: str) -> bool:
    """A launch argument's text read as a boolean (``true``, ``1``, ``yes``, ``on``)."""
    return text.strip().lower() in TRUE_WORDS


def after_log_line(process: Any, text: str, actions: list[Any]) -> Any:
    """A launch action that runs ``actions`` once, when ``process`` (an ExecuteProcess or
    a launch_ros Node) first prints ``text`` (rclpy logs go to stderr; stdout is watched
    too)."""
    from launch.actions import RegisterEventHandler
    from launch.event_handlers import OnProcessIO

    needle = text.encode()
    fired = [False]

    def watch() -> Callable[[Any], list[Any] | None]:
        tail = [b""]  # the end of the stream's last chunk: a line cut between two chunks

        def on_output(event: Any) -> list[Any] | None:
            seen = tail[0] + event.text
            tail[0] = seen[-len(needle):]
            if fired[0] or needle not in seen:
                return None
            fired[0] = True
            return actions

        return on_output

    return RegisterEventHandler(OnProcessIO(target_action=process, on_stdout=watch(),
                                            on_stderr=watch()))
