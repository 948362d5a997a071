"""The battery's cases, in table order: name, group, duration [s], description (what is
done and what passes), script of events, judge with its thresholds, config changes.
Generated families (speeds x yaw rates, push directions, payload signs, seeds, box sizes)
are a loop over their parameters. Times that depend on the robot (when the speed ramp
ends, the paper scenario's) are asked from the project's config files and URDF."""

from __future__ import annotations

import fnmatch
import functools
from typing import Sequence

from wheelleg_common.scenario import Scenario
from wheelleg_description.files import urdf_path
from wheelleg_description.robot_model import RobotModel
from wheelleg_eval.battery.box_setup import BOX_LEAD, BOX_SPEEDS, PlaceBox
from wheelleg_eval.battery.case import Case
from wheelleg_eval.battery.events import SETTLE, Event, Jump, Payload, Push, Velocity
from wheelleg_eval.battery.judges import (BoxClearance, Clearance, Friction, JumpAttitude,
                                          LandingSpeed, PushRecovery, RepeatedJumps, Turning)
from wheelleg_eval.battery.latency import Lateness
from wheelleg_eval.battery.planner_queries import new_planner, ramp_time
from wheelleg_eval.in_process_loop import LoopConfig, load_scenario

#: Turning: forward speeds [m/s] x yaw rates [rad/s].
TURN_SPEEDS = (0.0, 1.0, 2.0)
TURN_YAW_RATES = (0.0, 0.5, 1.0)
#: Pushes while cruising: label, force [N] (world frame).
PUSHES = (("lateral_+y", (0.0, 50.0, 0.0)), ("lateral_-y", (0.0, -50.0, 0.0)),
          ("longitudinal_+x", (50.0, 0.0, 0.0)), ("longitudinal_-x", (-50.0, 0.0, 0.0)))
#: IMU noise: the noise seeds tried.
IMU_SEEDS = range(5)
#: Boxes: heights x depths [m].
BOX_HEIGHTS = (0.25, 0.30, 0.35, 0.40, 0.45)
BOX_DEPTHS = (0.1, 0.2, 0.3)
#: Jumps from standstill: wheel clearances H_pt [m].
STANDSTILL_HEIGHTS = (0.25, 0.35)


def paper_script() -> tuple[tuple[Event, ...], float]:
    """config/scenario.yaml as a script and its duration [s] (the paper's §4.1:
    0 -> 2 m/s, 0.45 m jumps at 3.35, 5.85 s)."""
    s: Scenario = load_scenario()
    script: list[Event] = [Velocity(t, v) for t, v in zip(s.speed_command_times,
                                                          s.speed_commands)]
    script += [Jump(t, h) for t, h in zip(s.jump_times, s.jump_clearances)]
    return tuple(script), s.duration


def _turning(config: LoopConfig) -> list[Case]:
    cases = []
    for speed in TURN_SPEEDS:
        for yaw_rate in TURN_YAW_RATES:
            duration = max(ramp_time(speed, config), 1.0) + 2.0 + SETTLE
            cases.append(Case(
                f"turn_v{speed:g}_w{yaw_rate:g}", "turning",
                f"cmd_vel {speed:g} m/s, {yaw_rate:g} rad/s at t = 0 for {duration:.1f} s. "
                "Pass: no fall; steady yaw rate (ground truth about world z, mean of the "
                "last 1.5 s) within 10 % of the planner's reference (the command, or what "
                "the planner clamped it to, e.g. for lateral acceleration, and then with "
                "the clamp's reason given), at least +-0.02 rad/s for 0 rad/s; the legs do "
                "not scissor: |x_right_axle - x_left_axle| in the torso frame < 5 cm.",
                duration, (Velocity(0.0, speed, yaw_rate),),
                Turning(speed=speed, yaw_rate=yaw_rate, steady=1.5, tolerance=0.10,
                        floor=0.02, scissor=0.05),
                fast=(speed, yaw_rate) == (1.0, 0.5)))
    return cases


def _jump_while_turning(config: LoopConfig) -> list[Case]:
    t_jump = ramp_time(1.5, config) + 1.0
    return [Case(
        "jump_turning", "jump while turning",
        f"1.5 m/s, 0.5 rad/s from t = 0; a 0.35 m jump at {t_jump:.2f} s (1 s after the "
        "speed ramp). Pass: accepted, no fall, |roll| and |pitch| < 0.3 rad from the "
        "planned touchdown to the end (ground truth; the turn's lean, atan(v w / g) = "
        "0.076 rad, included).",
        t_jump + 2.5, (Velocity(0.0, 1.5, 0.5), Jump(t_jump, 0.35)),
        JumpAttitude(jumps=1, tilt=0.3))]


