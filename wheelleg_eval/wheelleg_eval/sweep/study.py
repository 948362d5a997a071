"""A study file (YAML) and the cases it makes: a grid over parameter axes, optionally
crossed with a random sample, over one scenario.

.. code-block:: yaml

    scenario: paper                    # paper (config/scenario.yaml), jump or path (below)
    parameters:                        # dotted names; a list = a grid axis
      world.ground_friction: [0.5, 1.0]
      world.imu_noise_model: bmi088    # a single value: fixed for every case
      world.noise_seed: {range: [0, 1000]}          # 0, 1, ..., 999
      jump.wheel_clearance: {linspace: [0.1, 0.5, 9]}
    sample:                            # optional: N random draws, crossed with the grid
      count: 20
      seed: 1
      parameters:
        payload.mass: {uniform: [-8.0, 10.0]}
        world.noise_seed: {integers: [0, 1000000]}
    judges: [fall, clearance, tracking]   # default: all
    pass:
      clearance_ratio: 0.97            # a jump's wheel clearance >= this x the asked H_pt
    map: {x: jump.speed, y: jump.wheel_clearance}  # default: the two longest axes

Parameter names (each checked before a case runs):

- any parameter of the simulator, planner or controller as their YAML names it
  (``world.ground_friction``: the world only; ``ground_friction``: the shared setting of
  config/robot.yaml, so the world AND what the controller assumes; ``controller.*``,
  ``planner.*``); laid over the files (wheelleg_common.params.overriding);
- ``scenario.*``: the paper scenario's fields (config/scenario.yaml); a single number for a
  list field fills the list (``scenario.jump_clearances: [0.3, 0.4]`` = two cases, both
  jumps at 0.3 m, then both at 0.4 m);
- ``jump.speed`` [m/s], ``jump.wheel_clearance`` [m]: the ``jump`` scenario (cruise at the
  speed, one jump of that H_pt SETTLE s after the planner's speed ramp, 3 s more);
- the ``path`` scenario is the path follower's (config/path_follower.yaml: twice around
  the square, a box jumped each lap; its boxes are that file's): its parameters are the
  follower's (``pursuit.desired_speed``, ``square.side``, ``duration``, ...);
- ``payload.mass`` [kg], ``payload.offset_x`` [m]: a payload on the torso the controller
  is not told of (from t = 0; at the torso CoM + offset_x ahead);
- ``robot.scale``, ``robot.torso_mass``, ``robot.thigh``, ``robot.shank`` [-]: the robot
  made by wheelleg_description.scaling.scale_urdf (size-dependent values derived).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import random
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import yaml

SCENARIOS = ("paper", "jump", "path")
JUDGES = ("fall", "clearance", "tracking")
#: The study's own parameters, by scenario ('' = every scenario); others are the nodes'.
OWN_PARAMETERS = {
    "jump.speed": "jump", "jump.wheel_clearance": "jump",
    "payload.mass": "", "payload.offset_x": "",
    "robot.scale": "", "robot.torso_mass": "", "robot.thigh": "", "robot.shank": "",
}
#: Defaults of the jump scenario: cruise speed [m/s], H_pt [m].
JUMP_DEFAULTS = {"jump.speed": 1.5, "jump.wheel_clearance": 0.35}


class StudyError(ValueError):
    """A study file that cannot be run as written (the message says where)."""


@dataclass(frozen=True)
class StudyCase:
    """One case of a study: its scenario, its parameter values (in the study's order),
    the judges and the pass rule. Plain values only: it travels to other hosts."""

    scenario: str
    parameters: tuple[tuple[str, Any], ...]
    judges: tuple[str, ...]
    clearance_ratio: float | None

    @property
    def key(self) -> str:
        """A short, stable id of what the case runs (scenario and parameter values): the
        same case in another run of the study has the same key."""
        text = json.dumps([self.scenario, sorted(self.parameters)], sort_keys=True,
                          default=str)
        return hashlib.sha1(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Study:
    """A parsed study file."""

    name: str
    scenario: str
    axes: tuple[tuple[str, tuple[Any, ...]], ...]  # grid axes (fixed values: one value)
    sample_count: int
    sample_seed: int
    sampled: tuple[tuple[str, str, tuple[float, float]], ...]  # name, law, (low, high)
    judges: tuple[str, ...]
    clearance_ratio: float | None
    map_axes: tuple[str, str] | None

    @property
    def parameter_names(self) -> list[str]:
        """Every parameter of the study, grid axes first."""
        return [n for n, _ in self.axes] + [n for n, _, _ in self.sampled
                                            if n not in dict(self.axes)]

    def cases(self) -> list[StudyCase]:
        """The grid's cases (axes in file order, the last varying fastest), each crossed
        with the sample's draws (drawn once, seeded: the same list every time)."""
        names = [n for n, _ in self.axes]
        draws: list[dict[str, Any]] = [{}]
        if self.sample_count:
            rng = random.Random(self.sample_seed)
            draws = [{name: _draw(rng, law, bounds) for name, law, bounds in self.sampled}
                     for _ in range(self.sample_count)]
        cases = []
        for values in itertools.product(*(v for _, v in self.axes)):
            for draw in draws:
                parameters = dict(zip(names, values))
                parameters.update(draw)
                cases.append(StudyCase(self.scenario, tuple(parameters.items()),
                                       self.judges, self.clearance_ratio))
        return cases

    def default_map_axes(self) -> tuple[str, str | None] | None:
        """The map's axes: the file's ``map``, else the two grid axes with the most values
        (> 1 each), else the one axis with several values (y None: a strip), else None."""
        if self.map_axes:
            return self.map_axes
        varied = sorted((n for n, v in self.axes if len(v) > 1),
                        key=lambda n: -len(dict(self.axes)[n]))
        if not varied:
            return None
        return (varied[0], varied[1] if len(varied) >= 2 else None)


def _draw(rng: random.Random, law: str, bounds: tuple[float, float]) -> Any:
    low, high = bounds
    if law == "uniform":
        return rng.uniform(low, high)
    return rng.randrange(int(low), int(high))  # integers: [low, high)


def _axis(name: str, value: Any, where: str) -> tuple[Any, ...]:
    """A grid axis from its YAML value: a list, {range: [a, b]} (integers a..b-1),
    {linspace: [a, b, n]}, or one value."""
    if isinstance(value, list):
        if not value:
            raise StudyError(f"{where}: {name}: an empty list")
        return tuple(value)
    if isinstance(value, Mapping):
        if set(value) == {"range"} and _numbers(value["range"], 2, integers=True):
            return tuple(range(int(value["range"][0]), int(value["range"][1])))
        if set(value) == {"linspace"} and _numbers(value["linspace"], 3):
            a, b, n = value["linspace"]
            if int(n) != n or n < 1:
                raise StudyError(f"{where}: {name}: linspace needs a whole count >= 1")
            n = int(n)
            return tuple(round(a + (b - a) * i / (n - 1), 9) if n > 1 else a
                         for i in range(n))
        raise StudyError(f"{where}: {name}: expected a value, a list, {{range: [a, b]}} "
                         f"or {{linspace: [a, b, n]}}, not {value!r}")
    return (value,)


def _numbers(value: Any, n: int, integers: bool = False) -> bool:
    return (isinstance(value, list) and len(value) == n
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
            and (not integers or all(float(v).is_integer() for v in value)))


def _check_name(name: str, scenario: str, where: str) -> None:
    own = OWN_PARAMETERS.get(name)
    if own is not None and own not in ("", scenario):
        raise StudyError(f"{where}: {name} is a parameter of the '{own}' scenario, "
                         f"not of '{scenario}'")
    if name.startswith("scenario.") and scenario != "paper":
        raise StudyError(f"{where}: {name}: scenario.* are the paper scenario's")
    if name.startswith(("jump.", "payload.", "robot.")) and own is None:
        known = ", ".join(sorted(OWN_PARAMETERS))
        raise StudyError(f"{where}: unknown parameter {name} (the study's own: {known})")


def parse_study(document: Any, where: str = "study") -> Study:
    """A study from its parsed YAML ``document``; StudyError naming what is wrong."""
    if not isinstance(document, Mapping):
        raise StudyError(f"{where}: expected a mapping with 'scenario' and 'parameters'")
    unknown = set(document) - {"scenario", "parameters", "sample", "judges", "pass", "map",
                               "name"}
    if unknown:
        raise StudyError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    scenario = document.get("scenario", "paper")
    if scenario not in SCENARIOS:
        raise StudyError(f"{where}: scenario must be one of {', '.join(SCENARIOS)}, "
                         f"not {scenario!r}")
    parameters = document.get("parameters") or {}
    if not isinstance(parameters, Mapping):
        raise StudyError(f"{where}: 'parameters' must be a mapping of dotted names")
    axes = []
    for name, value in parameters.items():
        _check_name(str(name), scenario, where)
        axes.append((str(name), _axis(str(name), value, where)))
    sample = document.get("sample") or {}
    sampled, count, seed = [], 0, 0
    if sample:
        if not isinstance(sample, Mapping) or set(sample) - {"count", "seed", "parameters"}:
            raise StudyError(f"{where}: sample: expected count, seed and parameters")
        count, seed = sample.get("count", 0), sample.get("seed", 0)
        if not isinstance(count, int) or count < 1 or not isinstance(seed, int):
            raise StudyError(f"{where}: sample: count must be a whole number >= 1 and "
                             "seed a whole number")
        for name, law in (sample.get("parameters") or {}).items():
            _check_name(str(name), scenario, where)
            if (not isinstance(law, Mapping) or len(law) != 1
                    or next(iter(law)) not in ("uniform", "integers")
                    or not _numbers(next(iter(law.values())), 2)):
                raise StudyError(f"{where}: sample: {name}: expected {{uniform: [low, high]}} "
                                 f"or {{integers: [low, high]}}, not {law!r}")
            (kind, (low, high)), = law.items()
            if not low < high:
                raise StudyError(f"{where}: sample: {name}: low must be < high")
            sampled.append((str(name), kind, (float(low), float(high))))
        if not sampled:
            raise StudyError(f"{where}: sample: no parameters to draw")
    judges = document.get("judges", list(JUDGES))
    if (not isinstance(judges, list) or not judges
            or any(j not in JUDGES for j in judges)):
        raise StudyError(f"{where}: judges must be a list of {', '.join(JUDGES)}")
    rule = document.get("pass") or {}
    if not isinstance(rule, Mapping) or set(rule) - {"clearance_ratio"}:
        raise StudyError(f"{where}: pass: only clearance_ratio")
    ratio = rule.get("clearance_ratio")
    if ratio is not None and not (isinstance(ratio, (int, float)) and 0 < ratio <= 1.5):
        raise StudyError(f"{where}: pass.clearance_ratio must be a number in (0, 1.5]")
    map_axes = document.get("map")
    if map_axes is not None:
        names = [n for n, _ in axes]
        if (not isinstance(map_axes, Mapping) or set(map_axes) != {"x", "y"}
                or map_axes["x"] not in names or map_axes["y"] not in names):
            raise StudyError(f"{where}: map: expected {{x: AXIS, y: AXIS}} of the grid's "
                             f"axes ({', '.join(names)})")
        map_axes = (map_axes["x"], map_axes["y"])
    name = str(document.get("name") or Path(where).stem)
    return Study(name, scenario, tuple(axes), count, seed, tuple(sampled),
                 tuple(dict.fromkeys(["fall", *judges])),
                 None if ratio is None else float(ratio), map_axes)


def load_study(path: str | Path) -> Study:
    """The study of the YAML file ``path``."""
    path = Path(path)
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise StudyError(f"cannot read study {path}: {error}") from error
    return parse_study(document, str(path))


def finite(value: Any) -> bool:
    """A real, finite number."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)
