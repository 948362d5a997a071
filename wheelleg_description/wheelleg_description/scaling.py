"""Scaled and modified copies of a wheeled-biped URDF (tests, sweeps, end-to-end runs).

:func:`scale_urdf` makes the geometrically similar robot of scale ``s``, with the
dynamics scaled so that it is *dynamically similar* under the same gravity (Froude
scaling): lengths x s, masses x s^3 (same density), inertias x s^5, effort limits
x s^4 (torque ~ m g L), velocity limits x s^-1/2 (time ~ sqrt(L / g)); joint angle
limits unchanged. Optional non-uniform changes on top: the torso's mass (and inertia)
times a factor, the thighs or shanks longer or shorter (rods: CoM mid-link, inertia
about the transverse axes ~ L^2, mass unchanged).

Command line: ``python -m wheelleg_description.scaling S [--torso-mass K] [--thigh A]
[--shank B] [-o OUT]`` (from the package URDF, to stdout or OUT).
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from wheelleg_common.joints import LEG_SIDES


def _scale_vector(text: str | None, factor: float) -> str:
    values = [float(v) * factor for v in (text or "0 0 0").split()]
    return " ".join(repr(v) for v in values)


def _scale_attribute(element: ET.Element, name: str, factor: float) -> None:
    if element.get(name) is not None:
        element.set(name, repr(float(element.get(name)) * factor))


def scale_urdf(text: str, s: float, torso_mass: float = 1.0, thigh: float = 1.0,
               shank: float = 1.0) -> str:
    """The URDF ``text`` scaled by ``s`` (see the module docstring), then the torso's mass
    and inertia x ``torso_mass``, the thighs' length x ``thigh``, the shanks' x ``shank``.

    ValueError if a factor is not > 0."""
    for name, value in (("s", s), ("torso_mass", torso_mass), ("thigh", thigh),
                        ("shank", shank)):
        if not value > 0.0:
            raise ValueError(f"{name} must be > 0, got {value}")
    root = ET.fromstring(text)
    for origin in root.iter("origin"):
        origin.set("xyz", _scale_vector(origin.get("xyz"), s))
    for box in root.iter("box"):
        box.set("size", _scale_vector(box.get("size"), s))
    for shape in list(root.iter("cylinder")) + list(root.iter("sphere")):
        _scale_attribute(shape, "radius", s)
        _scale_attribute(shape, "length", s)
    for mass in root.iter("mass"):
        _scale_attribute(mass, "value", s ** 3)
    for inertia in root.iter("inertia"):
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            _scale_attribute(inertia, key, s ** 5)
    for limit in root.iter("limit"):
        _scale_attribute(limit, "effort", s ** 4)
        _scale_attribute(limit, "velocity", s ** -0.5)
    links = {link.get("name"): link for link in root.iter("link")}
    joints = {joint.get("name"): joint for joint in root.iter("joint")}
    if torso_mass != 1.0:
        base = links["base_link"]
        _scale_attribute(base.find("inertial/mass"), "value", torso_mass)
        inertia = base.find("inertial/inertia")
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            _scale_attribute(inertia, key, torso_mass)
    for side in LEG_SIDES:
        for segment, factor, end_joint in (("thigh", thigh, "knee"), ("shank", shank, "wheel")):
            if factor == 1.0:
                continue
            link = links[f"{side}_{segment}"]
            for origin in link.iter("origin"):
                origin.set("xyz", _scale_vector(origin.get("xyz"), factor))
            for box in link.iter("box"):
                x, y, z = (float(v) for v in box.get("size").split())
                box.set("size", f"{x!r} {y!r} {z * factor!r}")
            inertia = link.find("inertial/inertia")
            for key in ("ixx", "iyy"):
                _scale_attribute(inertia, key, factor ** 2)
            joint_origin = joints[f"{side}_{end_joint}"].find("origin")
            joint_origin.set("xyz", _scale_vector(joint_origin.get("xyz"), factor))
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode")


def main(argv: list[str] | None = None) -> int:
    """Write a scaled copy of a URDF (default: the package's) to stdout or ``-o``."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scale", type=float, help="length scale s")
    parser.add_argument("--urdf", type=Path, help="source URDF (default: wheelleg.urdf)")
    parser.add_argument("--torso-mass", type=float, default=1.0, help="torso mass factor")
    parser.add_argument("--thigh", type=float, default=1.0, help="thigh length factor")
    parser.add_argument("--shank", type=float, default=1.0, help="shank length factor")
    parser.add_argument("-o", "--output", type=Path, help="output file (default: stdout)")
    args = parser.parse_args(argv)
    if args.urdf is None:
        from wheelleg_description.files import urdf_path

        args.urdf = urdf_path()
    try:
        text = scale_urdf(args.urdf.read_text(), args.scale, args.torso_mass, args.thigh,
                          args.shank)
    except (OSError, ValueError, ET.ParseError) as exc:
        print(f"scale_urdf: {exc}", file=sys.stderr)
        return 2
    if args.output is None:
        sys.stdout.write(text)
    else:
        args.output.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
