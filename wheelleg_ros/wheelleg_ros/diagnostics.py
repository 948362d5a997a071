"""The ``diagnostics`` message every wheelleg node publishes, built in one place.

A node reports one ``diagnostic_msgs/DiagnosticStatus`` (named after the node, its
package as hardware id) in a ``DiagnosticArray`` stamped with its own time (sim time
where it follows one), once a ``diagnostics_period`` of wall time and at once when its
level changes: level (OK, WARN, ERROR, as diagnostic_msgs defines them), one message and
its key/values, each value as text.
"""

from __future__ import annotations

from typing import Mapping

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from wheelleg_common.levels import ERROR, LEVEL_NAMES, OK, WARN  # noqa: F401 (re-exported)


def diagnostic_array(name: str, hardware_id: str, level: int, message: str,
                     values: Mapping[str, object], stamp_ns: int) -> DiagnosticArray:
    """One status ``name`` (``hardware_id``) at ``level`` with ``message`` and ``values``
    (each written with ``str``), stamped ``stamp_ns`` [ns]."""
    status = DiagnosticStatus(name=name, hardware_id=hardware_id, level=bytes([level]),
                              message=message,
                              values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
    msg = DiagnosticArray(status=[status])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(max(stamp_ns, 0), 1_000_000_000)
    return msg
