"""Runs one case of a study (:class:`~.study.StudyCase`) in the in-process loop and
gives its row: the parameters, the status and every figure, flat (numbers, booleans,
short texts) so that a CSV holds them.

The case becomes a battery case (wheelleg_eval.battery: the same player, the same ground
truth) on the loop's config made from the project's files with the case's parameters
laid over them. Figures (ground truth):

- ``fall``: fell, fall_time [s], max_roll, max_pitch [rad];
- ``clearance``: jumps_asked, jumps_accepted and per jump i: jump{i}_asked (H_pt [m]),
  jump{i}_accepted, jump{i}_clearance (highest lowest-wheel point between the planned
  liftoff and touchdown [m]), jump{i}_margin (clearance - asked [m]), jump{i}_ratio,
  jump{i}_reason (the planner's, when rejected); min_clearance_ratio;
- ``tracking``: speed_error_rms, speed_error_max [m/s] (torso speed along the heading
  against the planner's reference, in stance), height_error_rms [m] (torso CoM height
  against the reference, in stance).

Status: ERROR (the case raised: ``error`` says what), FAIL (it fell, or a jump below
``clearance_ratio`` x its H_pt), REJECTED (the planner declined a jump: its reason in the
row; not a failure) or PASS. ``outcome`` for the maps: fell, rejected, short (below the
ratio, or below the asked H_pt without a ratio), cleared, error.
"""

from __future__ import annotations

import math
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

from wheelleg_common.params import overriding, read_project_params
from wheelleg_common.reference import Phase
from wheelleg_description.files import urdf_path
from wheelleg_description.scaling import scale_urdf
from wheelleg_eval.battery.case import Case
from wheelleg_eval.battery.events import SETTLE, Event, Jump, Payload, Velocity
from wheelleg_eval.battery.measures import fall_time, flight_clearance, max_abs
from wheelleg_eval.battery.planner_queries import ramp_time
from wheelleg_eval.battery.player import play
from wheelleg_eval.battery.record import Run
from wheelleg_eval.battery.results import ERROR, FAIL, PASS, REJECTED
from wheelleg_eval.in_process_loop import LoopConfig, load_scenario
from wheelleg_eval.sweep.study import JUMP_DEFAULTS, OWN_PARAMETERS, StudyCase

#: The jump scenario runs on this long after its jump is commanded [s].
JUMP_TAIL = 3.0
ROBOT_OPTIONS = {"robot.torso_mass": "torso_mass", "robot.thigh": "thigh",
                 "robot.shank": "shank"}


def _list_filled(params: dict[str, Any], name: str, value: Any) -> Any:
    """A single number given for a list parameter of the files fills the list."""
    current = params.get(name)
    if isinstance(current, (list, tuple)) and not isinstance(value, (list, tuple)):
        return [value] * len(current)
    return value


def node_overrides(parameters: dict[str, Any]) -> dict[str, Any]:
    """The case's parameters that are the nodes' (the study's own taken out), list
    parameters of the scenario filled from single numbers."""
    scenario = read_project_params("scenario")
    return {name: _list_filled(scenario, name, value) if name.startswith("scenario.")
            else value for name, value in parameters.items() if name not in OWN_PARAMETERS}


#: The nodes whose parameters a study may set (the path follower's: the path scenario).
STUDY_NODES = ("simulator", "planner", "controller", "scenario", "path_follower")


def check_names(parameters: dict[str, Any]) -> None:
    """ValueError for a node parameter that no node's files have (a typo would otherwise
    change nothing)."""
    known: set[str] = set()
    groups: set[str] = set()
    for node in STUDY_NODES:
        keys = read_project_params(node)
        known |= set(keys)
        groups |= {k.split(".", 1)[0] for k in keys if "." in k}
    for name in node_overrides(parameters):
        if name not in known and not ("." in name and name.split(".", 1)[0] in groups):
            raise ValueError(f"unknown parameter {name}: no node's files have it "
                             "(config/*.yaml), nor is it one of the study's own")


def loop_config(parameters: dict[str, Any], folder: Path) -> LoopConfig:
    """The loop's config for the case: the robot (scaled into ``folder`` if asked), the
    project's files with the case's node parameters laid over them."""
    urdf = None
    if any(name.startswith("robot.") for name in parameters):
        scale = float(parameters.get("robot.scale", 1.0))
        options = {key: float(parameters[name]) for name, key in ROBOT_OPTIONS.items()
                   if name in parameters}
        urdf = folder / "robot.urdf"
        urdf.write_text(scale_urdf(urdf_path().read_text(), scale, **options))
    with overriding(node_overrides(parameters)):
        return LoopConfig.from_files(urdf)


def script(scenario: str, parameters: dict[str, Any], config: LoopConfig
           ) -> tuple[tuple[Event, ...], float]:
    """The case's events and duration [s]."""
    events: list[Event] = []
    if "payload.mass" in parameters or "payload.offset_x" in parameters:
        events.append(Payload(0.0, float(parameters.get("payload.mass", 0.0)),
                              (float(parameters.get("payload.offset_x", 0.0)), 0.0, 0.0)))
    if scenario == "jump":
        speed = float(parameters.get("jump.speed", JUMP_DEFAULTS["jump.speed"]))
        height = float(parameters.get("jump.wheel_clearance",
                                      JUMP_DEFAULTS["jump.wheel_clearance"]))
        t_jump = max(ramp_time(speed, config), 0.5) + SETTLE
        events += [Velocity(0.0, speed), Jump(t_jump, height)]
        return tuple(events), t_jump + JUMP_TAIL
    with overriding(node_overrides(parameters)):
        s = load_scenario()
    events += [Velocity(t, v) for t, v in zip(s.speed_command_times, s.speed_commands)]
    events += [Jump(t, h) for t, h in zip(s.jump_times, s.jump_clearances)]
    return tuple(events), s.duration


