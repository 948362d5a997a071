"""Metrics of a recorded run (paper §4.1 numbers beside ours), from its bag.

    python -m wheelleg_eval.metrics_report BAG [--ns robot2] [--json OUT.json]

Uses ground_truth/odom (torso height, pitch, forward speed), joint_states (applied
efforts, wheel heights), wbc/status (the controller's tick and, in its ``reference``
field, the reference it tracked at that tick: phase, torso height, forward speed; bags
recorded before that field existed fall back to the body_reference topic), jump_status
and the simulator's last diagnostics message (deadline totals: the robot's own
diagnostics, else the root ``/diagnostics``); prints the table of
:func:`wheelleg_eval.metrics.format_table`, then a line ``recording gaps: ...``
(ticks missing from the per-tick topics, messages lost: :mod:`wheelleg_bag.gaps`), and
optionally writes the JSON (with ``recording_gaps``: the line, ``ticks_missing``,
``messages_lost``).

Robots (:mod:`wheelleg_bag.robots`): every topic is the robot's own,
``<namespace>/<name>``. ``--ns robot2`` scores the robot in ``/robot2`` (its gaps line:
its topics and the global ones). Without ``--ns`` a bag of one robot is scored as it is;
a bag of several robots gets one table per robot, each headed ``robot /robot1``, with
its own gaps line, and the JSON ``{"robots": {"/robot1": {<the one-robot layout>}, ...},
"recording_gaps": {<the whole bag>}}``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import re
import sys
from pathlib import Path

import numpy as np

from wheelleg_bag import robots
from wheelleg_eval import series
from wheelleg_bag.gaps import GapReport, bag_gaps
from wheelleg_bag.reader import Bag, BagError
from wheelleg_description.robot_model import RobotModel
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_eval.metrics import Metrics, RunSeries, compute_metrics, fall_height, format_table


def _on(t_target: np.ndarray, s: series.Series, name: str, fill: float = np.nan) -> np.ndarray:
    """Column ``name`` of ``s`` at the stamps ``t_target`` (exact stamp match, else fill)."""
    index = {round(t * 1e9): i for i, t in enumerate(s.t)}
    values = s[name]
    return np.array([values[index[k]] if (k := round(t * 1e9)) in index else fill
                     for t in t_target], dtype=float)


def accepted_jump_heights(bag: Bag, ns: str | None = None) -> list[float]:
    """H_pt of every accepted jump (jump_status EVENT_ACCEPTED) of the robot, in order."""
    topic = series.find_topic(bag, "jump_status", ns)
    if topic is None:
        return []
    return [m.obstacle_height for _, _, m in bag.decoded([topic]) if m.event == 0 and m.accepted]


def rejected_jumps(bag: Bag, ns: str | None = None) -> list[list]:
    """[stamp [s], reason] of every jump the planner rejected (jump_status
    EVENT_REJECTED) of the robot, in order."""
    topic = series.find_topic(bag, "jump_status", ns)
    if topic is None:
        return []
    return [[m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, m.reason]
            for _, _, m in bag.decoded([topic]) if m.event == 1]


def tracked_reference(bag: Bag, ns: str | None = None) -> series.Series | None:
    """The reference each controller tick tracked (``wbc/status`` ``reference``, stamped
    with the tick): phase, torso_height [m], forward_speed [m/s]. For a bag recorded
    before WbcStatus had that field: the ``body_reference`` topic."""
    try:
        return series._load(bag, series.WBC, lambda m: {
            "phase": m.reference.phase, "torso_height": m.reference.torso_height,
            "forward_speed": m.reference.forward_speed,
        }, keep=series.tick_status(), ns=ns)
    except AttributeError:  # an older WbcStatus without `reference`
        return series.body_reference(bag, ns)


#: Deadline totals of the simulator's diagnostics that go into the metrics.
DEADLINE_KEYS = ("periods", "fresh", "late", "safe", "fresh_ratio", "command_age_median",
                 "command_age_max", "overruns", "real_time_factor")


def deadline_totals(bag: Bag, ns: str | None = None) -> dict[str, float] | None:
    """The deadline totals of the simulator's last diagnostics message, None if the bag
    has none (or the simulator predates the deadline accounting). Read from the robot's
    own ``diagnostics``, else from the root ``/diagnostics`` (one simulator for several
    robots); of several simulator statuses in a message, the one whose name holds the
    robot's namespace comes first."""
    chosen = series.namespace(bag, ns)
    topics = [t for t in dict.fromkeys((robots.join(chosen, "diagnostics"),
                                        robots.join(robots.ROOT, "diagnostics")))
              if t in bag.topics]
    last = None
    for topic in topics:
        for _, _, msg in bag.decoded([topic]):
            found = [status for status in msg.status if status.hardware_id == "wheelleg_sim"
                     and any(kv.key == "periods" for kv in status.values)]
            found.sort(key=lambda status: not _names(status.name, chosen))
            if found:
                last = {kv.key: kv.value for kv in found[0].values}
        if last is not None:
            break
    if last is None:
        return None
    out: dict[str, float] = {}
    for key in DEADLINE_KEYS:
        try:
            value = float(last[key])
        except (KeyError, ValueError):
            continue
        out[key] = int(value) if value.is_integer() and key not in (
            "fresh_ratio", "real_time_factor") else (None if math.isnan(value) else value)
    return out