def _pushes(config: LoopConfig) -> list[Case]:
    cases = []
    t_push = ramp_time(1.5, config) + 1.5
    push_text = ("Pass: no fall; roll AND pitch (ground truth) back within 0.05 rad of their "
                 "values before the push (median of the 0.5 s before) from 1 s after the "
                 "push's end to the end of the run.")
    for label, force in PUSHES:
        push = Push(t_push, force, 0.2)
        cases.append(Case(
            f"push_{label}", "pushes",
            f"Cruising at 1.5 m/s, a {force} N push (world frame, at the torso CoM) for "
            f"0.2 s from t = {t_push:.2f} s (10 N s, 0.2 m/s on the 51 kg robot). "
            + push_text,
            t_push + 0.2 + 1.0 + 1.0, (Velocity(0.0, 1.5), push),
            PushRecovery(push=push, settle=1.0, tolerance=0.05),
            fast=label == "lateral_+y"))
    t_jump = ramp_time(1.5, config) + 1.0
    push = Push(0.05, (0.0, 50.0, 0.0), 0.2, after_touchdown=1)
    cases.append(Case(
        "push_after_landing", "pushes",
        f"Cruising at 1.5 m/s, a 0.35 m jump at {t_jump:.2f} s; a (0, 50, 0) N push for "
        "0.2 s from 0.05 s after its planned touchdown (in the buffer). Pass: accepted, "
        "no fall; roll and pitch back within 0.05 rad of their values before the jump "
        "(median of the 0.5 s before the takeoff) from 1 s after the push's end.",
        t_jump + 3.0, (Velocity(0.0, 1.5), Jump(t_jump, 0.35), push),
        PushRecovery(push=push, settle=1.0, tolerance=0.05)))
    return cases


#: Payload families: (fraction of the torso's mass, offset from the torso CoM [m]).
PAYLOADS = ((0.2, (0.0, 0.0, 0.0)), (-0.2, (0.0, 0.0, 0.0)), (0.25, (0.0, 0.0, 0.0)),
            (0.25, (0.05, 0.0, 0.0)))


def _payloads(config: LoopConfig, paper: tuple[Event, ...], paper_duration: float
              ) -> list[Case]:
    cases = []
    torso_mass = RobotModel.from_urdf(urdf_path().read_text()).torso_mass
    for fraction, offset in PAYLOADS:
        mass = round(fraction * torso_mass, 3)
        tag = f"{mass:+g}kg" + (f"_x{offset[0] * 100:+g}cm" if any(offset) else "")
        payload = Payload(0.0, mass, offset)
        where = (f"{offset[0] * 100:+g} cm ahead of its CoM" if any(offset) else "at its CoM")
        common = (f"A payload of {mass:+g} kg ({fraction:+.0%} of the {torso_mass:g} kg "
                  f"torso, {where}: SimWorld.set_payload; the controller is not told, it "
                  "estimates it from the stance wheel loads) from t = 0; ")
        cases.append(Case(
            f"payload_{tag}_stand", "payload", common + "standing 4 s. Pass: no fall.",
            4.0, (payload,), Clearance(jumps=0, ratio=0.97)))
        cruise = ramp_time(2.0, config) + 3.0
        cases.append(Case(
            f"payload_{tag}_cruise", "payload",
            common + f"0 -> 2 m/s, {cruise:.1f} s. Pass: no fall.",
            cruise, (payload, Velocity(0.0, 2.0)), Clearance(jumps=0, ratio=0.97)))
        # the paper's jumps, as high as the planner flies them with this payload: its
        # knee-torque rule (the buffer's landing) is checked with the estimated mass
        planner = new_planner(config)
        planner.set_payload(mass)
        asked = [min(e.height, round(planner.highest_flyable(), 3)) if isinstance(e, Jump)
                 else None for e in paper]
        script = tuple(Jump(e.t, h) if h is not None else e for e, h in zip(paper, asked))
        heights = sorted({h for h in asked if h is not None})
        cases.append(Case(
            f"payload_{tag}_jump", "payload",
            common + "the paper scenario (config/scenario.yaml: 0 -> 2 m/s, jumps at 3.35 "
            f"and 5.85 s) with H_pt {', '.join(f'{h:g}' for h in heights)} m (0.45 m, or "
            "the highest the planner flies with the payload). Pass: both accepted, no fall, "
            "wheel clearance (ground truth: highest lowest-wheel point between the planned "
            "liftoff and touchdown) >= 0.97 x the asked H_pt.",
            paper_duration, (payload,) + script, Clearance(jumps=2, ratio=0.97)))
    return cases


