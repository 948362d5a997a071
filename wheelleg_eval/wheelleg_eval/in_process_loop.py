"""The whole system in one process, without DDS: simulator core + planner core +
estimator + whole-body controller, stepped in lockstep at the control rate.

Deterministic (same inputs, same trajectory) and fast: used by tests, sweeps and
benchmarks. It runs the same cores in the same order as the lockstep node graph:
at tick k (sim time t_k) the scenario's commands due by t_k reach the planner (the
graph's scenario player stamps its jumps with their due time, and its first speed
command comes before sim time starts), the simulator's state of t_k and the planner's
reference plan sampled at t_k (what the controller node does with its copy of
body_plan: the same piecewise cubics, so the same numbers) go to the controller, and
its torques drive the world for one control period.
"""

from __future__ import annotations

import dataclasses
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from wheelleg_common.params import dataclass_from_params, read_params_file, read_project_params
from wheelleg_common.reference import BodyReferenceSample
from wheelleg_common.rotations import quat_to_rpy
from wheelleg_common.scenario import Scenario
from wheelleg_common.settings import SharedSettings, shared_settings
from wheelleg_control.controller_parameters import (  # noqa: F401 (the loop's API)
    load_controller_config, load_derived_controller)
from wheelleg_control.estimator import Measurements
from wheelleg_control.whole_body_controller import ControlOutput, ControllerConfig, WholeBodyController
from wheelleg_description.files import urdf_path
from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.config import PlannerConfig
from wheelleg_planner.parameters import load_planner_config
from wheelleg_planner.planner import JumpPlanner, JumpRequest
from wheelleg_sim.world import SimConfig, SimState, SimWorld


def load_scenario(path: Path | None = None) -> Scenario:
    """``scenario.*`` of config/scenario.yaml (or ``path``)."""
    params = read_params_file(path, "scenario") if path else read_project_params("scenario")
    return dataclass_from_params(Scenario, params, prefix="scenario.",
                                 source=str(path or "config/scenario.yaml"))


def control_rate_from_sim_yaml() -> float:
    """The control rate [Hz] of config/sim.yaml (the simulator node's ``control_rate``)."""
    return float(read_project_params("simulator")["control_rate"])


@dataclass
class Trace:
    """Per-tick record of a run (lists while running; see :meth:`arrays`)."""

    columns: dict[str, list] = field(default_factory=dict)
    events: list[tuple[float, str, str]] = field(default_factory=list)  # (t, kind, text)

    def add(self, **values) -> None:
        for key, value in values.items():
            self.columns.setdefault(key, []).append(value)

    def arrays(self) -> dict[str, np.ndarray]:
        """Every column as a numpy array (rows = ticks)."""
        return {key: np.asarray(values) for key, values in self.columns.items()}


@dataclass(frozen=True)
class LoopConfig:
    """Everything the loop needs; :meth:`from_files` reads the project's config files."""

    sim: SimConfig
    planner: PlannerConfig
    controller: ControllerConfig
    control_rate: float  # [Hz]
    urdf: Path

    @classmethod
    def from_files(cls, urdf: str | os.PathLike | None = None,
                   settings: SharedSettings | None = None) -> LoopConfig:
        """The project's files (config/robot.yaml, sim.yaml, planner.yaml,
        controller.yaml) derived for the robot of the URDF file ``urdf`` (default: the
        package's wheelleg.urdf): its planner and controller parameters and its start pose
        (the envelope's stand height, the axles under the CoM); ``settings`` in place of
        the shared file's if given."""
        urdf = Path(urdf) if urdf is not None else urdf_path()
        sim_params = read_project_params("simulator")
        settings = settings or shared_settings(sim_params, source="config/robot.yaml")
        robot = RobotModel.from_file(urdf)
        envelope = robot.envelope(settings.envelope, settings.gravity)
        sim = SimConfig.from_params({**sim_params, "gravity": settings.gravity,
                                     "ground_friction": settings.ground_friction},
                                    source="config/sim.yaml")
        sim = dataclasses.replace(sim, initial_torso_height=envelope.stand_height,
                                  initial_wheel_x=robot.balanced_wheel_x(envelope.stand_height))
        planner = load_planner_config(urdf, settings)
        derived = load_derived_controller(robot, settings)
        return cls(sim=sim, planner=planner, controller=derived.controller,
                   control_rate=float(sim_params["control_rate"]), urdf=urdf)


