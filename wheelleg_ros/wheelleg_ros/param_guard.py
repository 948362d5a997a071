"""Parameters are read once, at start: ``ros2 param set`` is refused with the reason.

Every wheelleg node builds its configuration from its parameters when it starts
(:func:`wheelleg_common.params.dataclass_from_params`); a value changed afterwards
would be accepted by rclpy and silently ignored. This callback makes the change fail
instead, naming how to make it (``ros2 param set`` prints "Setting parameter failed: ...").
"""

from __future__ import annotations

from typing import Any

#: Parameters another callback judges (wheelleg_ros.sim_clock: use_sim_time).
JUDGED_ELSEWHERE = frozenset({"use_sim_time"})


def refusal(names: list[str]) -> str:
    """The reason given for changing ``names`` at run time."""
    listed = ", ".join(names)
    return (f"{listed}: read at start only (a change now would be ignored); restart the "
            f"node with -p {names[0]}:=VALUE or edit its config/*.yaml")


def refuse_parameter_changes(node: Any) -> None:
    """Make every later ``set_parameters`` on ``node`` fail with :func:`refusal`
    (except the parameters in :data:`JUDGED_ELSEWHERE`)."""
    from rcl_interfaces.msg import SetParametersResult

    def judge(parameters: list) -> SetParametersResult:
        names = [p.name for p in parameters if p.name not in JUDGED_ELSEWHERE]
        if names:
            return SetParametersResult(successful=False, reason=refusal(names))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(judge)