def _names(text: str, ns: str) -> bool:
    """``text`` (a status name) names the robot namespace ``ns`` (not the root)."""
    return ns != robots.ROOT and re.search(re.escape(ns) + r"(?![A-Za-z0-9_])", text) is not None


def bag_metrics(path: Path, ns: str | None = None) -> Metrics:
    """Metrics of the robot in namespace ``ns`` (None: the bag's only robot) of the bag
    at ``path``; BagError if a needed topic is missing (NamespaceError: see
    :func:`wheelleg_bag.robots.choose_namespace`)."""
    with Bag(path) as bag:
        ns = series.namespace(bag, ns)
        odom, joints = series.odometry(bag, ns), series.joint_states(bag, ns)
        ref, wbc = tracked_reference(bag, ns), series.wbc_status(bag, ns)
        urdf = series.robot_description(bag, ns)
        missing = [name for name, s in (("ground_truth/odom", odom), ("joint_states", joints),
                                        ("wbc/status", wbc), ("wbc/status reference", ref),
                                        ("robot_description", urdf)) if s is None]
        if missing:
            where = "" if ns == robots.ROOT else f" of {ns}"
            raise BagError(f"{path}: no {', '.join(missing)}{where} in the bag: cannot score "
                           "the run")
        heights = accepted_jump_heights(bag, ns)
        rejected = rejected_jumps(bag, ns)
        deadline = deadline_totals(bag, ns)
    geometry = RobotModel.from_urdf(urdf)
    wheels = series.wheel_heights(odom, joints, geometry)
    t = np.unique(wheels.t)  # stamps with odometry and a joint state: one per tick
    qp_time = _on(t, wbc, "qp_solve_time")
    mode = _on(t, wbc, "phase", fill=-1)
    run = RunSeries(
        t=t, z=_on(t, odom, "z"), speed=_on(t, odom, "forward_speed"),
        pitch=_on(t, odom, "pitch"), ref_phase=_on(t, ref, "phase", fill=-1),
        ref_height=_on(t, ref, "torso_height"), ref_speed=_on(t, ref, "forward_speed"),
        mode=mode, wheel_bottom=np.minimum(_on(t, wheels, "left"), _on(t, wheels, "right")),
        efforts=np.column_stack([_on(t, joints, f"{n}.effort") for n in JOINT_NAMES]),
        fz=_on(t, wbc, "Fz"),  # wbc/status carries F_z with the gravity support
        qp_time=np.where(qp_time > 0, qp_time, np.nan),
        qp_ok=_on(t, wbc, "qp_status", fill=0) == 0,
    )
    keep = (run.mode >= 0) & (run.ref_phase >= 0)  # ticks the controller and planner saw
    run = RunSeries(**{k: v[keep] for k, v in run.__dict__.items()})
    metrics = compute_metrics(run, heights, np.asarray(geometry.effort_limits),
                              fall_height(geometry))  # relative to the bag's robot
    # The controller reports at status_rate (100 Hz), the simulator every tick: the peak
    # torques come from every joint state of the scored span, not only the reported ticks.
    end = metrics.fall_time if metrics.fall_time is not None else run.t[-1]
    span = (joints.t >= run.t[0]) & (joints.t <= end)
    peaks = {n: float(np.nanmax(np.abs(joints[f"{n}.effort"][span]))) for n in JOINT_NAMES}
    return dataclasses.replace(metrics, deadline=deadline, peak_torques=peaks,
                               jumps_rejected=rejected)


