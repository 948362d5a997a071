"""Bad input never ends a node: refused messages counted and logged
(throttled, wheelleg_common.input_faults.InputFaults), callbacks that never raise."""

from __future__ import annotations

from typing import Any, Callable

from wheelleg_common.input_faults import InputFaults


class CallbackGuard:
    """A node's refusals: :meth:`refuse` counts one and logs it unless throttled;
    :meth:`wrap` makes a callback that counts what it did not foresee as a refused
    message of kind 'error' (logged, throttled) instead of raising."""

    def __init__(self, logger: Any, faults: InputFaults) -> None:
        self.logger = logger  # the node's rclpy logger
        self.faults = faults

    def refuse(self, topic: str, kind: str, reason: str) -> None:
        """Count one refused message on ``topic`` of ``kind``; log it unless throttled."""
        line = self.faults.refuse(topic, kind, reason)
        if line is not None:
            self.logger.warning(line)

    def wrap(self, topic: str, callback: Callable) -> Callable:
        """``callback`` that never raises: its value, or None after an exception (counted
        on ``topic`` as kind 'error' and logged, throttled)."""
        def guarded(*args):
            try:
                return callback(*args)
            except Exception as exc:  # noqa: BLE001 - a callback must not end the node
                line = self.faults.refuse(topic, "error", f"{type(exc).__name__}: {exc}")
                if line is not None:
                    self.logger.error(line)
            return None
        return guarded