def _imu_noise(paper: tuple[Event, ...], paper_duration: float) -> list[Case]:
    return [Case(
        f"imu_bmi088_seed{seed}", "IMU noise",
        f"The realistic IMU preset (config/sim.yaml imu_noise_model 'bmi088': Bosch "
        f"BMI088 data sheet noise, turn-on biases, bias walk, a 1 s AHRS), noise_seed "
        f"{seed}, on the paper scenario. Pass: no fall (clearances reported).",
        paper_duration, paper, Clearance(jumps=2, ratio=0.0),
        sim=(("imu_noise_model", "bmi088"), ("noise_seed", seed)),
        fast=seed == 0) for seed in IMU_SEEDS]


def _friction(paper: tuple[Event, ...], paper_duration: float) -> list[Case]:
    return [
        Case("friction_0.5", "low friction",
             "ground_friction 0.5 in the world AND in the controller (ControllerConfig."
             "ground_friction: its QP's friction cone), the paper scenario. Pass: no fall.",
             paper_duration, paper, Friction(jumps=2),
             sim=(("ground_friction", 0.5),), controller=(("ground_friction", 0.5),),
             fast=True),
        Case("friction_0.5_world_only", "low friction",
             "ground_friction 0.5 in the world only (the controller not told: its default, "
             "the world's usual 1.0), the paper scenario. Reported. Pass: no fall.",
             paper_duration, paper, Friction(jumps=2), sim=(("ground_friction", 0.5),)),
    ]


def _latency(paper: tuple[Event, ...], paper_duration: float) -> list[Case]:
    return [
        Case("latency_1tick", "latency",
             "The torques computed at tick k are applied at tick k + 1 (2 ms later: a proxy "
             "around loop.controller), the paper scenario. Pass: no fall (clearances "
             "reported).",
             paper_duration, paper, Clearance(jumps=2, ratio=0.0), latency_ticks=1,
             fast=True),
        Case("late_commands", "latency",
             "A free-running graph on a machine too slow for the 2 ms period (LateCommands "
             "around loop.controller): each state costs the controller 1.4 ms + an "
             "exponential 0.6 ms (seed 1), it skips the states it has no time for, and each "
             "period the newest command that has arrived applies: 45 % of the periods "
             "fresh, commands up to 5 periods old (measured over DDS with start.sh "
             "--free-running on a busy 2-core machine: 52-80 % fresh, up to 6), the paper "
             "scenario. Pass: no fall (clearances reported).",
             paper_duration, paper, Clearance(jumps=2, ratio=0.0),
             late_commands=Lateness(base=1.4e-3, tail=0.6e-3, seed=1), fast=True),
    ]


def _boxes() -> list[Case]:
    speeds = ", ".join(f"{v:g}" for v in BOX_SPEEDS)
    return [Case(
        f"box_h{height:.2f}_d{depth:.1f}", "boxes",
        f"A box {height:.2f} m high, {depth:.1f} m deep, 1 m wide, its near edge "
        f"{BOX_LEAD:g} m ahead of the wheels when the jump is commanded, "
        f"{SETTLE:g} s after the speed ramp; a jump timed by the planner "
        "(has_distance, the distance from ground truth) at the slowest of "
        f"{speeds} m/s the planner accepts (asked "
        "beforehand on a planner of its own; the slower speeds' rejections noted; "
        "none: 'rejected'). Pass: no fall, the lowest wheel point over the box "
        "(ground truth, the disc's geometry within R of the edges) >= 3 cm above "
        "its top, no contact (normal force > 0 or penetration) between the robot "
        "and the box.",
        0.0, (), BoxClearance(margin=0.03), prepare=PlaceBox(height=height, depth=depth),
        fast=(height, depth) == (0.30, 0.1))
        for height in BOX_HEIGHTS for depth in BOX_DEPTHS]