def main(argv: list[str] | None = None) -> int:
    """Entry point; exit 1 if a robot fell, 2 on a bag problem."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag", type=Path, help="bag folder (or its .mcap file)")
    parser.add_argument("--ns", help="the robot's namespace (e.g. robot2); default: the "
                        "bag's only robot, or every robot of the bag, one table each")
    parser.add_argument("--json", type=Path, help="also write the metrics as JSON here")
    args = parser.parse_args(argv)
    try:
        with Bag(args.bag) as bag:
            names = list(bag.topics)
            gaps = bag_gaps(bag)
        every = robots.robot_namespaces(names)
        chosen = ([robots.choose_namespace(names, args.ns)]
                  if args.ns or len(every) <= 1 else every)
    except (BagError, OSError) as exc:
        print(f"metrics: {exc}", file=sys.stderr)
        return 2
    if len(chosen) == 1 and not args.ns:  # one robot: as it always was
        return _single(args, chosen[0], gaps)
    if len(chosen) == 1:
        return _single(args, chosen[0], gaps.select(robots.scope_topics(names, chosen[0])))
    status, entries = 0, {}
    for i, ns in enumerate(chosen):
        print(("\n" if i else "") + f"robot {ns}")
        own = gaps.select(robots.scope_topics(names, ns))
        try:
            metrics = bag_metrics(args.bag, ns)
        except (BagError, OSError) as exc:
            print(f"metrics: {exc}", file=sys.stderr)
            status = 2
            continue
        print(format_table(metrics))
        print(f"recording gaps: {own.summary()}")
        entries[ns] = json.loads(_with_gaps(metrics.to_json(), own))
        if metrics.fell and status == 0:
            status = 1
    if args.json is not None:
        args.json.write_text(json.dumps(
            {"robots": entries, "recording_gaps": _gaps_json(gaps)}, indent=2))
        print(f"metrics of {len(entries)} robots written to {args.json}")
    return status


def _single(args: argparse.Namespace, ns: str, gaps: GapReport) -> int:
    """One robot's table, gaps line and JSON (the layout start.sh writes)."""
    try:
        metrics = bag_metrics(args.bag, ns)
    except (BagError, OSError) as exc:
        print(f"metrics: {exc}", file=sys.stderr)
        return 2
    if args.ns:
        print(f"robot {ns}")
    print(format_table(metrics))
    print(f"recording gaps: {gaps.summary()}")
    if args.json is not None:
        args.json.write_text(_with_gaps(metrics.to_json(), gaps))
        print(f"metrics written to {args.json}")
    return 1 if metrics.fell else 0


def _with_gaps(metrics_json: str, gaps: GapReport) -> str:
    """The metrics' JSON with the recording's gaps added."""
    data = json.loads(metrics_json)
    data["recording_gaps"] = _gaps_json(gaps)
    return json.dumps(data, indent=2)


def _gaps_json(gaps: GapReport) -> dict:
    return {"summary": gaps.summary(), "ticks_missing": gaps.ticks_missing,
            "messages_lost": gaps.lost, "clean": gaps.clean}


if __name__ == "__main__":
    sys.exit(main())
