"""Where the robot description (URDF) of wheelleg lives."""

from __future__ import annotations

from pathlib import Path


def urdf_path() -> Path:
    """The wheelleg URDF: the source tree's copy if present, else the installed one."""
    source = Path(__file__).resolve().parents[1] / "urdf" / "wheelleg.urdf"
    if source.exists():
        return source
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory("wheelleg_description")) / "urdf" / "wheelleg.urdf"
