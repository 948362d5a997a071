"""Message definitions and type hashes of installed ROS 2 interfaces, without rclpy.

The full definition is built as rosbag2 does for its ``ros2msg`` MCAP schemas: the
type's ``.msg`` text, then each dependency not yet written (depth first, names sorted),
preceded by a line of 80 ``=`` and ``MSG: <type as written in the field>``. The type
hash is the RIHS01 string that rosidl installs in ``share/<pkg>/msg/<Type>.json``.
Interfaces are looked up under every prefix of ``$AMENT_PREFIX_PATH`` and the running
Python's prefix (the project venv is an ament prefix).
"""

from __future__ import annotations

import json
import os
import re
import sys
from functools import lru_cache
from pathlib import Path

SEPARATOR = "=" * 80

# A field's type at the start of a line ("pkg/Type" in "pkg/Type[] name"), as rosbag2
# finds dependencies in a .msg text.
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_PRIMITIVES = frozenset(
    "bool byte char float32 float64 int8 uint8 int16 uint16 int32 uint32 int64 uint64 "
    "string wstring".split()
)


class DefinitionNotFound(LookupError):
    """No installed .msg (or .json) file for a type."""


def split_type(type_name: str) -> tuple[str, str]:
    """(package, name) of ``pkg/msg/Type`` or ``pkg/Type`` (ValueError otherwise)."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise ValueError(f"not a message type name: '{type_name}' (expected pkg/msg/Type)")


def prefixes() -> list[Path]:
    """Install prefixes searched for ``share/<pkg>/msg`` files."""
    paths = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return paths + [Path(sys.prefix)]


def interface_file(type_name: str, suffix: str) -> Path:
    """Installed ``share/<pkg>/msg/<Type><suffix>`` of a message type."""
    package, name = split_type(type_name)
    for prefix in prefixes():
        path = prefix / "share" / package / "msg" / f"{name}{suffix}"
        if path.is_file():
            return path
    raise DefinitionNotFound(
        f"no {name}{suffix} of '{type_name}' under share/{package}/msg in "
        f"{', '.join(str(p) for p in prefixes())}"
    )


@lru_cache(maxsize=None)
def msg_text(type_name: str) -> str:
    """The installed .msg text of one type."""
    return interface_file(type_name, ".msg").read_text()


def dependencies(text: str, package: str) -> list[str]:
    """Message types that the fields of a .msg text use, sorted, as written
    (``pkg/Type``; a type without package is taken from ``package``)."""
    found = set()
    for match in _FIELD_TYPE.finditer(text):
        name = match.group(1)
        if name in _PRIMITIVES:
            continue
        found.add(name if "/" in name else f"{package}/{name}")
    return sorted(found)


@lru_cache(maxsize=None)
def full_definition(type_name: str) -> str:
    """The concatenated ``ros2msg`` definition of ``type_name`` (see module doc)."""
    seen: set[str] = set()

    def append(name: str, depth: int) -> str:
        if depth <= 0:
            raise ValueError(f"message definition of '{type_name}' nests too deep")
        text = msg_text(name)
        result = text
        for dep in dependencies(text, split_type(name)[0]):
            if dep not in seen:
                seen.add(dep)
                result += f"\n{SEPARATOR}\nMSG: {dep}\n" + append(dep, depth - 1)
        return result

    return append(type_name, 50)


@lru_cache(maxsize=None)
def type_hash(type_name: str) -> str:
    """RIHS01 type hash of a message type, from its installed .json description."""
    package, name = split_type(type_name)
    path = interface_file(type_name, ".json")
    wanted = f"{package}/msg/{name}"
    for entry in json.loads(path.read_text())["type_hashes"]:
        if entry["type_name"] == wanted:
            return entry["hash_string"]
    raise DefinitionNotFound(f"{path} has no type hash for '{wanted}'")