class InProcessLoop:
    """One robot, one world, one planner, one controller."""

    def __init__(self, config: LoopConfig) -> None:
        self.config = config
        self.world = SimWorld(config.sim, str(config.urdf))
        self.robot = self.world.model
        self.planner = JumpPlanner(config.planner, self.robot)
        self.controller = WholeBodyController(config.controller, self.robot)
        ratio = config.sim.physics_rate / config.control_rate
        if abs(ratio - round(ratio)) > 1e-9:
            raise ValueError("physics_rate must be a whole multiple of control_rate")
        self.steps_per_tick = round(ratio)
        self.period_ns = round(1e9 / config.control_rate)

    def close(self) -> None:
        """Release the physics client."""
        self.world.close()

    def run(self, scenario: Scenario,
            on_tick: Callable[[SimState, BodyReferenceSample, ControlOutput], None] | None = None,
            ) -> Trace:
        """Play ``scenario`` from the world's start; returns the trace of every tick."""
        trace = Trace()
        events = scenario.events()
        ticks = round(scenario.duration * 1e9 / self.period_ns)
        next_event = 0
        for k in range(ticks):
            t = k * self.period_ns * 1e-9
            while next_event < len(events) and events[next_event][0] <= t + 1e-12:
                self._apply_event(events[next_event], t, trace)
                next_event += 1
            state = self.world.state()
            self.planner.sample(t)  # advances the planner's phases to t
            reference = self.planner.reference.sample(t)  # as the controller node samples
            for change in self.planner.poll_phase_changes():
                trace.events.append((change.time, "phase", change.phase.name.lower()))
            start = time.perf_counter()
            out = self.controller.update(measurements(state, t), reference)
            tick_cost = time.perf_counter() - start
            self.planner.set_payload(out.payload_mass)  # as the planner's payload_estimate
            self.world.apply_torques(out.torques)
            self.world.step(self.steps_per_tick)
            record(trace, t, state, reference, out, tick_cost)
            if on_tick is not None:
                on_tick(state, reference, out)
        return trace

    def _apply_event(self, event: tuple[float, str, float], t: float, trace: Trace) -> None:
        _, kind, value = event
        if kind == "speed":
            decision = self.planner.set_velocity_command(value, 0.0, t)
            trace.events.append((t, "speed", f"{value:g} m/s: {decision.reason or 'ok'}"))
        else:
            # the scenario's jumps are wheel clearances H_pt (no obstacle given)
            decision = self.planner.request_jump(
                JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=value), t)
            verdict = "accepted" if decision.accepted else "rejected"
            trace.events.append((t, "jump", f"H_pt {value:g} m {verdict}: {decision.reason}"))


def measurements(state: SimState, t: float) -> Measurements:
    """What joint_states and imu/data would carry for ``state``, at sim time ``t``."""
    return Measurements(
        time=t, q=state.q, dq=state.dq, tau=state.tau, orientation=state.imu_orientation,
        angular_velocity=state.imu_angular_velocity, specific_force=state.imu_linear_acceleration,
    )


def record(trace: Trace, t: float, s: SimState, ref: BodyReferenceSample, out: ControlOutput,
           tick_cost: float) -> None:
    """Append one tick: ground truth, reference, estimate, controller outputs."""
    roll, pitch, yaw = quat_to_rpy(s.base_orientation)
    heading = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    e = out.estimate
    qp = out.qp
    trace.add(
        t=t, x=s.base_position[0], y=s.base_position[1], z=s.base_position[2],
        roll=roll, pitch=pitch, yaw=yaw,
        speed=float(heading @ s.base_linear_velocity), vz=s.base_linear_velocity[2],
        pitch_rate=s.base_angular_velocity[1],
        axle_z_min=float(np.min(s.wheel_centers[:, 2])),
        contact_force=s.wheel_contact_force.copy(),
        ref_phase=int(ref.phase), ref_height=ref.torso_height, ref_speed=ref.forward_speed,
        ref_wheel_z=ref.wheel_z, ref_pitch=ref.pitch,
        mode=int(out.mode), est_height=e.height, est_speed=e.forward_speed, est_pitch=e.pitch,
        est_vz=e.vertical_velocity, est_contact=np.array(e.contact), wheel_load=e.wheel_load.copy(),
        lean=e.lean, torques=out.torques.copy(), applied=s.tau.copy(),
        virtual_wrench=out.virtual_wrench.copy(), leg_wrenches=out.leg_wrenches.copy(),
        qp_ok=qp.ok if qp is not None else True,
        qp_time=qp.solve_time if qp is not None else np.nan,
        qp_iterations=qp.iterations if qp is not None else 0,
        saturated=out.saturated, tick_cost=tick_cost,
    )