def _stance(run: Run) -> np.ndarray:
    return run.ref_phase == int(Phase.STANCE)


def figures(run: Run, case: StudyCase) -> dict[str, Any]:
    """The judges' figures of a played case (see the module's docstring)."""
    row: dict[str, Any] = {}
    fell = fall_time(run.t, run.z, run.roll, run.pitch, run.fall_height)
    row.update(fell=fell is not None, fall_time=math.nan if fell is None else fell,
               max_roll=max_abs(run.roll), max_pitch=max_abs(run.pitch))
    if "clearance" in case.judges:
        ratios = []
        row.update(jumps_asked=len(run.jumps),
                   jumps_accepted=sum(j.accepted for j in run.jumps))
        for i, jump in enumerate(run.jumps, start=1):
            got = flight_clearance(run, jump) if jump.accepted else math.nan
            h = jump.h_pt if jump.accepted else jump.asked
            row[f"jump{i}_asked"] = jump.asked
            row[f"jump{i}_accepted"] = jump.accepted
            row[f"jump{i}_clearance"] = got
            row[f"jump{i}_margin"] = got - h
            row[f"jump{i}_ratio"] = got / h if h > 0 else math.nan
            row[f"jump{i}_reason"] = "" if jump.accepted else jump.reason
            if jump.accepted:
                ratios.append(got / h if h > 0 else math.nan)
        row["min_clearance_ratio"] = min(ratios) if ratios else math.nan
    if "tracking" in case.judges:
        stance = _stance(run)
        speed = (run.speed - run.ref_speed)[stance]
        height = (run.z - run.ref_height)[stance]
        row.update(speed_error_rms=float(np.sqrt(np.mean(speed ** 2))) if speed.size
                   else math.nan, speed_error_max=max_abs(speed) if speed.size else math.nan,
                   height_error_rms=float(np.sqrt(np.mean(height ** 2))) if height.size
                   else math.nan)
    return row


def status_and_outcome(run: Run, row: dict[str, Any], case: StudyCase) -> tuple[str, str]:
    """The case's status and its outcome for the maps."""
    if row["fell"]:
        return FAIL, "fell"
    if any(not j.accepted for j in run.jumps):
        return REJECTED, "rejected"
    ratio = row.get("min_clearance_ratio", math.nan)
    if case.clearance_ratio is not None and not (ratio >= case.clearance_ratio):
        return FAIL, "short"
    if case.clearance_ratio is None and math.isfinite(ratio) and ratio < 1.0:
        return PASS, "short"
    return PASS, "cleared"


def path_figures(parameters: dict[str, Any], config: LoopConfig) -> dict[str, Any]:
    """The path scenario (wheelleg_eval.path_run) with the case's follower parameters in
    the loop ``config`` (the path file's boxes added): its row's status and figures.
    FAIL: it fell, or did not reach the goal; outcome completed, touched (a box contact),
    stopped (did not reach the goal; no fall) or fell."""
    from wheelleg_eval.path_run import path_follower_config, path_world, run_path

    with overriding(node_overrides(parameters)):
        follower = path_follower_config()
    result = run_path(follower, path_world(config))
    row: dict[str, Any] = {
        "fell": result.fell, "completed": result.completed, "end_time": result.end_time,
        "travelled": result.travelled, "cross_track_median": result.cross_track_median,
        "cross_track_max": result.cross_track_max, "box_touches": result.box_touches,
        "jumps_asked": len(result.jumps),
        "jumps_accepted": sum(": accepted" in j or " accepted (" in j for j in result.jumps)}
    for lap in result.laps:
        row[f"lap{lap.lap}_cross_track_median"] = lap.cross_track_median
        row[f"lap{lap.lap}_cross_track_max"] = lap.cross_track_max
        row[f"lap{lap.lap}_odometry_error"] = lap.odometry_error
        row[f"lap{lap.lap}_heading_error"] = lap.heading_error
    outcome = ("fell" if result.fell else "stopped" if not result.completed
               else "touched" if result.box_touches else "completed")
    row.update(status=PASS if outcome in ("completed", "touched") else FAIL,
               outcome=outcome, sim_time=result.end_time, error="")
    return row


def run_study_case(case: StudyCase) -> dict[str, Any]:
    """Play and judge ``case``; its row (an exception becomes an ERROR row that says
    where it was raised)."""
    start = time.perf_counter()
    parameters = dict(case.parameters)
    row: dict[str, Any] = {"key": case.key, "status": ERROR, "outcome": "error",
                           **parameters}
    try:
        check_names(parameters)
        if case.scenario == "path":
            with tempfile.TemporaryDirectory() as folder:
                config = loop_config(parameters, Path(folder))
                row.update(path_figures(parameters, config))
            row["wall_time"] = time.perf_counter() - start
            return row
        with tempfile.TemporaryDirectory() as folder:
            config = loop_config(parameters, Path(folder))
            events, duration = script(case.scenario, parameters, config)
            played = Case(case.key, "sweep", "", duration, events, judge=lambda run: [])
            run = play(played, config)
        measured = figures(run, case)
        status, outcome = status_and_outcome(run, measured, case)
        row.update(status=status, outcome=outcome, **measured,
                   sim_time=float(run.t[-1]) if run.t.size else 0.0, error="")
    except Exception as error:  # a case that cannot run is a row, not a crash
        where = traceback.extract_tb(error.__traceback__)[-1]
        text = " ".join(traceback.format_exception_only(type(error), error)).strip()
        row["error"] = f"{text} (raised in {Path(where.filename).name}:{where.lineno})"
    row["wall_time"] = time.perf_counter() - start
    return row