def _repeated_jumps(config: LoopConfig) -> list[Case]:
    first = ramp_time(1.5, config) + SETTLE
    jumps = tuple(Jump(first + 1.5 * i, 0.35) for i in range(10))
    judge = RepeatedJumps(jumps=10, spacing=1.5, ratio=1.5, roll_floor=0.01,
                          drift_floor=0.01)
    return [
        Case("jumps_10x0.35", "repeated jumps",
             f"Cruising at 1.5 m/s, ten 0.35 m jumps 1.5 s apart from t = {first:.2f} s. "
             "Pass: all accepted, no fall; left/right asymmetry not growing: per jump "
             "(takeoff + 1.5 s) the peak |roll| and the |lateral drift| (ground truth), "
             "mean of the last 3 <= 1.5 x mean of the first 3 + 10 mrad / + 10 mm.",
             jumps[-1].t + 2.0, (Velocity(0.0, 1.5),) + jumps, judge),
        Case("jumps_10x0.35_asymmetric", "repeated jumps",
             "As jumps_10x0.35 with a left/right asymmetry the controller is not told of: "
             "1 kg 0.1 m left of the torso CoM (SimWorld.set_payload; the world is "
             "otherwise exactly symmetric, so round-off alone seeds nothing measurable). "
             "Pass: as jumps_10x0.35.",
             jumps[-1].t + 2.0,
             (Payload(0.0, 1.0, (0.0, 0.1, 0.0)), Velocity(0.0, 1.5)) + jumps, judge),
    ]


def _jumps_from_standstill() -> list[Case]:
    landing = ("Pass: accepted, no fall, |speed - reference| <= 0.2 m/s (ground-truth "
               "speed along the heading) from 1 s after the planned touchdown to the end.")
    judge = LandingSpeed(after=1.0, tolerance=0.2)
    cases = [Case(f"jump_standstill_{height:.2f}", "jump from standstill",
                  f"Standing (0 m/s), a {height:.2f} m jump at t = 1 s. " + landing,
                  4.0, (Jump(1.0, height),), judge) for height in STANDSTILL_HEIGHTS]
    cases.append(Case(
        "jump_in_ramp_0.35", "jump from standstill",
        "0 -> 2 m/s from t = 0, a 0.35 m jump at t = 1.5 s (in the ramp; the planner holds "
        "the ramp while a jump is planned or under way). " + landing,
        6.0, (Velocity(0.0, 2.0), Jump(1.5, 0.35)), judge))
    return cases


@functools.lru_cache(maxsize=1)
def all_cases() -> tuple[Case, ...]:
    """The battery, in table order (built from the project's config files and URDF)."""
    config = LoopConfig.from_files()
    paper, paper_duration = paper_script()
    cases = (_turning(config) + _jump_while_turning(config) + _pushes(config)
             + _payloads(config, paper, paper_duration) + _imu_noise(paper, paper_duration)
             + _friction(paper, paper_duration) + _latency(paper, paper_duration)
             + _boxes() + _repeated_jumps(config) + _jumps_from_standstill())
    names = [c.name for c in cases]
    if len(names) != len(set(names)):
        raise ValueError("case names must be unique")
    return tuple(cases)


def fast_cases() -> tuple[Case, ...]:
    """The subset of the test suite: a turn, a push, IMU noise (seed 0), low friction,
    latency, a box."""
    return tuple(c for c in all_cases() if c.fast)


def case_named(name: str) -> Case:
    """The case called ``name``; KeyError if there is none."""
    return {c.name: c for c in all_cases()}[name]


def select(patterns: Sequence[str] = (), fast: bool = False) -> list[Case]:
    """Cases whose name matches any of ``patterns`` (fnmatch: 'box_*'), all if none; only
    the fast subset with ``fast``. ValueError for a pattern that matches nothing."""
    pool = fast_cases() if fast else all_cases()
    if not patterns:
        return list(pool)
    chosen = []
    for pattern in patterns:
        matched = [c for c in pool if fnmatch.fnmatchcase(c.name, pattern)]
        if not matched:
            raise ValueError(f"no case matches {pattern!r}"
                             + (" in the fast subset" if fast else ""))
        chosen += [c for c in matched if c not in chosen]
    return [c for c in pool if c in chosen]
