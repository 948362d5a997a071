"""The simulator's ``joint_commands`` subscription, taken by the node itself with each
message's publisher GID.

rclpy (Jazzy, 7.1) gives a subscription callback the message info as a dict of
source/received timestamps and sequence numbers only: ``Subscription.take_message``
(rclpy/src/rclpy/subscription.cpp) drops ``rmw_message_info_t.publisher_gid``, which rmw
fills (rmw_fastrtps: the writer's GUID, the same 16 bytes as
``Node.get_publishers_info_by_topic(...)[i].endpoint_gid``). This module therefore makes
the rcl subscription with rclpy's own binding (so that rclpy manages its lifetime and
QoS) but registers it with no executor, waits on it with an rcl wait set, and takes each
message with ``rcl_take_serialized_message`` through ctypes from the librcl that rclpy
loaded, which returns the full message info; the bytes are deserialized with
``rclpy.serialization.deserialize_message``. If that call cannot be set up (not Linux,
another librcl layout), or ``attribute`` is off, messages are taken with rclpy's
``take_message`` and their publisher is unknown (``gid`` None).
"""

from __future__ import annotations

import ctypes
from typing import Any, Iterator

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from rclpy.type_support import check_is_valid_msg_type

from wheelleg_common.publisher_id import GID_SIZE

_TAKE_FAILED = 401  # RCL_RET_SUBSCRIPTION_TAKE_FAILED: nothing to take
#: Above this the serialized-message buffer is given back after a take [bytes].
_SHRINK_ABOVE = 1 << 20
_START_CAPACITY = 4096


class _Allocator(ctypes.Structure):  # rcutils_allocator_t
    _fields_ = [("allocate", ctypes.c_void_p), ("deallocate", ctypes.c_void_p),
                ("reallocate", ctypes.c_void_p), ("zero_allocate", ctypes.c_void_p),
                ("state", ctypes.c_void_p)]


class _Uint8Array(ctypes.Structure):  # rcutils_uint8_array_t = rcl_serialized_message_t
    _fields_ = [("buffer", ctypes.POINTER(ctypes.c_uint8)), ("buffer_length", ctypes.c_size_t),
                ("buffer_capacity", ctypes.c_size_t), ("allocator", _Allocator)]


class _Gid(ctypes.Structure):  # rmw_gid_t
    _fields_ = [("implementation_identifier", ctypes.c_char_p),
                ("data", ctypes.c_uint8 * GID_SIZE)]


class _MessageInfo(ctypes.Structure):  # rmw_message_info_t (rmw/types.h, Jazzy)
    _fields_ = [("source_timestamp", ctypes.c_int64), ("received_timestamp", ctypes.c_int64),
                ("publication_sequence_number", ctypes.c_uint64),
                ("reception_sequence_number", ctypes.c_uint64),
                ("publisher_gid", _Gid), ("from_intra_process", ctypes.c_bool)]


def _loaded_library(name: str) -> str:
    """Path of the shared library ``name`` (e.g. 'librcl.so') this process has loaded."""
    with open("/proc/self/maps") as maps:
        for line in maps:
            path = line.rstrip().rsplit(" ", 1)[-1]
            if path.rsplit("/", 1)[-1] == name:
                return path
    raise OSError(f"{name} is not loaded")


class _GidTake:
    """rcl_take_serialized_message through ctypes: (bytes, publisher GID) per message."""

    def __init__(self) -> None:
        rcl = ctypes.CDLL(_loaded_library("librcl.so"))
        rcutils = ctypes.CDLL(_loaded_library("librcutils.so"))
        self._take = rcl.rcl_take_serialized_message
        self._take.argtypes = [ctypes.c_void_p, ctypes.POINTER(_Uint8Array),
                               ctypes.POINTER(_MessageInfo), ctypes.c_void_p]
        self._take.restype = ctypes.c_int
        get_allocator = rcutils.rcutils_get_default_allocator
        get_allocator.restype = _Allocator
        self._init = rcutils.rcutils_uint8_array_init
        self._init.argtypes = [ctypes.POINTER(_Uint8Array), ctypes.c_size_t,
                               ctypes.POINTER(_Allocator)]
        self._fini = rcutils.rcutils_uint8_array_fini
        self._fini.argtypes = [ctypes.POINTER(_Uint8Array)]
        self._allocator = get_allocator()
        self._buffer = _Uint8Array()
        self._info = _MessageInfo()
        self._buffer_ref, self._info_ref = ctypes.byref(self._buffer), ctypes.byref(self._info)
        if self._init(self._buffer_ref, _START_CAPACITY, ctypes.byref(self._allocator)) != 0:
            raise OSError("rcutils_uint8_array_init failed")

    def take(self, pointer: int) -> tuple[bytes, bytes] | None:
        """One message of the rcl subscription at ``pointer``: (CDR bytes, GID); None
        when there is none; OSError on an rcl error."""
        ret = self._take(pointer, self._buffer_ref, self._info_ref, None)
        if ret == _TAKE_FAILED:
            return None
        if ret != 0:
            raise OSError(f"rcl_take_serialized_message returned {ret}")
        data = ctypes.string_at(self._buffer.buffer, self._buffer.buffer_length)
        gid = bytes(self._info.publisher_gid.data)
        if self._buffer.buffer_capacity > _SHRINK_ABOVE:  # after a huge (hostile) message
            self._fini(self._buffer_ref)
            self._init(self._buffer_ref, _START_CAPACITY, ctypes.byref(self._allocator))
        return data, gid

    def close(self) -> None:
        self._fini(self._buffer_ref)


