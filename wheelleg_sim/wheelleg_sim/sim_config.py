"""The simulator node's parameters (``config/sim.yaml``) and the values derived from
them (no rclpy): the control period, the /clock period, the wall period at
real_time_factor, the world's config; the robot namespaces' check and the world's
description (the latched JSON of ``/world_description``)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

from wheelleg_common.params import flat_values, spec, unchecked
from wheelleg_common.settings import EnvelopeSettings, shared_field
from wheelleg_description.robot_model import RobotModel
from wheelleg_sim.command_gate import DeadlineConfig, GateConfig
from wheelleg_sim.depth_camera import DepthCameraConfig
from wheelleg_sim.world import SHARED_FIELDS, SimConfig

#: ``gate.*``: the command gate's own keys (its safe damping is the shared setting's).
GateParameters = unchecked(GateConfig, "GateParameters", exclude=("safe_damping",))
#: ``world.*``: the world's own keys (gravity and the ground friction are the shared
#: settings').
WorldParameters = unchecked(SimConfig, "WorldParameters", exclude=SHARED_FIELDS)

_WALL = "s of wall time"


@dataclass(frozen=True)
class SimNodeConfig:
    """Parameters of the simulator node (``config/sim.yaml``; the shared settings of
    ``config/robot.yaml``: gravity, ground_friction, the frames, safe_damping and the
    envelope, whose stand height is the start pose's, see SimConfig.with_start_pose).
    Each field's spec says what it is; gate, deadline and world: see GateConfig,
    DeadlineConfig and SimConfig."""

    control_rate: float = spec(
        "command/state exchange rate; world.physics_rate must be a whole multiple", "Hz",
        low=0.0)
    lockstep: bool = spec(
        "true: publish the state of step k, step when the command for k arrives; false: "
        "free-running at control_rate x real_time_factor")
    lockstep_timeout: float = spec(
        "lockstep: wall time to wait for the answer while its commander is in the graph, "
        "before stepping without it (with no commander: one period)", _WALL, low=0.0)
    start_state_period: float = spec(
        "wall time between republications of the start state until the first command "
        "comes", _WALL, low=0.0)
    graph_check_period: float = spec(
        "wall time between looks at the publishers of joint_commands", _WALL, low=0.0)
    attribute_commands: bool = spec(
        "take each command with its publisher's GID and apply only the commander's "
        "(false: publishers are not told apart)")
    real_time_factor: float = spec(
        "sim seconds per wall second: free-running (> 0); lockstep paced at it, 0 = as fast "
        "as the answers come (without a commander: at it, 1 if 0)",
        "s of sim time per s of wall time", low=0.0)
    peer_lag: float = spec(
        "lockstep: how far sim time may run ahead of the progress the planner and the "
        "scenario player report on lockstep_progress (below their lead time)",
        "s of sim time", low=0.0)
    lockstep_peers: str = spec(
        "lockstep: the peers sim time waits for before it starts, comma-separated node "
        "names in each robot's namespace (start.sh: \"planner,scenario\"); \"\" = only "
        "those found in the graph")
    publisher_depth: int = spec(
        "history of the state, /clock and diagnostics publishers", "messages", low=1)
    clock_rate: float = spec(
        "/clock publish rate; 0 or >= control_rate = every period", "Hz of sim time",
        low=0.0)
    duration: float = spec("sim time after which the node exits; 0 = run until stopped",
                           "s of sim time", low=0.0)
    gui: bool = spec("open the PyBullet GUI (needs a display)")
    urdf: str = spec(
        'the robot\'s URDF file ("" = wheelleg_description/urdf/wheelleg.urdf); its text '
        "goes out on robot_description")
    robot_namespaces: tuple[str, ...] = spec(
        'one robot per entry, side by side in one world: [""] = one robot with the '
        "node's own topic names; robot1, robot2, ... = topics <name>/joint_states and "
        "frames <name>/odom etc.")
    odom_frame: str = shared_field("odom_frame")
    base_frame: str = shared_field("base_frame")
    imu_frame: str = shared_field("imu_frame")
    world_frame: str = shared_field("world_frame")
    gravity: float = shared_field("gravity")
    ground_friction: float = shared_field("ground_friction")
    safe_damping: float = shared_field("safe_damping")
    envelope: EnvelopeSettings
    gate: GateParameters  # type: ignore[valid-type]
    deadline: DeadlineConfig
    camera: DepthCameraConfig
    world: WorldParameters  # type: ignore[valid-type]

    def __post_init__(self) -> None:
        if not self.control_rate > 0:
            raise ValueError(f"control_rate must be > 0 Hz, got {self.control_rate}")
        ratio = self.world.physics_rate / self.control_rate
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"physics_rate {self.world.physics_rate} Hz must be a whole multiple of "
                f"control_rate {self.control_rate} Hz"
            )
        for name in ("lockstep_timeout", "start_state_period", "graph_check_period"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 s, got {getattr(self, name)}")
        if not self.publisher_depth >= 1:
            raise ValueError(f"publisher_depth must be >= 1, got {self.publisher_depth}")
        if not self.real_time_factor >= 0:
            raise ValueError(f"real_time_factor must be >= 0, got {self.real_time_factor}")
        if not self.lockstep and not self.real_time_factor > 0:
            raise ValueError("free-running needs real_time_factor > 0 (0 = as fast as "
                             "possible is for lockstep)")
        if not self.clock_rate >= 0:
            raise ValueError(f"clock_rate must be >= 0 Hz, got {self.clock_rate}")
        if not self.duration >= 0:
            raise ValueError(f"duration must be >= 0 s, got {self.duration}")
        if not math.isfinite(self.peer_lag):
            raise ValueError(f"peer_lag must be a finite time [s], got {self.peer_lag}")
        clock_period = (self.clock_period_ns or self.period_ns) * 1e-9
        if self.peer_lag < clock_period - 1e-12:
            raise ValueError(
                f"peer_lag {self.peer_lag:g} s must be at least the /clock period "
                f"{clock_period:g} s: a peer reports the last /clock it saw, and sim time "
                "could never get ahead of it by less")
        check_robot_namespaces(self.robot_namespaces)

    @property
    def gate_config(self) -> GateConfig:
        """The command gate's config: its hold time and the shared safe damping."""
        return GateConfig(hold_time=self.gate.hold_time, safe_damping=self.safe_damping)

    def world_config(self, model: RobotModel) -> SimConfig:
        """The world's config, its start pose derived for ``model`` where the file gives
        0 (at the envelope's stand height)."""
        params = {**flat_values(self.world, "world."), "gravity": self.gravity,
                  "ground_friction": self.ground_friction}
        envelope = model.envelope(self.envelope, self.gravity)
        return SimConfig.from_params(params, "simulator parameters").with_start_pose(
            model, envelope.stand_height)

    @property
    def steps_per_command(self) -> int:
        """Physics steps per control period."""
        return round(self.world.physics_rate / self.control_rate)

    @property
    def period_ns(self) -> int:
        """The control period [ns of sim time]."""
        return round(1e9 / self.control_rate)

    @property
    def clock_period_ns(self) -> int:
        """/clock goes out when sim time crosses a multiple of this [ns]; 0 = every
        period (clock_rate 0 or >= control_rate)."""
        rate = self.clock_rate
        return round(1e9 / rate) if 0 < rate < self.control_rate else 0

    @property
    def clock_text(self) -> str:
        """The /clock rate as the node states it: 'N Hz' or 'every period'."""
        return f"{1e9 / self.clock_period_ns:g} Hz" if self.clock_period_ns else "every period"

    @property
    def wall_period(self) -> float:
        """Wall time of one control period at real_time_factor [s]; 0 with 0 (lockstep as
        fast as possible)."""
        rtf = self.real_time_factor
        return 1.0 / (self.control_rate * rtf) if rtf > 0 else 0.0

    @property
    def idle_wall_period(self) -> float:
        """Lockstep without a commander: the wall time of one period [s] (at
        real_time_factor, at real time if that is 0)."""
        return 1.0 / (self.control_rate * (self.real_time_factor or 1.0))

    @property
    def expected_peers(self) -> tuple[str, ...]:
        """lockstep_peers as node names."""
        return tuple(n.strip() for n in self.lockstep_peers.split(",") if n.strip())

    @property
    def peer_lag_ns(self) -> int:
        """peer_lag [ns]."""
        return round(self.peer_lag * 1e9)

    @property
    def mode(self) -> str:
        """'lockstep' or 'free-running'."""
        return "lockstep" if self.lockstep else "free-running"


def world_description(world: SimConfig, namespaces: tuple[str, ...]) -> str:
    """JSON of the world: gravity [m/s^2], ground_friction [-], the boxes (obstacle_x, near
    edge ahead of each robot's start, _depth, _width, _height [m], one copy per robot, in
    each robot's start frame), the robots (namespaces; robot k starts robot_spacing [m] x k
    to the left of the first: their frames' origins)."""
    return json.dumps({
        "frame": "each robot's start frame (x forward, y left, z up; origin on the ground "
                 "below the torso CoM at the start)",
        "gravity": world.gravity, "ground_friction": world.ground_friction,
        "obstacle_x": list(world.obstacle_x), "obstacle_depth": list(world.obstacle_depth),
        "obstacle_width": list(world.obstacle_width),
        "obstacle_height": list(world.obstacle_height),
        "robots": list(namespaces), "robot_spacing": world.robot_spacing,
    })


def check_robot_namespaces(names: tuple[str, ...]) -> None:
    """ValueError unless ``names`` is [""] (one robot) or distinct ROS names without
    slashes (robot1, robot2, ...)."""
    if tuple(names) == ("",):
        return
    if not names:
        raise ValueError('robot_namespaces must not be empty ([""] = one robot)')
    for name in names:
        if not name or not (name[0].isalpha() or name[0] == "_") or not all(
                ch.isalnum() or ch == "_" for ch in name):
            raise ValueError(f"robot_namespaces: {name!r} is not a ROS name without slashes "
                             "(letters, digits, _; not starting with a digit), e.g. robot1")
    if len(set(names)) != len(names):
        raise ValueError(f"robot_namespaces must be distinct, got {list(names)}")
