"""Status levels (no rclpy): OK, WARN, ERROR, the values diagnostic_msgs/DiagnosticStatus
and wheelleg_msgs/WbcStatus give them, for the cores that judge a status."""

from __future__ import annotations

OK, WARN, ERROR = 0, 1, 2
#: How the nodes write each level in their diagnostics values.
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR"}