class CommandInbox:
    """A subscription of ``node`` that no executor spins: ``wait`` for messages, ``take``
    them with their publisher's GID (None when not attributable)."""

    def __init__(self, node, msg_type: Any, topic: str, qos: QoSProfile,
                 attribute: bool = True) -> None:
        check_is_valid_msg_type(msg_type)  # imports the type support
        self.msg_type = msg_type
        with node.handle:
            self._sub = _rclpy.Subscription(node.handle, msg_type, topic,
                                            qos.get_c_qos_profile())
        self._wait_set = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, node.context.handle)
        self._gid_take: _GidTake | None = None
        self.unattributable_reason = "attribute_commands is false"
        if attribute:
            try:
                self._gid_take = _GidTake()
                self.unattributable_reason = ""
            except (OSError, AttributeError) as exc:
                self.unattributable_reason = f"rcl_take_serialized_message unavailable: {exc}"

    @property
    def attributable(self) -> bool:
        """Messages come with their publisher's GID."""
        return self._gid_take is not None

    def wait(self, timeout: float) -> bool:
        """Block until a message is waiting or ``timeout`` s passed; True if one is."""
        ws = self._wait_set
        ws.clear_entities()
        ws.add_subscription(self._sub)
        ws.wait(max(0, int(timeout * 1e9)))
        return ws.is_ready("subscription", 0)

    def take(self) -> Iterator[tuple[Any, bytes | None, str | None]]:
        """Every waiting message as (message or None, publisher GID or None, error or
        None): error is the reason a message could not be deserialized or taken."""
        sub = self._sub
        while True:
            if self._gid_take is None:
                with sub:
                    got = sub.take_message(self.msg_type, False)
                if got is None:
                    return
                yield got[0], None, None
                continue
            with sub:
                try:
                    got = self._gid_take.take(sub.pointer)
                except OSError as exc:
                    yield None, None, str(exc)
                    return
            if got is None:
                return
            data, gid = got
            try:
                msg = deserialize_message(data, self.msg_type)
            except Exception as exc:  # malformed CDR: refused, never raised
                yield None, gid, f"not a {self.msg_type.__name__}: {exc}"
                continue
            yield msg, gid, None

    def publisher_count(self) -> int:
        with self._sub:
            return self._sub.get_publisher_count()

    def close(self) -> None:
        """Destroy the subscription (before its node)."""
        if self._gid_take is not None:
            self._gid_take.close()
            self._gid_take = None
        self._wait_set.destroy_when_not_in_use()
        self._sub.destroy_when_not_in_use()


class InboxWaiter:
    """Waits on several :class:`CommandInbox` at once (one rcl wait set): the commands
    of every robot of a simulator."""

    def __init__(self, inboxes: list[CommandInbox], context) -> None:
        self._inboxes = list(inboxes)
        self._wait_set = _rclpy.WaitSet(len(self._inboxes), 0, 0, 0, 0, 0, context.handle)

    def wait(self, timeout: float) -> bool:
        """Block until a message waits in any inbox or ``timeout`` s passed; True if one
        does."""
        if len(self._inboxes) == 1:
            return self._inboxes[0].wait(timeout)
        ws = self._wait_set
        ws.clear_entities()
        for inbox in self._inboxes:
            ws.add_subscription(inbox._sub)
        ws.wait(max(0, int(timeout * 1e9)))
        return any(ws.is_ready("subscription", i) for i in range(len(self._inboxes)))

    def close(self) -> None:
        self._wait_set.destroy_when_not_in_use()
